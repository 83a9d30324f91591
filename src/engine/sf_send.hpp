// Records sent to ranks chosen by the sender, through PetscSF: the receiver need not know what
// comes (migration, ghost copies). One record = `width` doubles.
#pragma once

#include "solvers/petsc_compat.hpp"

#include <petscsf.h>

#include <vector>

namespace delassus {

// Record k of send (doubles [k*width, (k+1)*width)) goes to rank dest[k]; recv gets the
// records sent to this rank, in an order of PETSc's choosing (callers sort them).
// Collective on comm.
PetscErrorCode SendRecords(MPI_Comm comm, PetscInt width, const std::vector<double> &send,
                           const std::vector<PetscMPIInt> &dest, std::vector<double> *recv);

} // namespace delassus
