#include "run/shadow.hpp"

namespace delassus {

ShadowSolvers::~ShadowSolvers() {
  (void)VecDestroy(&guess_);
  (void)VecDestroy(&r_);
  (void)VecDestroy(&u_);
}

PetscErrorCode ShadowSolvers::setFromOptions(const FCSolver &primary, Output *out) {
  char list[1024] = "";
  PetscBool set;
  PetscFunctionBeginUser;
  primary_ = &primary;
  out_ = out;
  PetscOptionsBegin(PETSC_COMM_WORLD, "fc_shadow_", "Shadow solvers", "FC");
  const std::string help = "Solvers that also solve every step's problem (comma list; of: " + FCRegisteredTypesText() +
                           "), never fed back";
  PetscCall(PetscOptionsString("-types", help.c_str(), "ShadowSolvers", list, list, sizeof(list), &set));
  PetscOptionsEnd();
  std::string all = list;
  for (size_t at = 0; at < all.size();) {
    size_t end = all.find(',', at);
    if (end == std::string::npos) end = all.size();
    const std::string type = all.substr(at, end - at);
    at = end + 1;
    if (type.empty()) continue;
    for (const Shadow &s : shadows_)
      PetscCheck(s.type != type, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG,
                 "-fc_shadow_types names %s twice (one shadow per type: its options are -fc_shadow_%s_*)",
                 type.c_str(), type.c_str());
    Shadow s;
    s.type = type;
    PetscCall(FCSolverCreate(PETSC_COMM_WORLD, type.c_str(), &s.solver));
    s.solver->copyCommonSettings(primary);
    s.solver->setRecordHistory(false);
    s.solver->setOnFailure(FCOnFailure::cont);
    const std::string prefix = "fc_shadow_" + type + "_";
    PetscCall(s.solver->setFromOptions(prefix.c_str()));
    s.own_atol = s.solver->atolGiven();
    shadows_.push_back(std::move(s));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The warm start the primary gets, kept for the shadows.
PetscErrorCode ShadowSolvers::beforeSolve(PetscInt, const FCProblem &p, Vec r) {
  PetscFunctionBeginUser;
  if (shadows_.empty()) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecDestroy(&guess_));
  PetscCall(VecDuplicate(r, &guess_));
  PetscCall(VecCopy(r, guess_));
  (void)p;
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Each shadow solves the same p from the kept guess into its own vectors.
PetscErrorCode ShadowSolvers::afterSolve(PetscInt, const FCProblem &p, Vec r, Vec, const FCResult &) {
  PetscFunctionBeginUser;
  if (shadows_.empty()) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecDestroy(&r_));
  PetscCall(VecDestroy(&u_));
  PetscCall(VecDuplicate(r, &r_));
  PetscCall(VecDuplicate(r, &u_));
  for (Shadow &s : shadows_) {
    if (!s.own_atol) s.solver->setAtol(primary_->atol());
    FCResult res;
    PetscCall(VecCopy(guess_, r_));
    PetscCall(s.solver->solve(p, r_, u_, &res));
    const std::string g = "shadow/" + s.type + "/";
    out_->recordExtra(g + "iterations", (double)res.iterations);
    out_->recordExtra(g + "residual", res.residual);
    out_->recordExtra(g + "reason", (double)res.reason);
    out_->recordExtra(g + "seconds", res.seconds);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
