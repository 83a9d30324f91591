// The frame of every delassus program: options, errors, the unused-option check.
#pragma once

#include "solvers/petsc_compat.hpp"

namespace delassus {

// PetscInitialize, body(), PetscFinalize. Errors come back as one line
// "<program>: error: <cause>" (PETSc's traceback with -delassus_traceback) and a non-zero
// exit status. Under mpiexec an error every rank raises is printed once (each distinct message
// once); an error of one rank alone aborts the job with that rank's message (MPI_Abort), so no
// rank is left waiting for it.
int RunProgram(int argc, char **argv, const char *help, PetscErrorCode (*body)());

// Errors naming every option that was given but never used (misspelled or meant for another
// case or solver), so nothing is silently ignored.
PetscErrorCode CheckOptionsUsed();

} // namespace delassus
