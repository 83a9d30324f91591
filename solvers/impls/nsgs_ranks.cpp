#include "solvers/impls/nsgs_ranks.hpp"

#include <algorithm>

namespace delassus {

const char *const NSGSSplitNames[] = {"none", "piston", "all", "NSGSSplit", "NSGS_SPLIT_", nullptr};

namespace {

PetscLogEvent FC_NSGS_Exchange = 0;

// cbase_i = q_i + B_i r_ghost - E_i r for rows[0..n), with the sweep's block-row product (Row,
// nsgs_rows.hpp; kd = k1 skips no block). A scalar loop of c[i] += sign * (...) through a c[]
// whose address escaped cost ~65 instructions a block (callgrind, small cell on 2 ranks: 0.40M
// per sweep and rank, 45% of the rank's sweep); the row kernel takes ~14.
template <class Row>
__attribute__((always_inline)) inline void CouplingWith(const FCBlockCSR &B, const FCBlockCSR &E, bool has_e,
                                                        const PetscScalar *q, const PetscScalar *ga,
                                                        const PetscScalar *ra, const PetscInt *rows, PetscInt n,
                                                        PetscScalar *cbase) {
  for (PetscInt e = 0; e < n; e++) {
    const PetscInt i = rows[e];
    PetscReal c[3] = {q[3 * i], q[3 * i + 1], q[3 * i + 2]};
    if (B.M && B.ia[i + 1] > B.ia[i]) Row::add(B.ja, B.a, B.ia[i], B.ia[i + 1], B.ia[i + 1], ga, c);
    if (has_e && E.ia[i + 1] > E.ia[i]) {
      PetscReal m[3] = {0, 0, 0};
      Row::add(E.ja, E.a, E.ia[i], E.ia[i + 1], E.ia[i + 1], ra, m);
      c[0] -= m[0], c[1] -= m[1], c[2] -= m[2];
    }
    cbase[3 * i] = c[0], cbase[3 * i + 1] = c[1], cbase[3 * i + 2] = c[2];
  }
}
void CouplingScalar(const FCBlockCSR &B, const FCBlockCSR &E, bool has_e, const PetscScalar *q, const PetscScalar *ga,
                    const PetscScalar *ra, const PetscInt *rows, PetscInt n, PetscScalar *cbase) {
  CouplingWith<NSGSRowScalar>(B, E, has_e, q, ga, ra, rows, n, cbase);
}
#ifdef DELASSUS_NSGS_AVX2
DELASSUS_AVX2 void CouplingAVX2(const FCBlockCSR &B, const FCBlockCSR &E, bool has_e, const PetscScalar *q,
                                const PetscScalar *ga, const PetscScalar *ra, const PetscInt *rows, PetscInt n,
                                PetscScalar *cbase) {
  CouplingWith<NSGSRowAVX2>(B, E, has_e, q, ga, ra, rows, n, cbase);
}
#endif

PetscInt CountCoupledRows(const FCBlockCSR &A) {
  PetscInt n = 0;
  for (PetscInt i = 0; i < A.n; i++) n += A.ia[i + 1] > A.ia[i];
  return n;
}

} // namespace

PetscErrorCode NSGSRanks::setUp(const FCProblem &p, Mat Ad, Mat Ao, const PetscInt *colmap, NSGSSplit split,
                                bool avx2, FCLowRankRows *lr, Mat *sweep) {
  const char *name = p.name.c_str();
  const MPI_Comm comm = PetscObjectComm((PetscObject)p.W);
  PetscInt m, nb;
  PetscFunctionBeginUser;
  if (!FC_NSGS_Exchange) PetscCall(PetscLogEventRegister("FCNSGSExchange", MAT_CLASSID, &FC_NSGS_Exchange));
  PetscCall(reset());
  avx2_ = avx2;
  PetscCall(MatGetLocalSize(Ao, &m, &nb));
  n_ = m / 3;
  const PetscInt nghost = nb / 3;
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, 3 * nghost, &lvec_));
  if (nghost) PetscCall(FCBlockCSRGet(Ao, name, &B_));
  // A scatter per colour, of the ghost columns its rows read: a half-sweep reads no other, so
  // the exchange before it sends no other (the values are the same, the sweep bit-identical).
  // The colour count is the same on every rank (fc.hpp), so every rank creates as many.
  const PetscInt ncol = p.colours > 1 && (PetscInt)p.colour.size() == n_ ? p.colours : 1;
  std::vector<PetscInt> from, to, sent(ncol, 0);
  std::vector<char> used(nghost);
  for (PetscInt col = 0; col < ncol; col++) {
    std::fill(used.begin(), used.end(), ncol == 1);
    if (ncol > 1 && B_.M)
      for (PetscInt i = 0; i < B_.n; i++)
        if (p.colour[i] == col)
          for (PetscInt k = B_.ia[i]; k < B_.ia[i + 1]; k++) used[B_.ja[k]] = 1;
    from.clear(), to.clear();
    for (PetscInt g = 0; g < nghost; g++)
      if (used[g]) from.push_back(colmap[g]), to.push_back(g);
    sent[col] = (PetscInt)to.size();
    IS isf, ist;
    VecScatter sc;
    PetscCall(ISCreateBlock(PETSC_COMM_SELF, 3, (PetscInt)from.size(), from.data(), PETSC_COPY_VALUES, &isf));
    PetscCall(ISCreateBlock(PETSC_COMM_SELF, 3, (PetscInt)to.size(), to.data(), PETSC_COPY_VALUES, &ist));
    PetscCall(VecScatterCreate(p.q, isf, lvec_, ist, &sc));
    PetscCall(ISDestroy(&isf));
    PetscCall(ISDestroy(&ist));
    ghosts_.push_back(sc);
  }
  *sweep = Ad;
  // With two colours per slab Esplit is mostly empty (a body is split only when contacts of one
  // colour on several ranks touch it): then the sweep reads Ad itself, no copy with E added.
  if (split == NSGSSplit::all && p.Esplit) {
    MatInfo einfo;
    PetscCall(MatGetInfo(p.Esplit, MAT_GLOBAL_SUM, &einfo));
    if (einfo.nz_used > 0) {
      PetscCall(MatDuplicate(Ad, MAT_COPY_VALUES, &sweep_));
      PetscCall(MatAXPY(sweep_, 1.0, p.Esplit, SUBSET_NONZERO_PATTERN));
      PetscCall(FCBlockCSRGet(p.Esplit, name, &E_));
      *sweep = sweep_;
    }
  }
  PetscCall(PetscInfo(p.W, "%s: nsgs across ranks: %" PetscInt_FMT " own contacts, %" PetscInt_FMT
                         " other ranks' contacts coupled (%" PetscInt_FMT " of them exchanged before colour 0, %" PetscInt_FMT
                         " before the last of %" PetscInt_FMT "), %" PetscInt_FMT " rows coupled to them, %"
                         PetscInt_FMT " rows with a split body\n",
                      name, n_, nghost, sent[0], sent[ncol - 1], ncol, B_.M ? CountCoupledRows(B_) : 0,
                      E_.M ? CountCoupledRows(E_) : 0));
  if (split != NSGSSplit::none && lr->k) {
    PetscMPIInt has = !lr->contact.empty(), nr;
    PetscCallMPI(MPI_Allreduce(&has, &nr, 1, MPI_INT, MPI_SUM, comm));
    lrsplit_ = std::max(nr, 1);
    for (PetscScalar &c : lr->c) c *= lrsplit_;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NSGSRanks::coupling(Vec r, const PetscScalar *q, const PetscInt *rows, PetscInt n, PetscInt colour,
                                   PetscScalar *cbase) {
  const PetscScalar *ga, *ra;
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(FC_NSGS_Exchange, 0, 0, 0, 0));
  VecScatter sc = ghosts_[ghosts_.size() > 1 ? colour : 0];
  PetscCall(VecScatterBegin(sc, r, lvec_, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(sc, r, lvec_, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecGetArrayRead(lvec_, &ga));
  PetscCall(VecGetArrayRead(r, &ra));
  const bool has_e = E_.M && E_.ia[E_.n] > 0;
#ifdef DELASSUS_NSGS_AVX2
  if (avx2_) CouplingAVX2(B_, E_, has_e, q, ga, ra, rows, n, cbase);
  else
#endif
    CouplingScalar(B_, E_, has_e, q, ga, ra, rows, n, cbase);
  PetscCall(VecRestoreArrayRead(r, &ra));
  PetscCall(VecRestoreArrayRead(lvec_, &ga));
  PetscCall(PetscLogEventEnd(FC_NSGS_Exchange, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NSGSRanks::reset() {
  PetscFunctionBeginUser;
  PetscCall(FCBlockCSRRestore(&B_));
  PetscCall(FCBlockCSRRestore(&E_));
  for (VecScatter &sc : ghosts_) PetscCall(VecScatterDestroy(&sc));
  ghosts_.clear();
  PetscCall(VecDestroy(&lvec_));
  PetscCall(MatDestroy(&sweep_));
  n_ = 0;
  lrsplit_ = 1;
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
