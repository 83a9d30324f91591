// FCSolver's common part: options, the solve wrapper (timing, warm start, independent
// residual, on-failure policy), convergence test, monitor and view.
#include "solvers/fc.hpp"

#include <cmath>

namespace delassus {

const char *FCReasonName(FCReason r) {
  switch (r) {
  case FCReason::iterating: return "iterating";
  case FCReason::converged_rtol: return "converged_rtol";
  case FCReason::converged_atol: return "converged_atol";
  case FCReason::converged_trivial: return "converged_trivial";
  case FCReason::diverged_max_it: return "diverged_max_it";
  case FCReason::diverged_nan: return "diverged_nan";
  case FCReason::diverged_local: return "diverged_local";
  case FCReason::diverged_line_search: return "diverged_line_search";
  case FCReason::diverged_linear_solve: return "diverged_linear_solve";
  case FCReason::diverged_breakdown: return "diverged_breakdown";
  }
  return "unknown";
}

PetscErrorCode FCSolver::setFromOptions(const char *prefix) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm_, prefix, "Frictional-contact solver options", "FC");
  PetscCall(setFromOptionsItems(PetscOptionsObject, prefix));
  PetscOptionsEnd();
  PetscCall(checkOptions());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCSolver::setFromOptionsItems(PetscOptionItems *PetscOptionsObject, const char *prefix) {
  PetscFunctionBeginUser;
  prefix_ = prefix ? prefix : "";
  const char *residuals[] = {"plain", "siconos"};
  const char *failures[] = {"continue", "warn", "abort"};
  PetscInt ires = (PetscInt)residual_kind_, ifail = (PetscInt)on_failure_;
  PetscBool monitor = monitor_ ? PETSC_TRUE : PETSC_FALSE, view = view_ ? PETSC_TRUE : PETSC_FALSE;
  PetscBool warm = warm_start_ ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsReal("-rtol", "Tolerance on the scaled natural-map residual", "FCSolver",
                             rtol_, &rtol_, nullptr));
  PetscCall(PetscOptionsReal("-atol", "Tolerance on the unscaled natural-map residual e(r)",
                             "FCSolver", atol_, &atol_, &atol_given_));
  PetscCall(PetscOptionsInt("-max_it", "Maximum iterations (sweeps, Newton steps)", "FCSolver",
                            max_it_, &max_it_, nullptr));
  PetscCall(PetscOptionsEList("-residual", "Scaling of the residual", "FCSolver", residuals, 2,
                              residuals[ires], &ires, nullptr));
  PetscCall(PetscOptionsBool("-monitor", "Print iteration and residual", "FCSolver", monitor,
                             &monitor, nullptr));
  PetscCall(PetscOptionsBool("-view", "View the solver after setup", "FCSolver", view, &view,
                             nullptr));
  PetscCall(PetscOptionsBool("-warm_start", "Start from the given r (else from r = 0)",
                             "FCSolver", warm, &warm, nullptr));
  PetscCall(PetscOptionsEList("-on_failure", "What a failed solve does", "FCSolver", failures, 3,
                              failures[ifail], &ifail, nullptr));
  // The common settings are final before the implementation reads its own options (composite
  // solvers such as fallback hand them to their stages there).
  residual_kind_ = (FCResidualKind)ires;
  on_failure_ = (FCOnFailure)ifail;
  monitor_ = monitor;
  view_ = view;
  warm_start_ = warm;
  PetscCall(setFromOptionsImpl(PetscOptionsObject));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCSolver::checkOptions() {
  PetscFunctionBeginUser;
  PetscCheck(rtol_ >= 0 && atol_ >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-%srtol and -%satol must be non-negative (got %g, %g)", prefix_.c_str(),
             prefix_.c_str(), (double)rtol_, (double)atol_);
  // 0 iterations would return the start r unchanged every step: a run that never moves on.
  PetscCheck(max_it_ >= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-%smax_it must be at least 1 (got %" PetscInt_FMT ")", prefix_.c_str(), max_it_);
  if (view_) PetscCall(this->view(PETSC_VIEWER_STDOUT_(comm_)));
  PetscFunctionReturn(PETSC_SUCCESS);
}

FCReason FCSolver::checkConvergence(PetscInt it, PetscReal scaled, PetscReal e,
                                    FCResult *res) const {
  if (record_history_ || monitor_) {
    res->history.push_back(scaled);
    res->history_seconds.push_back(MPI_Wtime() - t_start_);
    res->history_iterations.push_back(it);
  }
  if (monitor_)
    (void)PetscPrintf(comm_, "  %s %s it %4" PetscInt_FMT " residual %.6e error %.6e\n",
                      prefix_.c_str(), type_.c_str(), it, (double)scaled, (double)e);
  if (std::isnan(scaled) || std::isinf(scaled)) return FCReason::diverged_nan;
  if (scaled <= rtol_) return FCReason::converged_rtol;
  if (e <= atol_) return FCReason::converged_atol;
  if (it >= max_it_) return FCReason::diverged_max_it;
  return FCReason::iterating;
}

PetscErrorCode FCSolver::solve(const FCProblem &p, Vec r, Vec u, FCResult *res) {
  PetscFunctionBeginUser;
  *res = FCResult{};
  t_start_ = MPI_Wtime();
  PetscCall(PetscLogEventBegin(FC_Solve, 0, 0, 0, 0));
  if (!warm_start_) PetscCall(VecZeroEntries(r));
  if (p.nc == 0) {
    res->reason = FCReason::converged_trivial;
  } else {
    PetscCall(solveImpl(p, r, u, res));
    // The solver's own estimate is not trusted: recompute u and the residual from r.
    PetscReal scaled, e;
    PetscCall(FCResidual(p, r, u, residual_kind_, &scaled, &e));
    res->residual = scaled;
    res->error = e;
    if (!std::isfinite(scaled)) res->reason = FCReason::diverged_nan; // Inf is no better than NaN
  }
  res->seconds = MPI_Wtime() - t_start_;
  PetscCall(PetscLogEventEnd(FC_Solve, 0, 0, 0, 0));
  if (!FCReasonConverged(res->reason)) {
    PetscCheck(on_failure_ != FCOnFailure::abort, comm_, PETSC_ERR_NOT_CONVERGED,
               "%s: -%stype %s did not converge: %s after %" PetscInt_FMT
               " iterations, residual %g (-%son_failure abort)",
               p.name.c_str(), prefix_.c_str(), type_.c_str(), FCReasonName(res->reason),
               res->iterations, (double)res->residual, prefix_.c_str());
    PetscCheck(res->reason != FCReason::diverged_nan, comm_, PETSC_ERR_FP,
               "%s: -%stype %s produced NaN/Inf impulses after %" PetscInt_FMT " iterations",
               p.name.c_str(), prefix_.c_str(), type_.c_str(), res->iterations);
    if (on_failure_ == FCOnFailure::warn)
      PetscCall(PetscPrintf(comm_,
                            "WARNING %s: -%stype %s: %s after %" PetscInt_FMT
                            " iterations, residual %g\n",
                            p.name.c_str(), prefix_.c_str(), type_.c_str(),
                            FCReasonName(res->reason), res->iterations, (double)res->residual));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCSolver::view(PetscViewer viewer) const {
  PetscFunctionBeginUser;
  const char *residuals[] = {"plain", "siconos"};
  const char *failures[] = {"continue", "warn", "abort"};
  PetscCall(PetscViewerASCIIPrintf(viewer, "FCSolver Object: (%s) type %s\n", prefix_.c_str(),
                                   type_.c_str()));
  PetscCall(PetscViewerASCIIPushTab(viewer));
  PetscCall(PetscViewerASCIIPrintf(viewer,
                                   "rtol %g atol %g max_it %" PetscInt_FMT
                                   " residual %s warm_start %d on_failure %s\n",
                                   (double)rtol_, (double)atol_, max_it_,
                                   residuals[(int)residual_kind_], (int)warm_start_,
                                   failures[(int)on_failure_]));
  PetscCall(viewImpl(viewer));
  PetscCall(PetscViewerASCIIPopTab(viewer));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
