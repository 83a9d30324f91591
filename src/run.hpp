// The delassus program's driver: options -> case -> world -> time loop -> output.
#pragma once

#include "petsc_compat.hpp"

namespace delassus {

// Runs the whole program inside PetscInitialize/PetscFinalize.
PetscErrorCode RunMain();

// Errors naming every option that was given but never used (misspelled or meant for another
// case or solver), so nothing is silently ignored.
PetscErrorCode CheckOptionsUsed();

} // namespace delassus
