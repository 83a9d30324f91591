// The default line search of the Newton solvers: nonmonotone Armijo backtracking (Grippo,
// Lampariello & Lucidi 1986) on the merit θ = ½‖F‖². A step r − λd is accepted when
//   θ(r − λd) ≤ max(θ of the last M iterates) − a λ F·(J d),
// with λ = 1, then safeguarded quadratic interpolation (λ ∈ [0.1, 0.5] of the previous one)
// down to the line search's minlambda (-<p>newton_snes_linesearch_minlambda) or its max_it.
// Why nonmonotone: a full semismooth Newton step often raises ‖F‖ for a step or two while it
// crosses kinks (contacts switching stick/slide/take-off) and then converges; a monotone search
// cuts such steps to tiny ones and stalls (PETSc's bt does on the Capsules problems).
#include "solvers/impls/newton/fc_newton.hpp"

#include <algorithm>
#include <cmath>

namespace delassus {

PetscErrorCode FCNewton::NonmonotoneLineSearch(SNESLineSearch ls, void *ctx) {
  auto *self = static_cast<FCNewton *>(ctx);
  SNES snes;
  Vec X, F, Y, W, G;
  Mat J;
  PetscReal xnorm, fnorm, ynorm, minlambda, maxstep, rtol, atol, ltol;
  PetscInt max_its;
  PetscViewer monitor;
  PetscFunctionBeginUser;
  PetscCall(SNESLineSearchGetSNES(ls, &snes));
  PetscCall(SNESLineSearchGetVecs(ls, &X, &F, &Y, &W, &G));
  PetscCall(SNESLineSearchGetNorms(ls, &xnorm, &fnorm, &ynorm));
  PetscCall(SNESLineSearchGetTolerances(ls, &minlambda, &maxstep, &rtol, &atol, &ltol, &max_its));
  PetscCall(SNESLineSearchGetDefaultMonitor(ls, &monitor));
  PetscCall(SNESGetJacobian(snes, &J, nullptr, nullptr, nullptr));
  PetscCall(SNESLineSearchSetReason(ls, SNES_LINESEARCH_SUCCEEDED));

  // Reference merit: the largest of the last M (the current one included).
  const PetscReal theta0 = 0.5 * fnorm * fnorm;
  self->merits_.push_back(theta0);
  if ((PetscInt)self->merits_.size() > self->ls_memory_) self->merits_.erase(self->merits_.begin());
  const PetscReal theta_ref = *std::max_element(self->merits_.begin(), self->merits_.end());
  // Slope of θ along −d (X − λY): −F·(J Y); −‖F‖² for an exact Newton step.
  PetscReal slope;
  PetscCall(MatMult(J, Y, W));
  PetscCall(VecDot(F, W, &slope));
  slope = std::max(slope, (PetscReal)0); // not a descent direction: rely on the nonmonotone slack

  PetscReal lambda = 1, gnorm = 0;
  bool ok = false;
  for (PetscInt k = 0; k < max_its && lambda >= minlambda; k++) {
    PetscCall(VecWAXPY(W, -lambda, Y, X));
    PetscCall(SNESComputeFunction(snes, W, G));
    PetscCall(VecNorm(G, NORM_2, &gnorm));
    const PetscReal theta = 0.5 * gnorm * gnorm;
    if (std::isfinite(theta) && theta <= theta_ref - self->ls_alpha_ * lambda * slope) {
      ok = true;
      if (monitor)
        PetscCall(PetscViewerASCIIPrintf(monitor, "      Line search (nonmonotone): accepted lambda %g, ‖F‖ %g -> %g (reference %g)\n",
                                         (double)lambda, (double)fnorm, (double)gnorm,
                                         (double)std::sqrt(2 * theta_ref)));
      break;
    }
    // Minimiser of the quadratic through θ0, −slope and θ(λ), kept in [0.1, 0.5] λ.
    PetscReal next = 0.5 * lambda;
    if (std::isfinite(theta)) {
      const PetscReal den = 2 * (theta - theta0 + lambda * slope);
      if (den > 0) next = std::clamp(lambda * lambda * slope / den, 0.1 * lambda, 0.5 * lambda);
    } else {
      next = 0.1 * lambda;
    }
    if (monitor)
      PetscCall(PetscViewerASCIIPrintf(monitor, "      Line search (nonmonotone): lambda %g rejected, ‖F‖ %g -> %g\n",
                                       (double)lambda, (double)fnorm, (double)gnorm));
    lambda = next;
  }
  if (!ok) {
    PetscCall(SNESLineSearchSetReason(ls, SNES_LINESEARCH_FAILED_REDUCT));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(VecCopy(W, X));
  PetscCall(VecCopy(G, F));
  PetscCall(VecScale(Y, lambda));
  PetscCall(VecNorm(X, NORM_2, &xnorm));
  PetscCall(SNESLineSearchSetLambda(ls, lambda));
  PetscCall(SNESLineSearchSetNorms(ls, xnorm, gnorm, ynorm * lambda));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
