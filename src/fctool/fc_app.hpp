// The delassus-fc program: solves FCLIB local problems with any registered solver.
#pragma once

#include "solvers/petsc_compat.hpp"

namespace delassus {

// Runs delassus-fc inside PetscInitialize/PetscFinalize (options: -help, or fc_app.cpp).
PetscErrorCode RunDelassusFC();

} // namespace delassus
