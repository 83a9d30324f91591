// nsgs across ranks (W as MATMPIBAIJ): Gauss–Seidel on a rank's own contacts, Jacobi on the
// coupling to other ranks' contacts, whose impulses (ghosts, gathered by a VecScatter over the
// off-diagonal part's column map) are exchanged before every sweep.
//
// A body that contacts of n ranks touch (a grain on a slab face; the piston, which touches
// every rank) would be answered n times between two exchanges: each rank's Gauss–Seidel removes
// the whole of its velocity error, and the sum overshoots n-fold. On the small split-bottom cell
// that diverged on 2 ranks (residual 1.1 after 3000 sweeps, grains exploding). With -fc_nsgs_split
// (default all) each rank sweeps on its share of such a body, 1/n of its mass: the grains' by
// FCProblem::Esplit (the engine knows which ranks touch a grain), the piston's as C n (n = the
// ranks holding rows of U). The sweep starts from c = q + W r of the last exchange minus the
// split's E r, so the split cancels at the fixed point: the solution is W's, for any n.
#pragma once

#include "solvers/fc.hpp"
#include "solvers/fc_lowrank.hpp"
#include "solvers/impls/nsgs_rows.hpp"
#include "solvers/local/fc_local.hpp"

#include <vector>

namespace delassus {

enum class NSGSSplit { none, piston, all };
extern const char *const NSGSSplitNames[];

class NSGSRanks {
public:
  ~NSGSRanks() { (void)reset(); }
  // From W's diagonal part Ad and off-diagonal part Ao (colmap: its global block columns).
  // *sweep: the operator the rank sweeps on (Ad + Esplit, or Ad itself; borrowed); lr's C is
  // scaled by the piston's split.
  // avx2: the coupling's block-row products with NSGSRowAVX2 (the sweep's -fc_nsgs_simd choice).
  PetscErrorCode setUp(const FCProblem &p, Mat Ad, Mat Ao, const PetscInt *colmap, NSGSSplit split, bool avx2,
                       FCLowRankRows *lr, Mat *sweep);
  PetscReal lowRankSplit() const { return lrsplit_; }
  // cbase = q + B r_ghost - E r for the rank's contacts rows[0..n), all of colour `colour`
  // (B: W's off-diagonal part). Only the ghosts that rows of this colour read are exchanged (a
  // scatter per colour: with the engine's colours, about half of them). Collective.
  PetscErrorCode coupling(Vec r, const PetscScalar *q, const PetscInt *rows, PetscInt n, PetscInt colour,
                          PetscScalar *cbase);
  PetscErrorCode reset();

private:
  PetscInt n_ = 0;
  FCBlockCSR B_, E_;
  Vec lvec_ = nullptr;
  std::vector<VecScatter> ghosts_; // per colour (one when the problem has none): the ghosts its rows read
  Mat sweep_ = nullptr; // Ad + Esplit (owned), or nullptr
  PetscReal lrsplit_ = 1;
  bool avx2_ = false;
};

} // namespace delassus
