#include "solvers/impls/nsgs_ranks.hpp"

#include <algorithm>

namespace delassus {

const char *const NSGSSplitNames[] = {"none", "piston", "all", "NSGSSplit", "NSGS_SPLIT_", nullptr};

namespace {

PetscLogEvent FC_NSGS_Exchange = 0;

inline void AddBlock(const PetscScalar *B, const PetscScalar *rb, PetscReal sign, PetscReal c[3]) {
  for (int i = 0; i < 3; i++) c[i] += sign * (B[i] * rb[0] + B[3 + i] * rb[1] + B[6 + i] * rb[2]);
}

PetscInt CountCoupledRows(const FCBlockCSR &A) {
  PetscInt n = 0;
  for (PetscInt i = 0; i < A.n; i++) n += A.ia[i + 1] > A.ia[i];
  return n;
}

} // namespace

PetscErrorCode NSGSRanks::setUp(const FCProblem &p, Mat Ad, Mat Ao, const PetscInt *colmap, NSGSSplit split,
                                FCLowRankRows *lr, Mat *sweep) {
  const char *name = p.name.c_str();
  const MPI_Comm comm = PetscObjectComm((PetscObject)p.W);
  PetscInt m, nb;
  IS is;
  PetscFunctionBeginUser;
  if (!FC_NSGS_Exchange) PetscCall(PetscLogEventRegister("FCNSGSExchange", MAT_CLASSID, &FC_NSGS_Exchange));
  PetscCall(reset());
  PetscCall(MatGetLocalSize(Ao, &m, &nb));
  n_ = m / 3;
  const PetscInt nghost = nb / 3;
  PetscCall(ISCreateBlock(PETSC_COMM_SELF, 3, nghost, colmap, PETSC_COPY_VALUES, &is));
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, 3 * nghost, &lvec_));
  PetscCall(VecScatterCreate(p.q, is, lvec_, nullptr, &ghosts_));
  PetscCall(ISDestroy(&is));
  if (nghost) PetscCall(FCBlockCSRGet(Ao, name, &B_));
  *sweep = Ad;
  if (split == NSGSSplit::all && p.Esplit) {
    PetscCall(MatDuplicate(Ad, MAT_COPY_VALUES, &sweep_));
    PetscCall(MatAXPY(sweep_, 1.0, p.Esplit, SUBSET_NONZERO_PATTERN));
    PetscCall(FCBlockCSRGet(p.Esplit, name, &E_));
    *sweep = sweep_;
  }
  PetscCall(PetscInfo(p.W, "%s: nsgs across ranks: %" PetscInt_FMT " own contacts, %" PetscInt_FMT
                         " other ranks' contacts coupled (exchanged every sweep), %" PetscInt_FMT " rows coupled to them, %"
                         PetscInt_FMT " rows with a split body\n",
                      name, n_, nghost, B_.M ? CountCoupledRows(B_) : 0, E_.M ? CountCoupledRows(E_) : 0));
  if (split != NSGSSplit::none && lr->k) {
    PetscMPIInt has = !lr->contact.empty(), nr;
    PetscCallMPI(MPI_Allreduce(&has, &nr, 1, MPI_INT, MPI_SUM, comm));
    lrsplit_ = std::max(nr, 1);
    for (PetscScalar &c : lr->c) c *= lrsplit_;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NSGSRanks::coupling(Vec r, const PetscScalar *q, const PetscInt *rows, PetscInt n, PetscScalar *cbase) {
  const PetscScalar *ga, *ra;
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(FC_NSGS_Exchange, 0, 0, 0, 0));
  PetscCall(VecScatterBegin(ghosts_, r, lvec_, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(ghosts_, r, lvec_, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecGetArrayRead(lvec_, &ga));
  PetscCall(VecGetArrayRead(r, &ra));
  for (PetscInt e = 0; e < n; e++) {
    const PetscInt i = rows[e];
    PetscReal c[3] = {q[3 * i], q[3 * i + 1], q[3 * i + 2]};
    if (B_.M)
      for (PetscInt k = B_.ia[i]; k < B_.ia[i + 1]; k++) AddBlock(B_.a + 9 * k, ga + 3 * B_.ja[k], 1, c);
    if (E_.M)
      for (PetscInt k = E_.ia[i]; k < E_.ia[i + 1]; k++) AddBlock(E_.a + 9 * k, ra + 3 * E_.ja[k], -1, c);
    std::copy(c, c + 3, cbase + 3 * i);
  }
  PetscCall(VecRestoreArrayRead(r, &ra));
  PetscCall(VecRestoreArrayRead(lvec_, &ga));
  PetscCall(PetscLogEventEnd(FC_NSGS_Exchange, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NSGSRanks::reset() {
  PetscFunctionBeginUser;
  PetscCall(FCBlockCSRRestore(&B_));
  PetscCall(FCBlockCSRRestore(&E_));
  PetscCall(VecScatterDestroy(&ghosts_));
  PetscCall(VecDestroy(&lvec_));
  PetscCall(MatDestroy(&sweep_));
  n_ = 0;
  lrsplit_ = 1;
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
