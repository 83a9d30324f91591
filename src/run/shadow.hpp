// Shadow solvers (-fc_shadow_types newton_ac,apgd): each step's frictional-contact problem is
// solved also by these solvers, from the same warm start, with options under
// -fc_shadow_<type>_ (default: the primary's tolerances, iteration cap and residual, failures
// silent), and their iterations, residual, reason (FCReason code) and seconds go to
// /timeseries/shadow/<type>/ of the run file. Their r is never fed back: the primary trajectory
// is the same with or without shadows.
#pragma once

#include "engine/step.hpp"
#include "io/output.hpp"
#include "solvers/fc.hpp"

#include <memory>
#include <string>
#include <vector>

namespace delassus {

class ShadowSolvers : public StepObserver {
public:
  ShadowSolvers() = default;
  ~ShadowSolvers() override;
  ShadowSolvers(const ShadowSolvers &) = delete;
  ShadowSolvers &operator=(const ShadowSolvers &) = delete;

  // Reads -fc_shadow_types and creates each solver; primary: the run's solver, whose
  // tolerances are the shadows' defaults (and whose per-step atol they follow unless given).
  PetscErrorCode setFromOptions(const FCSolver &primary, Output *out);
  bool active() const { return !shadows_.empty(); }
  PetscErrorCode beforeSolve(PetscInt step, const FCProblem &p, Vec r) override;
  PetscErrorCode afterSolve(PetscInt step, const FCProblem &p, Vec r, Vec u, const FCResult &res) override;

private:
  struct Shadow {
    std::string type;
    std::unique_ptr<FCSolver> solver;
    bool own_atol = false;
  };
  std::vector<Shadow> shadows_;
  const FCSolver *primary_ = nullptr;
  Output *out_ = nullptr;
  Vec guess_ = nullptr, r_ = nullptr, u_ = nullptr;
};

} // namespace delassus
