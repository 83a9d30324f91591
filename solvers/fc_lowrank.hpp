// The low-rank term U diag(C) U^T of W (fc.hpp) seen contact by contact, for the solvers that
// work on blocks: only the few contacts where U is nonzero (those of the low-rank body) carry
// a row block of U, so a sweep pays O(k) for them and nothing elsewhere.
#pragma once

#include "solvers/fc.hpp"

#include <vector>

namespace delassus {

struct FCLowRankRows {
  PetscInt k = 0;                // columns of U (0: no low-rank term)
  std::vector<PetscInt> contact; // local contacts with a nonzero row block of U, ascending
  std::vector<PetscInt> slot;    // per local contact: its index in `contact`, or -1
  std::vector<PetscScalar> u;    // 3 k per entry of `contact`: U(3 i + d, j) at 3 k e + k d + j
  std::vector<PetscScalar> c;    // C (k entries)
};

// Reads U and C of p (leaves lr empty, k = 0, when p has no low-rank term).
PetscErrorCode FCLowRankRowsGet(const FCProblem &p, FCLowRankRows *lr);
// A += U_e diag(C) U_e^T for entry e of lr.contact, A a 3x3 block (symmetric: either layout).
void FCLowRankAddBlock(const FCLowRankRows &lr, PetscInt e, PetscInt f, PetscScalar A[9]);

} // namespace delassus
