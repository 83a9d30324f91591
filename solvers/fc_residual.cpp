// The natural-map residual, computed from r alone (u = W r + q), identical to Siconos'.
#include "solvers/fc.hpp"
#include "solvers/fc_cone.hpp"

#include <algorithm>
#include <cmath>

namespace delassus {

PetscErrorCode FCResidualKnownU(const FCProblem &p, Vec r, Vec u, FCResidualKind kind,
                                PetscReal *scaled, PetscReal *e) {
  const PetscScalar *ra, *ua, *mua;
  PetscInt n;
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(FC_Residual, 0, 0, 0, 0));
  PetscCall(VecGetLocalSize(p.mu, &n));
  PetscCall(VecGetArrayRead(r, &ra));
  PetscCall(VecGetArrayRead(u, &ua));
  PetscCall(VecGetArrayRead(p.mu, &mua));
  PetscReal sum = 0;
  for (PetscInt a = 0; a < n; a++) sum += FCNaturalMapSq(mua[a], ra + 3 * a, ua + 3 * a);
  PetscCall(VecRestoreArrayRead(p.mu, &mua));
  PetscCall(VecRestoreArrayRead(u, &ua));
  PetscCall(VecRestoreArrayRead(r, &ra));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPIU_REAL, MPIU_SUM,
                             PetscObjectComm((PetscObject)r)));
  *e = std::sqrt(sum);
  PetscReal nq;
  PetscCall(VecNorm(p.q, NORM_2, &nq));
  if (kind == FCResidualKind::plain) {
    *scaled = *e / (1 + nq);
  } else {
    PetscReal nr, nu;
    PetscCall(VecNorm(r, NORM_2, &nr));
    PetscCall(VecNorm(u, NORM_2, &nu));
    const PetscReal d = std::max({nq, nr, nu});
    // An overflowed norm (a diverged iterate) must not divide the residual down to 0.
    *scaled = !std::isfinite(d) ? PETSC_INFINITY : d > 0 ? *e / d : *e;
  }
  PetscCall(PetscLogEventEnd(FC_Residual, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCResidual(const FCProblem &p, Vec r, Vec u, FCResidualKind kind,
                          PetscReal *scaled, PetscReal *e) {
  PetscFunctionBeginUser;
  PetscCall(MatMultAdd(p.W, r, p.q, u));
  PetscCall(FCResidualKnownU(p, r, u, kind, scaled, e));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
