// The delassus program's driver: options -> case -> world -> time loop -> output.
#pragma once

#include "petsc_compat.hpp"

namespace delassus {

// Runs the whole program inside PetscInitialize/PetscFinalize.
PetscErrorCode RunMain();

// The frame of every delassus program: PetscInitialize, body(), PetscFinalize. Errors come back
// as one line "<program>: error: <cause>" (PETSc's traceback with -delassus_traceback) and a
// non-zero exit status.
int RunProgram(int argc, char **argv, const char *help, PetscErrorCode (*body)());

// Errors naming every option that was given but never used (misspelled or meant for another
// case or solver), so nothing is silently ignored.
PetscErrorCode CheckOptionsUsed();

} // namespace delassus
