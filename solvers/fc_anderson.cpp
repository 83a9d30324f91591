#include "solvers/fc_anderson.hpp"
#include "solvers/fc_vec.hpp"

#include <Eigen/Dense>

#include <algorithm>

namespace delassus {

FCAnderson::~FCAnderson() { (void)destroy(); }

PetscErrorCode FCAnderson::destroy() {
  PetscFunctionBeginUser;
  if (m_) {
    PetscCall(VecDestroyVecs(m_, &dF_));
    PetscCall(VecDestroyVecs(m_, &dG_));
  }
  PetscCall(VecDestroy(&f_));
  PetscCall(VecDestroy(&f_prev_));
  PetscCall(VecDestroy(&g_prev_));
  m_ = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCAnderson::setUp(Vec tmpl, PetscInt m, PetscReal safeguard, PetscInt stall_sweeps) {
  PetscFunctionBeginUser;
  PetscCall(destroy());
  m_ = m, safeguard_ = safeguard, stall_sweeps_ = stall_sweeps;
  checks_.clear();
  PetscCall(VecDuplicateVecs(tmpl, m, &dF_));
  PetscCall(VecDuplicateVecs(tmpl, m, &dG_));
  PetscCall(VecDuplicate(tmpl, &f_));
  PetscCall(VecDuplicate(tmpl, &f_prev_));
  PetscCall(VecDuplicate(tmpl, &g_prev_));
  gram_.assign(m * m, 0);
  dots_.assign(m, 0);
  reset();
  mixes_ = restarts_ = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCAnderson::mix(const FCProblem &p, Vec x, Vec g) {
  PetscReal fn;
  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(f_, -1.0, x, g));
  PetscCall(VecNorm(f_, NORM_2, &fn));
  if (have_prev_ && last_mixed_ && fn > safeguard_ * fn_prev_) {
    count_ = head_ = 0; // the mixed step made things worse: keep g, start a new history
    restarts_++;
  } else if (have_prev_) {
    const PetscInt j = head_;
    PetscCall(VecWAXPY(dF_[j], -1.0, f_prev_, f_));
    PetscCall(VecWAXPY(dG_[j], -1.0, g_prev_, g));
    head_ = (head_ + 1) % m_;
    count_ = std::min(count_ + 1, m_);
    PetscCall(VecMDot(dF_[j], count_, dF_, dots_.data()));
    for (PetscInt i = 0; i < count_; i++) gram_[i + m_ * j] = gram_[j + m_ * i] = dots_[i];
  }
  PetscCall(VecCopy(f_, f_prev_));
  PetscCall(VecCopy(g, g_prev_));
  fn_prev_ = fn, have_prev_ = true, last_mixed_ = false;
  if (!count_ || fn == 0) PetscFunctionReturn(PETSC_SUCCESS);

  PetscCall(VecMDot(f_, count_, dF_, dots_.data()));
  Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> G(gram_.data(), count_, count_, Eigen::OuterStride<>(m_));
  // A relative Tikhonov term keeps nearly dependent differences (a stalled mode) harmless.
  Eigen::MatrixXd A = G;
  A.diagonal().array() += 1e-12 * A.diagonal().maxCoeff();
  const Eigen::VectorXd gamma = A.ldlt().solve(Eigen::Map<const Eigen::VectorXd>(dots_.data(), count_));
  PetscCheck(gamma.allFinite(), PetscObjectComm((PetscObject)g), PETSC_ERR_FP,
             "Anderson mixing: the least-squares coefficients are not finite (Gram matrix of %" PetscInt_FMT
             " differences singular)", count_);
  for (PetscInt i = 0; i < count_; i++) dots_[i] = -gamma[i];
  PetscCall(VecMAXPY(g, count_, dots_.data(), dG_));
  if (project_) PetscCall(FCProjectConeVec(p, g));
  last_mixed_ = true;
  mixes_++;
  PetscFunctionReturn(PETSC_SUCCESS);
}

bool FCAnderson::stalled(PetscInt it, PetscReal res) {
  checks_.emplace_back(it, res);
  if (stall_sweeps_ <= 0) return false;
  // The newest check at least stall_sweeps_ before this one.
  auto c = std::find_if(checks_.rbegin(), checks_.rend(), [&](const auto &x) { return x.first <= it - stall_sweeps_; });
  return c != checks_.rend() && res > (1 - 0.01) * c->second;
}

} // namespace delassus
