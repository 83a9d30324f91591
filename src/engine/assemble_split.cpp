// FCProblem::Esplit: the mass split of the bodies that contacts of several ranks touch. nsgs
// solves a rank's contacts by Gauss–Seidel between two exchanges; with the true masses every
// rank would answer the whole of such a grain's motion and the ranks' answers would add up to
// n times it (on the small split-bottom cell nsgs did not converge on 2 ranks). With 1/n of
// the mass on each of the n ranks the answers add up to one; at the fixed point the split
// cancels (nsgs subtracts E r of the last exchange), so the solution is W's own.
#include "engine/assemble_blocks.hpp"

#include <algorithm>

namespace delassus {

PetscErrorCode AssembleMassSplit(const World &w, const Decomposition &dec, const std::vector<PetscMPIInt> &grank,
                                 Assembly *a) {
  const AssembleWork &wk = a->work;
  const Contacts &c = w.c;
  const PetscInt nc = c.size(), ns = w.s.size();
  std::vector<PetscMPIInt> ranks;
  std::vector<double> extra(ns, 0); // n - 1 for a sphere that contacts of n ranks touch
  PetscFunctionBeginUser;
  for (PetscInt b = 0; b < ns; b++) {
    ranks.clear();
    for (PetscInt e = wk.start[b]; e < wk.start[b + 1]; e++) {
      const PetscInt l = wk.list[e] >> 1;
      ranks.push_back(l < nc ? dec.rank() : grank[l - nc]);
    }
    std::sort(ranks.begin(), ranks.end());
    extra[b] = (double)(std::unique(ranks.begin(), ranks.end()) - ranks.begin()) - 1;
  }
  auto split = [&](PetscInt b) { return b < ns ? std::max(extra[b], 0.0) : 0.0; };
  // A block of two local contacts changes where the body they share is split.
  auto changes = [&](PetscInt k, uint8_t code) {
    return ((code & kShareI) && split(c.i[k]) > 0) || ((code & kShareJ) && split(c.j[k]) > 0);
  };
  std::vector<PetscInt> nnz(nc, 0);
  for (PetscInt k = 0; k < nc; k++)
    for (PetscInt e = wk.rowptr[k]; e < wk.rowptr[k + 1]; e++)
      if (wk.cols[e] < nc && changes(k, wk.code[e])) nnz[k]++;
  Mat E;
  PetscCall(MatCreateSeqBAIJ(PETSC_COMM_SELF, 3, 3 * nc, 3 * nc, 0, nnz.data(), &E));
  PetscCall(MatSetOption(E, MAT_ROW_ORIENTED, PETSC_FALSE)); // blocks column-major
  double blk[9];
  for (PetscInt k = 0; k < nc; k++) {
    if (!nnz[k]) continue;
    RowMass m = RowMassOf(w, k, true);
    const double si = split(c.i[k]), sj = split(c.j[k]);
    m.ti *= si, m.ci *= si, m.tj *= sj, m.cj *= sj;
    for (PetscInt e = wk.rowptr[k]; e < wk.rowptr[k + 1]; e++) {
      const PetscInt l = wk.cols[e];
      if (l >= nc || !changes(k, wk.code[e])) continue;
      DelassusBlock(wk.frame[k].data(), wk.frame[l].data(), m, wk.code[e], blk);
      PetscCall(MatSetValuesBlocked(E, 1, &k, 1, &l, blk, INSERT_VALUES));
    }
  }
  PetscCall(MatAssemblyBegin(E, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(E, MAT_FINAL_ASSEMBLY));
  PetscCall(MatDestroy(&a->fc.Esplit));
  a->fc.Esplit = E;
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
