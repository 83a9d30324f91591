#include "solvers/fc_vec.hpp"
#include "solvers/fc_cone.hpp"

#include <cmath>

namespace delassus {

PetscErrorCode FCProjectConeVec(const FCProblem &p, Vec x) {
  PetscScalar *xa;
  const PetscScalar *mua;
  PetscInt n;
  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(p.mu, &n));
  PetscCall(VecGetArray(x, &xa));
  PetscCall(VecGetArrayRead(p.mu, &mua));
  for (PetscInt i = 0; i < n; i++) FCProjectCone(mua[i], xa + 3 * i);
  PetscCall(VecRestoreArrayRead(p.mu, &mua));
  PetscCall(VecRestoreArray(x, &xa));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCDeSaxceShift(const FCProblem &p, Vec u, Vec qs) {
  PetscScalar *sa;
  const PetscScalar *ua, *mua;
  PetscInt n;
  PetscFunctionBeginUser;
  PetscCall(VecCopy(p.q, qs));
  PetscCall(VecGetLocalSize(p.mu, &n));
  PetscCall(VecGetArray(qs, &sa));
  PetscCall(VecGetArrayRead(u, &ua));
  PetscCall(VecGetArrayRead(p.mu, &mua));
  for (PetscInt i = 0; i < n; i++) sa[3 * i] += mua[i] * std::hypot(ua[3 * i + 1], ua[3 * i + 2]);
  PetscCall(VecRestoreArrayRead(p.mu, &mua));
  PetscCall(VecRestoreArrayRead(u, &ua));
  PetscCall(VecRestoreArray(qs, &sa));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
