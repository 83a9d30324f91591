// FCProblem::Esplit: the mass split of the bodies that contacts of several ranks touch. nsgs
// solves a rank's contacts by Gauss–Seidel between two exchanges; with the true masses every
// rank would answer the whole of such a grain's motion and the ranks' answers would add up to
// n times it (on the small split-bottom cell nsgs did not converge on 2 ranks). With 1/n of
// the mass on each of the n ranks the answers add up to one; at the fixed point the split
// cancels (nsgs subtracts E r of the last exchange), so the solution is W's own. With colours
// (FCProblem::colour: nsgs sweeps them one after the other, an exchange between) only the
// contacts of one colour answer together: a body is split among the ranks whose contacts of
// the sweeping contact's colour touch it, and E couples contacts of one colour only.
#include "engine/assemble_blocks.hpp"

#include <algorithm>

namespace delassus {

PetscErrorCode AssembleMassSplit(const World &w, const Decomposition &dec, const std::vector<PetscMPIInt> &grank,
                                 const std::vector<PetscInt> &gcolour, Assembly *a) {
  const AssembleWork &wk = a->work;
  const Contacts &c = w.c;
  const PetscInt nc = c.size(), ns = w.s.size(), nk = a->fc.colours;
  const std::vector<PetscInt> &colour = a->fc.colour;
  auto colourOf = [&](PetscInt l) { return l < nc ? (colour.empty() ? 0 : colour[l]) : gcolour[l - nc]; };
  std::vector<std::pair<PetscInt, PetscMPIInt>> ranks; // (colour, rank) of each contact on a sphere
  std::vector<double> extra(ns * nk, 0); // n - 1 for a sphere that contacts of one colour on n ranks touch
  PetscFunctionBeginUser;
  for (PetscInt b = 0; b < ns; b++) {
    ranks.clear();
    for (PetscInt e = wk.start[b]; e < wk.start[b + 1]; e++) {
      const PetscInt l = wk.list[e] >> 1;
      ranks.emplace_back(colourOf(l), l < nc ? dec.rank() : grank[l - nc]);
    }
    std::sort(ranks.begin(), ranks.end());
    ranks.erase(std::unique(ranks.begin(), ranks.end()), ranks.end());
    for (const auto &cr : ranks) extra[b * nk + cr.first] += 1;
    for (PetscInt k = 0; k < nk; k++) extra[b * nk + k] = std::max(extra[b * nk + k] - 1, 0.0);
  }
  // The split of body b seen by contact k (its colour's).
  auto split = [&](PetscInt k, PetscInt b) { return b < ns ? extra[b * nk + colourOf(k)] : 0.0; };
  // A block of two local contacts of one colour changes where the body they share is split.
  auto changes = [&](PetscInt k, PetscInt l, uint8_t code) {
    return colourOf(l) == colourOf(k) &&
           (((code & kShareI) && split(k, c.i[k]) > 0) || ((code & kShareJ) && split(k, c.j[k]) > 0));
  };
  std::vector<PetscInt> nnz(nc, 0);
  for (PetscInt k = 0; k < nc; k++)
    for (PetscInt e = wk.rowptr[k]; e < wk.rowptr[k + 1]; e++)
      if (wk.cols[e] < nc && changes(k, wk.cols[e], wk.code[e])) nnz[k]++;
  Mat E;
  PetscCall(MatCreateSeqBAIJ(PETSC_COMM_SELF, 3, 3 * nc, 3 * nc, 0, nnz.data(), &E));
  PetscCall(MatSetOption(E, MAT_ROW_ORIENTED, PETSC_FALSE)); // blocks column-major
  double blk[9];
  for (PetscInt k = 0; k < nc; k++) {
    if (!nnz[k]) continue;
    RowMass m = RowMassOf(w, k, true);
    const double si = split(k, c.i[k]), sj = split(k, c.j[k]);
    m.ti *= si, m.ci *= si, m.tj *= sj, m.cj *= sj;
    for (PetscInt e = wk.rowptr[k]; e < wk.rowptr[k + 1]; e++) {
      const PetscInt l = wk.cols[e];
      if (l >= nc || !changes(k, l, wk.code[e])) continue;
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
