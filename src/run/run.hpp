// The simulation driver: options -> case -> world -> time loop -> output, checkpoints.
#pragma once

#include "solvers/petsc_compat.hpp"

namespace delassus {

// The whole simulation, run inside RunProgram (app/program.hpp).
PetscErrorCode RunMain();

} // namespace delassus
