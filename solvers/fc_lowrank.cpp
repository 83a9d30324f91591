#include "solvers/fc_lowrank.hpp"

namespace delassus {

PetscErrorCode FCLowRankRowsGet(const FCProblem &p, FCLowRankRows *lr) {
  PetscInt m, lda;
  const PetscScalar *ua, *ca;
  PetscFunctionBeginUser;
  *lr = FCLowRankRows{};
  if (!p.U) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(MatGetSize(p.U, nullptr, &lr->k));
  PetscCall(MatGetLocalSize(p.U, &m, nullptr));
  PetscCall(MatDenseGetLDA(p.U, &lda));
  const PetscInt k = lr->k;
  lr->slot.assign(m / 3, -1);
  PetscCall(MatDenseGetArrayRead(p.U, &ua));
  for (PetscInt i = 0; i < m / 3; i++) {
    bool nz = false;
    for (PetscInt j = 0; j < k; j++)
      for (int d = 0; d < 3; d++) nz = nz || ua[j * lda + 3 * i + d] != 0;
    if (!nz) continue;
    lr->slot[i] = (PetscInt)lr->contact.size();
    lr->contact.push_back(i);
    for (int d = 0; d < 3; d++)
      for (PetscInt j = 0; j < k; j++) lr->u.push_back(ua[j * lda + 3 * i + d]);
  }
  PetscCall(MatDenseRestoreArrayRead(p.U, &ua));
  PetscCall(VecGetArrayRead(p.C, &ca));
  lr->c.assign(ca, ca + k);
  PetscCall(VecRestoreArrayRead(p.C, &ca));
  PetscFunctionReturn(PETSC_SUCCESS);
}

void FCLowRankAddBlock(const FCLowRankRows &lr, PetscInt e, PetscInt f, PetscScalar A[9]) {
  const PetscInt k = lr.k;
  const PetscScalar *ue = lr.u.data() + 3 * k * e, *uf = lr.u.data() + 3 * k * f;
  for (int r = 0; r < 3; r++)
    for (int s = 0; s < 3; s++)
      for (PetscInt j = 0; j < k; j++) A[3 * s + r] += ue[k * r + j] * lr.c[j] * uf[k * s + j];
}

} // namespace delassus
