// fallback: a chain of solvers tried in turn (-<p>fallback_types newton_ac,nsgs). Stage k is a
// full solver with options prefix <p>fallback_<k>_ (-fc_fallback_0_max_it 50,
// -fc_fallback_0_newton_snes_linesearch_type l2, -fc_fallback_1_nsgs_omega 1.3 ...); it starts
// with the chain's common settings (rtol, atol, max_it, residual, monitor) which its own
// options override. Each stage starts from the best iterate so far (smallest residual, in the
// chain's residual); the chain stops at the first stage that converges and returns the best
// iterate otherwise. Iterations are summed over the stages that ran.
#include "solvers/fc.hpp"

#include <limits>

namespace delassus {

namespace {

PetscLogEvent FC_Fallback_Stage = 0;

class FCFallback : public FCSolver {
public:
  using FCSolver::FCSolver;
  ~FCFallback() override { (void)VecDestroy(&best_); }
  void setAtol(PetscReal atol) override {
    FCSolver::setAtol(atol);
    for (auto &s : stages_) s->setAtol(atol);
  }

protected:
  PetscErrorCode setFromOptionsImpl(PetscOptionItems *PetscOptionsObject) override {
    constexpr PetscInt kMax = 16;
    char *names[kMax];
    PetscInt n = kMax;
    PetscBool set;
    PetscFunctionBeginUser;
    if (!FC_Fallback_Stage)
      PetscCall(PetscLogEventRegister("FCFallbackStage", MAT_CLASSID, &FC_Fallback_Stage));
    PetscOptionsHeadBegin(PetscOptionsObject, "Fallback chain options");
    const std::string help = "Solvers tried in turn (comma separated; of: " + FCRegisteredTypesText() + ")";
    PetscCall(PetscOptionsStringArray("-fallback_types", help.c_str(), "FCFallback", names, &n, &set));
    PetscOptionsHeadEnd();
    if (set) {
      types_.clear();
      for (PetscInt k = 0; k < n; k++) {
        types_.emplace_back(names[k]);
        PetscCall(PetscFree(names[k]));
      }
    }
    PetscCheck(!types_.empty(), comm_, PETSC_ERR_ARG_WRONG,
               "-%sfallback_types needs at least one solver type", prefix_.c_str());
    stages_.clear();
    for (size_t k = 0; k < types_.size(); k++) {
      PetscCheck(types_[k] != "fallback", comm_, PETSC_ERR_ARG_WRONG,
                 "-%sfallback_types: a fallback chain cannot contain another one", prefix_.c_str());
      std::unique_ptr<FCSolver> s;
      PetscCall(FCSolverCreate(comm_, types_[k].c_str(), &s));
      s->copyCommonSettings(*this);
      const std::string sp = prefix_ + "fallback_" + std::to_string(k) + "_";
      PetscCall(s->setFromOptions(sp.c_str()));
      s->setWarmStart(true);              // the chain decides where each stage starts
      s->setOnFailure(FCOnFailure::cont); // and reports failure once, at its end
      stages_.push_back(std::move(s));
    }
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode viewImpl(PetscViewer v) const override {
    PetscFunctionBeginUser;
    PetscCall(PetscViewerASCIIPrintf(v, "fallback chain of %d stages\n", (int)stages_.size()));
    for (size_t k = 0; k < stages_.size(); k++) {
      PetscCall(PetscViewerASCIIPrintf(v, "stage %d:\n", (int)k));
      PetscCall(PetscViewerASCIIPushTab(v));
      PetscCall(stages_[k]->view(v));
      if (k < last_.size())
        PetscCall(PetscViewerASCIIPrintf(v,
                                         "last solve: %s after %" PetscInt_FMT
                                         " iterations, residual %g\n",
                                         FCReasonName(last_[k].reason), last_[k].iterations,
                                         (double)last_[k].residual));
      PetscCall(PetscViewerASCIIPopTab(v));
    }
    if (!last_.empty()) {
      if (converged_stage_ >= 0)
        PetscCall(PetscViewerASCIIPrintf(v, "last solve converged in stage %d (%s)\n",
                                         converged_stage_, types_[converged_stage_].c_str()));
      else PetscCall(PetscViewerASCIIPrintf(v, "last solve: no stage converged\n"));
    }
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode solveImpl(const FCProblem &p, Vec r, Vec u, FCResult *res) override {
    PetscFunctionBeginUser;
    PetscCall(VecDestroy(&best_));
    PetscCall(VecDuplicate(r, &best_));
    PetscReal best = std::numeric_limits<PetscReal>::infinity();
    FCReason reason = FCReason::diverged_max_it;
    PetscInt total = 0;
    converged_stage_ = -1;
    last_.clear();
    for (size_t k = 0; k < stages_.size(); k++) {
      if (k > 0) PetscCall(VecCopy(best_, r));
      FCResult sr;
      stages_[k]->setRecordHistory(record_history_ || monitor_);
      const PetscReal t0 = MPI_Wtime() - t_start_;
      PetscCall(PetscLogEventBegin(FC_Fallback_Stage, 0, 0, 0, 0));
      PetscCall(stages_[k]->solve(p, r, u, &sr));
      PetscCall(PetscLogEventEnd(FC_Fallback_Stage, 0, 0, 0, 0));
      for (size_t i = 0; i < sr.history.size(); i++) {
        res->history.push_back(sr.history[i]);
        res->history_seconds.push_back(t0 + sr.history_seconds[i]);
        if (i < sr.history_iterations.size())
          res->history_iterations.push_back(total + sr.history_iterations[i]);
      }
      total += sr.iterations;
      // Compare stages in the chain's residual (a stage may have been given another one).
      PetscReal scaled, e;
      PetscCall(FCResidual(p, r, u, residual_kind_, &scaled, &e));
      if (scaled < best) {
        best = scaled;
        PetscCall(VecCopy(r, best_));
      }
      last_.push_back(sr);
      reason = sr.reason;
      if (monitor_)
        PetscCall(PetscPrintf(comm_,
                              "  %s fallback stage %d (%s): %s after %" PetscInt_FMT
                              " iterations, residual %.6e\n",
                              prefix_.c_str(), (int)k, types_[k].c_str(), FCReasonName(sr.reason),
                              sr.iterations, (double)scaled));
      if (FCReasonConverged(sr.reason)) {
        converged_stage_ = (int)k;
        break;
      }
    }
    if (converged_stage_ < 0) PetscCall(VecCopy(best_, r));
    res->iterations = total;
    res->reason = reason;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

private:
  std::vector<std::string> types_ = {"newton_ac", "nsgs"};
  std::vector<std::unique_ptr<FCSolver>> stages_;
  std::vector<FCResult> last_;
  int converged_stage_ = -1;
  Vec best_ = nullptr;
};

} // namespace

std::unique_ptr<FCSolver> FCCreate_fallback(MPI_Comm comm) {
  return std::make_unique<FCFallback>(comm);
}

} // namespace delassus
