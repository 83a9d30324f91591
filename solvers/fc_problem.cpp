// FCProblem creation: W as BAIJ bs 3 with exact preallocation, q and mu matching its rows.
#include "solvers/fc.hpp"

namespace delassus {

PetscErrorCode FCProblemCreate(MPI_Comm comm, PetscInt nc_local, const PetscInt *d_nnz,
                               const PetscInt *o_nnz, FCProblem *p) {
  PetscFunctionBeginUser;
  PetscCall(FCProblemDestroy(p));
  PetscCall(MatCreate(comm, &p->W));
  PetscCall(MatSetSizes(p->W, 3 * nc_local, 3 * nc_local, PETSC_DETERMINE, PETSC_DETERMINE));
  PetscCall(MatSetType(p->W, MATBAIJ));
  PetscCall(MatSetBlockSize(p->W, 3));
  PetscCall(MatSeqBAIJSetPreallocation(p->W, 3, 0, d_nnz));
  PetscCall(MatMPIBAIJSetPreallocation(p->W, 3, 0, d_nnz, 0, o_nnz));
  PetscCall(MatSetOption(p->W, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(MatCreateVecs(p->W, nullptr, &p->q));
  PetscCall(VecCreateMPI(comm, nc_local, PETSC_DETERMINE, &p->mu));
  PetscCall(VecGetSize(p->mu, &p->nc));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCProblemDestroy(FCProblem *p) {
  PetscFunctionBeginUser;
  PetscCall(MatDestroy(&p->W));
  PetscCall(VecDestroy(&p->q));
  PetscCall(VecDestroy(&p->mu));
  p->nc = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
