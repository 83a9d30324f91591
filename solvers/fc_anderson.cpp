#include "solvers/fc_anderson.hpp"
#include "solvers/fc_cone.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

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

// The elementwise work is one fused pass over the local arrays, before the dots, and the
// projection (with the copy to next) one after the update; the dots and the update stay
// PETSc's VecMDot and VecMAXPY, which are unrolled over several vectors (a hand-fused loop over
// a variable number of vectors cost 3x their instructions). The per-vector operations this
// replaced (three VecWAXPY, VecNorm, two VecCopy, the projection with std::hypot and the
// caller's VecCopy) were half of a mix. The new differences dF_j, dG_j are written into the slot
// j of the oldest pair before the safeguard is decided: a restart drops the whole history,
// slot j included, so writing it first is harmless.
PetscErrorCode FCAnderson::mix(const FCProblem &p, Vec x, Vec g, Vec next) {
  PetscInt n;
  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(g, &n));
  const PetscInt j = head_;
  PetscReal fn;
  {
    const PetscScalar *xa, *ga;
    PetscScalar *fp, *gp, *dFj = nullptr, *dGj = nullptr;
    PetscCall(VecGetArrayRead(x, &xa));
    PetscCall(VecGetArrayRead(g, &ga));
    PetscCall(VecGetArray(f_prev_, &fp));
    PetscCall(VecGetArray(g_prev_, &gp));
    PetscReal fn2 = 0;
    if (have_prev_) {
      PetscCall(VecGetArray(dF_[j], &dFj));
      PetscCall(VecGetArray(dG_[j], &dGj));
      for (PetscInt t = 0; t < n; t++) {
        const PetscScalar gt = ga[t], ft = gt - xa[t];
        fn2 += ft * ft;
        dFj[t] = ft - fp[t], dGj[t] = gt - gp[t];
        fp[t] = ft, gp[t] = gt;
      }
      PetscCall(VecRestoreArray(dG_[j], &dGj));
      PetscCall(VecRestoreArray(dF_[j], &dFj));
    } else {
      for (PetscInt t = 0; t < n; t++) {
        const PetscScalar gt = ga[t], ft = gt - xa[t];
        fn2 += ft * ft;
        fp[t] = ft, gp[t] = gt;
      }
    }
    PetscCall(VecRestoreArray(g_prev_, &gp));
    PetscCall(VecRestoreArray(f_prev_, &fp));
    PetscCall(VecRestoreArrayRead(g, &ga));
    PetscCall(VecRestoreArrayRead(x, &xa));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &fn2, 1, MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)g)));
    fn = std::sqrt(fn2);
  }
  if (have_prev_ && last_mixed_ && fn > safeguard_ * fn_prev_) {
    count_ = head_ = 0; // the mixed step made things worse: keep g, start a new history
    restarts_++;
  } else if (have_prev_) {
    head_ = (head_ + 1) % m_;
    count_ = std::min(count_ + 1, m_);
    PetscCall(VecMDot(dF_[j], count_, dF_, dots_.data()));
    for (PetscInt i = 0; i < count_; i++) gram_[i + m_ * j] = gram_[j + m_ * i] = dots_[i];
  }
  fn_prev_ = fn, have_prev_ = true, last_mixed_ = false;
  if (!count_ || fn == 0) {
    if (next) PetscCall(VecCopy(g, next));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscCall(VecMDot(f_prev_, count_, dF_, dots_.data())); // f_prev_ is f now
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
  if (project_ || next) {
    PetscScalar *ga, *na = nullptr;
    const PetscScalar *mua = nullptr;
    PetscCall(VecGetArray(g, &ga));
    if (next) PetscCall(VecGetArray(next, &na));
    if (project_) {
      PetscCall(VecGetArrayRead(p.mu, &mua));
      for (PetscInt a = 0; a < n / 3; a++) {
        PetscScalar *ga3 = ga + 3 * a;
        FCProjectCone(mua[a], ga3);
        if (na) na[3 * a] = ga3[0], na[3 * a + 1] = ga3[1], na[3 * a + 2] = ga3[2];
      }
      PetscCall(VecRestoreArrayRead(p.mu, &mua));
    } else {
      std::copy(ga, ga + n, na);
    }
    if (next) PetscCall(VecRestoreArray(next, &na));
    PetscCall(VecRestoreArray(g, &ga));
  }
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
