// Anderson acceleration (type II, Walker & Ni 2011) of a fixed-point map x ← G(x) on contact
// impulses, e.g. one or a few NSGS sweeps. From the last m pairs of differences
// ΔF = [f_k − f_{k−1}], ΔG = [g_k − g_{k−1}] (g = G(x), f = g − x) it takes
//   γ = argmin ‖f_k − ΔF γ‖,   x_{k+1} = P_K(g_k − ΔG γ),
// with the m×m normal equations (Gram matrix of ΔF kept column by column, solved by Eigen).
// Safeguard: when ‖f‖ grows by more than the factor `safeguard` after a mixed step, the history
// is dropped and the plain iterate g is kept (nonsmooth changes of the contact status make old
// differences useless). The vector work is local loops, VecMDot and VecMAXPY (fc_anderson.cpp):
// it runs on any distribution of the contacts.
// Stall guard: on some shear steps the mixed iterates stop improving just above the tolerance
// (a contact switching status at every mix; measured: natural residual flat at 1.09x atol from
// sweep ~450 to the 3000 cap, while plain sweeps converge in 1671). stalled() is told the
// convergence checks and says when the residual fell by less than 1% over the last
// stall_sweeps sweeps: the caller then stops mixing (plain sweeps converge, slowly).
#pragma once

#include "solvers/fc.hpp"

#include <utility>
#include <vector>

namespace delassus {

class FCAnderson {
public:
  FCAnderson() = default;
  FCAnderson(const FCAnderson &) = delete;
  FCAnderson &operator=(const FCAnderson &) = delete;
  ~FCAnderson();

  // Vectors like tmpl, depth m >= 1; forgets any history. stall_sweeps 0: never stalled.
  PetscErrorCode setUp(Vec tmpl, PetscInt m, PetscReal safeguard, PetscInt stall_sweeps);
  // x: the point G was applied to; g = G(x), replaced by the next iterate (in K), which next
  // (if given, may be x: the start of the next application) receives too.
  PetscErrorCode mix(const FCProblem &p, Vec x, Vec g, Vec next = nullptr);
  void reset() { have_prev_ = false, count_ = head_ = 0; }
  // Whether the mixed iterate is projected on K (default): off for a map on other variables
  // (ADMM's Douglas-Rachford point, not an impulse).
  void setProject(bool on) { project_ = on; }
  // The residual res of a convergence check after `it` sweeps; true when mixing stalled.
  bool stalled(PetscInt it, PetscReal res);

  PetscInt mixes() const { return mixes_; }
  PetscInt restarts() const { return restarts_; }

private:
  PetscErrorCode destroy();

  PetscInt m_ = 0, stall_sweeps_ = 0, count_ = 0, head_ = 0, mixes_ = 0, restarts_ = 0;
  PetscReal safeguard_ = 1, fn_prev_ = 0;
  bool have_prev_ = false, last_mixed_ = false, project_ = true;
  Vec *dF_ = nullptr, *dG_ = nullptr;
  Vec f_ = nullptr, f_prev_ = nullptr, g_prev_ = nullptr;
  std::vector<PetscScalar> gram_, dots_; // m×m column-major, m
  std::vector<std::pair<PetscInt, PetscReal>> checks_; // (sweeps, residual) of each check
};

} // namespace delassus
