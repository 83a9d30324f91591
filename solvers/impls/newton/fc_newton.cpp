// The SNES plumbing shared by newton_ac and newton_fb (see fc_newton.hpp).
#include "solvers/impls/newton/fc_newton.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace delassus {

namespace {

PetscLogEvent FC_Newton_Function = 0, FC_Newton_Jacobian = 0, FC_Newton_LinearSolve = 0;

PetscErrorCode NewtonLogEventsRegister() {
  PetscFunctionBeginUser;
  if (FC_Newton_Function) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscLogEventRegister("FCNewtonFunc", SNES_CLASSID, &FC_Newton_Function));
  PetscCall(PetscLogEventRegister("FCNewtonJac", SNES_CLASSID, &FC_Newton_Jacobian));
  PetscCall(PetscLogEventRegister("FCNewtonLinSolve", SNES_CLASSID, &FC_Newton_LinearSolve));
  PetscFunctionReturn(PETSC_SUCCESS);
}

const char *const kRhoStrategies[] = {"constant", "spectral", "split"};

// Largest eigenvalue of the symmetric part of an n x n (n = 2, 3) sub-block of a column-major
// 3x3 block, starting at row/column k0.
PetscReal LambdaMax(const PetscScalar *blk, int k0, int n) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++)
      S(i, j) = 0.5 * (blk[3 * (k0 + j) + k0 + i] + blk[3 * (k0 + i) + k0 + j]);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S.topLeftCorner(n, n),
                                                    Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

// J_k = A_i W_k for every block k of row i of a SeqBAIJ part, plus B_i on the diagonal block
// (diag[i] >= 0). Both parts have the same structure (J is a duplicate of W).
PetscErrorCode FillJacobianPart(Mat Wpart, Mat Jpart, const std::vector<PetscInt> *diag,
                                const std::vector<PetscReal> &AB) {
  PetscInt n;
  const PetscInt *ia, *ja;
  PetscBool done;
  PetscScalar *wa, *a;
  PetscFunctionBeginUser;
  PetscCall(MatGetRowIJ(Wpart, 0, PETSC_FALSE, PETSC_TRUE, &n, &ia, &ja, &done));
  PetscCheck(done, PETSC_COMM_SELF, PETSC_ERR_SUP, "W's local part is not block CSR");
  PetscCall(MatSeqBAIJGetArray(Wpart, &wa));
  PetscCall(MatSeqBAIJGetArray(Jpart, &a));
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal *Ai = AB.data() + 18 * i, *Bi = Ai + 9;
    for (PetscInt k = ia[i]; k < ia[i + 1]; k++) {
      const PetscScalar *Wk = wa + 9 * k;
      PetscScalar *Jk = a + 9 * k;
      for (int c = 0; c < 3; c++)
        for (int rr = 0; rr < 3; rr++)
          Jk[3 * c + rr] = Ai[rr] * Wk[3 * c] + Ai[3 + rr] * Wk[3 * c + 1] + Ai[6 + rr] * Wk[3 * c + 2];
      if (diag && k == (*diag)[i])
        for (int m = 0; m < 9; m++) Jk[m] += Bi[m];
    }
  }
  PetscCall(MatSeqBAIJRestoreArray(Jpart, &a));
  PetscCall(MatSeqBAIJRestoreArray(Wpart, &wa));
  PetscCall(MatRestoreRowIJ(Wpart, 0, PETSC_FALSE, PETSC_TRUE, &n, &ia, &ja, &done));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

FCNewton::~FCNewton() {
  (void)cleanUp();
  (void)SNESDestroy(&snes_);
}

PetscErrorCode FCNewton::setFromOptionsImpl(PetscOptionItems *PetscOptionsObject) {
  PetscInt is = (PetscInt)rho_strategy_;
  PetscMPIInt size;
  PetscFunctionBeginUser;
  PetscCall(NewtonLogEventsRegister());
  PetscOptionsHeadBegin(PetscOptionsObject, "Semismooth Newton options");
  PetscCall(PetscOptionsEList("-newton_rho_strategy", "Per-contact scaling of u in the function",
                              "FCNewton", kRhoStrategies, splitRhoAllowed() ? 3 : 2,
                              kRhoStrategies[is], &is, nullptr));
  PetscCall(PetscOptionsReal("-newton_rho", "Factor c of the rho strategy", "FCNewton",
                             rho_scale_, &rho_scale_, nullptr));
  PetscCall(PetscOptionsReal("-newton_prox", "Proximal regularization s of the Newton matrix (0: none)",
                             "FCNewton", prox_, &prox_, &prox_set_));
  PetscCall(PetscOptionsReal("-newton_prox_min", "Floor of the proximal regularization",
                             "FCNewton", prox_min_, &prox_min_, nullptr));
  PetscCall(PetscOptionsReal("-newton_prox_power", "Exponent p of s_k = s (|F_k|/|F_0|)^p",
                             "FCNewton", prox_power_, &prox_power_, nullptr));
  PetscCall(PetscOptionsInt("-newton_ls_memory", "Merits remembered by the nonmonotone line search",
                            "FCNewton", ls_memory_, &ls_memory_, nullptr));
  PetscCall(PetscOptionsInt("-newton_large_min_contacts",
                            "From this many contacts on: -newton_large_prox and LU through MUMPS (-1: never)",
                            "FCNewton", large_min_contacts_, &large_min_contacts_, nullptr));
  PetscCall(PetscOptionsReal("-newton_large_prox", "Proximal regularization s on large problems unless -newton_prox is given",
                             "FCNewton", large_prox_, &large_prox_, nullptr));
  PetscCall(PetscOptionsInt("-newton_iterative_min_contacts",
                            "From this many contacts on: GMRES + block ILU(0) with Eisenstat-Walker instead of LU (-1: never)",
                            "FCNewton", iterative_min_contacts_, &iterative_min_contacts_, nullptr));
  PetscCall(PetscOptionsReal("-newton_ls_alpha", "Armijo constant of the nonmonotone line search",
                             "FCNewton", ls_alpha_, &ls_alpha_, nullptr));
  PetscCall(setFromOptionsVariant(PetscOptionsObject));
  PetscOptionsHeadEnd();
  PetscCheck(ls_memory_ >= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-%snewton_ls_memory must be at least 1", prefix_.c_str());
  PetscCheck(prox_ >= 0 && prox_min_ >= 0 && large_prox_ >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-%snewton_prox, -%snewton_prox_min and -%snewton_large_prox must be non-negative",
             prefix_.c_str(), prefix_.c_str(), prefix_.c_str());
  PetscCheck(rho_scale_ > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-%snewton_rho must be positive, got %g", prefix_.c_str(), (double)rho_scale_);
  rho_strategy_ = (RhoStrategy)is;

  // The SNES with its defaults, then its own options so that they count as used.
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  if (!snes_) {
    KSP ksp;
    PC pc;
    SNESLineSearch ls;
    PetscCall(SNESCreate(comm_, &snes_));
    PetscCall(SNESSetType(snes_, SNESNEWTONLS));
    PetscCall(SNESGetLineSearch(snes_, &ls));
    PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHSHELL));
    PetscCall(SNESLineSearchShellSetUserFunc(ls, NonmonotoneLineSearch, this));
    PetscCall(SNESGetKSP(snes_, &ksp));
    PetscCall(KSPSetType(ksp, KSPPREONLY));
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PCSetType(pc, PCLU));
    if (size > 1) PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
    PetscCall(KSPSetPreSolve(ksp, PreLinearSolve, this));
    PetscCall(KSPSetPostSolve(ksp, PostLinearSolve, this));
    // Our test decides (natural-map residual, -fc_max_it); SNES's own caps stay out of the way.
    PetscCall(SNESSetTolerances(snes_, 0, 0, 0, 1000000000, -1));
  }
  const std::string sp = prefix_ + "newton_";
  PetscBool kset, pset, mset;
  PetscCall(PetscOptionsHasName(nullptr, sp.c_str(), "-ksp_type", &kset));
  PetscCall(PetscOptionsHasName(nullptr, sp.c_str(), "-pc_type", &pset));
  PetscCall(PetscOptionsHasName(nullptr, sp.c_str(), "-ksp_max_it", &mset));
  linear_user_set_ = kset || pset;
  ksp_max_it_set_ = mset;
  PetscCall(SNESSetOptionsPrefix(snes_, sp.c_str()));
  PetscCall(SNESSetFromOptions(snes_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCNewton::viewImpl(PetscViewer v) const {
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(v, "semismooth Newton on the %s function, rho %s (c = %g)\n",
                                   functionName(), kRhoStrategies[(int)rho_strategy_],
                                   (double)rho_scale_));
  PetscCall(PetscViewerASCIIPrintf(v, "proximal regularization s = %g, from %" PetscInt_FMT " contacts on %g%s (floor %g; last solve %g, last s %g)\n",
                                   (double)prox_, large_min_contacts_, (double)(prox_set_ ? prox_ : large_prox_),
                                   prox_set_ ? " (-newton_prox given)" : "", (double)prox_min_, (double)prox_solve_,
                                   (double)s_last_));
  PetscCall(viewVariant(v));
  if (!linear_user_set_)
    PetscCall(PetscViewerASCIIPrintf(v, "linear solve: LU, through MUMPS from %" PetscInt_FMT " contacts on; GMRES + block ILU(0), Eisenstat-Walker from %" PetscInt_FMT " on (last solve: %s)\n",
                                     large_min_contacts_, iterative_min_contacts_,
                                     linear_iterative_ ? "iterative" : "direct"));
  PetscCall(PetscViewerASCIIPrintf(v,
                                   "last solve: %" PetscInt_FMT " function evaluations, %" PetscInt_FMT
                                   " Jacobians, %" PetscInt_FMT " linear solves (%" PetscInt_FMT
                                   " Krylov iterations, at most %" PetscInt_FMT " in one)\n",
                                   nfunc_, njac_, nlin_, nkrylov_, nkrylov_max_));
  if (snes_) PetscCall(SNESView(snes_, v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Direct (preonly + LU) or inexact (GMRES + block ILU(0), EW) by the problem's size, unless the
// options chose the KSP/PC (see -newton_iterative_min_contacts in fc_newton.hpp).
PetscErrorCode FCNewton::setUpLinearSolver(PetscInt nc) {
  KSP ksp;
  PC pc;
  PetscMPIInt size;
  PetscFunctionBeginUser;
  const bool large = large_min_contacts_ >= 0 && nc >= large_min_contacts_;
  prox_solve_ = large && !prox_set_ ? large_prox_ : prox_;
  if (linear_user_set_) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  linear_iterative_ = iterative_min_contacts_ >= 0 && nc >= iterative_min_contacts_;
  PetscCall(SNESGetKSP(snes_, &ksp));
  PetscCall(KSPGetPC(ksp, &pc));
  if (linear_iterative_) {
    PetscCall(KSPSetType(ksp, KSPGMRES));
    // Block ILU(0) of the BAIJ J is one rank's; across ranks it is each rank's block (bjacobi).
    PetscCall(PCSetType(pc, size > 1 ? PCBJACOBI : PCILU));
    if (!ksp_max_it_set_) PetscCall(KSPSetTolerances(ksp, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT, 100));
    PetscCall(SNESKSPSetUseEW(snes_, PETSC_TRUE));
    PetscCall(SNESSetMaxLinearSolveFailures(snes_, 1000000000));
  } else {
    PetscCall(KSPSetType(ksp, KSPPREONLY));
    PetscCall(PCSetType(pc, PCLU));
#if defined(PETSC_HAVE_MUMPS)
    PetscCall(PCFactorSetMatSolverType(pc, size > 1 || large ? MATSOLVERMUMPS : MATSOLVERPETSC));
#else
    PetscCall(PCFactorSetMatSolverType(pc, size > 1 ? MATSOLVERMUMPS : MATSOLVERPETSC));
#endif
    PetscCall(SNESKSPSetUseEW(snes_, PETSC_FALSE));
    PetscCall(SNESSetMaxLinearSolveFailures(snes_, 1));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCNewton::cleanUp() {
  PetscFunctionBeginUser;
  if (snes_) PetscCall(SNESReset(snes_));
  PetscCall(MatDestroy(&J_));
  PetscCall(MatDestroy(&W_));
  PetscCall(VecDestroy(&F_));
  PetscCall(VecDestroy(&best_));
  Wd_ = Wo_ = Jd_ = Jo_ = nullptr;
  u_ = nullptr;
  p_ = nullptr;
  res_ = nullptr;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCNewton::setUpProblem(const FCProblem &p) {
  PetscBool mpi, seq;
  PetscInt bs;
  PetscFunctionBeginUser;
  // The Jacobian needs W's blocks: the low-rank term goes into them (its dense block is the
  // piston's true coupling, which the factorization sees anyway).
  PetscCall(FCProblemAssembled(p, &W_));
  PetscCall(PetscObjectTypeCompare((PetscObject)W_, MATMPIBAIJ, &mpi));
  PetscCall(PetscObjectTypeCompare((PetscObject)W_, MATSEQBAIJ, &seq));
  PetscCall(MatGetBlockSize(W_, &bs));
  PetscCheck((mpi || seq) && bs == 3, comm_, PETSC_ERR_SUP,
             "%s: -%stype %s needs W as (seq|mpi)baij with block size 3", p.name.c_str(),
             prefix_.c_str(), type_.c_str());
  p_ = &p;
  PetscCall(MatDuplicate(W_, MAT_DO_NOT_COPY_VALUES, &J_));
  if (mpi) {
    PetscCall(MatMPIBAIJGetSeqBAIJ(W_, &Wd_, &Wo_, nullptr));
    PetscCall(MatMPIBAIJGetSeqBAIJ(J_, &Jd_, &Jo_, nullptr));
  } else {
    Wd_ = W_;
    Jd_ = J_;
  }
  PetscCall(VecDuplicate(p.q, &F_));
  PetscCall(VecDuplicate(p.q, &best_));

  // Diagonal blocks: where they sit in the local part, and rho from them.
  PetscInt n;
  const PetscInt *ia, *ja;
  PetscBool done;
  PetscScalar *wa;
  PetscCall(MatGetRowIJ(Wd_, 0, PETSC_FALSE, PETSC_TRUE, &n, &ia, &ja, &done));
  PetscCheck(done, comm_, PETSC_ERR_SUP, "W's local part is not block CSR");
  PetscCall(MatSeqBAIJGetArray(Wd_, &wa));
  diag_.assign(n, -1);
  rho_.assign(3 * n, rho_scale_);
  PetscInt bad = -1;
  for (PetscInt i = 0; i < n; i++) {
    for (PetscInt k = ia[i]; k < ia[i + 1]; k++)
      if (ja[k] == i) diag_[i] = k;
    if (diag_[i] < 0) {
      bad = i;
      break;
    }
    const PetscScalar *D = wa + 9 * diag_[i];
    PetscReal *rho = rho_.data() + 3 * i;
    if (rho_strategy_ == RhoStrategy::spectral) {
      const PetscReal l = LambdaMax(D, 0, 3);
      if (l > 0) rho[0] = rho[1] = rho[2] = rho_scale_ / l;
    } else if (rho_strategy_ == RhoStrategy::split) {
      const PetscReal lt = LambdaMax(D, 1, 2);
      if (D[0] > 0) rho[0] = rho_scale_ / D[0];
      if (lt > 0) rho[1] = rho[2] = rho_scale_ / lt;
    }
  }
  PetscCall(MatSeqBAIJRestoreArray(Wd_, &wa));
  PetscCall(MatRestoreRowIJ(Wd_, 0, PETSC_FALSE, PETSC_TRUE, &n, &ia, &ja, &done));
  PetscCheck(bad < 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "%s: local contact %" PetscInt_FMT " has no diagonal block in W (-%stype %s)",
             p.name.c_str(), bad, prefix_.c_str(), type_.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// u_ = W r + q (a MatMult per call: cheap next to the factorization of J).
PetscErrorCode FCNewton::computeU(Vec r) {
  PetscFunctionBeginUser;
  PetscCall(MatMultAdd(p_->W, r, p_->q, u_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCNewton::FormFunction(SNES, Vec r, Vec F, void *ctx) {
  auto *self = static_cast<FCNewton *>(ctx);
  const PetscScalar *ra, *ua, *mua;
  PetscScalar *fa;
  PetscInt n;
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(FC_Newton_Function, 0, 0, 0, 0));
  PetscCall(self->computeU(r));
  PetscCall(VecGetLocalSize(self->p_->mu, &n));
  PetscCall(VecGetArrayRead(r, &ra));
  PetscCall(VecGetArrayRead(self->u_, &ua));
  PetscCall(VecGetArrayRead(self->p_->mu, &mua));
  PetscCall(VecGetArray(F, &fa));
  for (PetscInt a = 0; a < n; a++)
    self->contactFunction(mua[a], self->rho_.data() + 3 * a, ra + 3 * a, ua + 3 * a, fa + 3 * a,
                          nullptr, nullptr);
  PetscCall(VecRestoreArray(F, &fa));
  PetscCall(VecRestoreArrayRead(self->p_->mu, &mua));
  PetscCall(VecRestoreArrayRead(self->u_, &ua));
  PetscCall(VecRestoreArrayRead(r, &ra));
  self->nfunc_++;
  PetscCall(PetscLogEventEnd(FC_Newton_Function, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCNewton::FormJacobian(SNES, Vec r, Mat J, Mat, void *ctx) {
  auto *self = static_cast<FCNewton *>(ctx);
  const PetscScalar *ra, *ua, *mua;
  PetscInt n;
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(FC_Newton_Jacobian, 0, 0, 0, 0));
  PetscCall(self->computeU(r));
  PetscCall(VecGetLocalSize(self->p_->mu, &n));
  std::vector<PetscReal> AB(18 * n);
  PetscReal fsq = 0;
  PetscCall(VecGetArrayRead(r, &ra));
  PetscCall(VecGetArrayRead(self->u_, &ua));
  PetscCall(VecGetArrayRead(self->p_->mu, &mua));
  for (PetscInt a = 0; a < n; a++) {
    PetscReal F[3];
    self->contactFunction(mua[a], self->rho_.data() + 3 * a, ra + 3 * a, ua + 3 * a, F,
                          AB.data() + 18 * a, AB.data() + 18 * a + 9);
    fsq += F[0] * F[0] + F[1] * F[1] + F[2] * F[2];
  }
  PetscCall(VecRestoreArrayRead(self->p_->mu, &mua));
  PetscCall(VecRestoreArrayRead(self->u_, &ua));
  PetscCall(VecRestoreArrayRead(r, &ra));
  if (self->prox_solve_ > 0) {
    // B += A sigma (diagonal blocks only): the proximal term of W + sigma I.
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &fsq, 1, MPIU_REAL, MPIU_SUM, self->comm_));
    const PetscReal fn = std::sqrt(fsq);
    if (self->njac_ == 0) self->fnorm0_ = fn;
    const PetscReal ratio = self->fnorm0_ > 0 ? fn / self->fnorm0_ : 0;
    const PetscReal s = self->prox_solve_ * std::clamp(std::pow(ratio, self->prox_power_), std::min(self->prox_min_ / self->prox_solve_, (PetscReal)1), (PetscReal)1);
    self->s_last_ = s;
    for (PetscInt a = 0; a < n; a++) {
      PetscReal *A = AB.data() + 18 * a, *B = A + 9;
      const PetscReal *rho = self->rho_.data() + 3 * a;
      for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++) B[3 * j + i] += A[3 * j + i] * s / rho[j];
    }
  }
  PetscCall(FillJacobianPart(self->Wd_, self->Jd_, &self->diag_, AB));
  if (self->Wo_) PetscCall(FillJacobianPart(self->Wo_, self->Jo_, nullptr, AB));
  // The values changed behind J's back: assembling gives J a new state, so the PC refactors.
  PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  self->njac_++;
  PetscCall(PetscLogEventEnd(FC_Newton_Jacobian, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCNewton::PreLinearSolve(KSP, Vec, Vec, void *ctx) {
  PetscFunctionBeginUser;
  static_cast<FCNewton *>(ctx)->nlin_++;
  PetscCall(PetscLogEventBegin(FC_Newton_LinearSolve, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCNewton::PostLinearSolve(KSP ksp, Vec, Vec, void *ctx) {
  auto *self = static_cast<FCNewton *>(ctx);
  PetscInt its;
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventEnd(FC_Newton_LinearSolve, 0, 0, 0, 0));
  PetscCall(KSPGetIterationNumber(ksp, &its));
  self->nkrylov_ += its;
  self->nkrylov_max_ = std::max(self->nkrylov_max_, its);
  if (self->monitor_) { // the linear solve of each Newton step, under -<p>monitor
    KSPConvergedReason kr;
    PetscCall(KSPGetConvergedReason(ksp, &kr));
    PetscCall(PetscPrintf(self->comm_, "  %s %s linear solve %" PetscInt_FMT ": %" PetscInt_FMT " Krylov iterations, %s\n",
                          self->prefix_.c_str(), self->type_.c_str(), self->nlin_, its, KSPConvergedReasons[kr]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The stopping test: the natural-map residual of the current iterate, as every FC solver.
PetscErrorCode FCNewton::Converged(SNES snes, PetscInt it, PetscReal, PetscReal, PetscReal,
                                   SNESConvergedReason *reason, void *ctx) {
  auto *self = static_cast<FCNewton *>(ctx);
  Vec x;
  PetscReal scaled, e;
  PetscFunctionBeginUser;
  PetscCall(SNESGetSolution(snes, &x));
  PetscCall(self->computeU(x));
  PetscCall(FCResidualKnownU(*self->p_, x, self->u_, self->residual_kind_, &scaled, &e));
  if (scaled < self->best_residual_) { // NaN never is
    self->best_residual_ = scaled;
    PetscCall(VecCopy(x, self->best_));
  }
  FCReason fc;
  if (it == 0) { // the start: no history entry, only an early exit
    if (std::isnan(scaled) || std::isinf(scaled)) fc = FCReason::diverged_nan;
    else if (scaled <= self->rtol_) fc = FCReason::converged_rtol;
    else if (e <= self->atol_) fc = FCReason::converged_atol;
    else if (self->max_it_ == 0) fc = FCReason::diverged_max_it;
    else fc = FCReason::iterating;
  } else {
    fc = self->checkConvergence(it, scaled, e, self->res_);
  }
  self->fc_reason_ = fc;
  if (fc == FCReason::iterating) *reason = SNES_CONVERGED_ITERATING;
  else if (FCReasonConverged(fc)) *reason = SNES_CONVERGED_FNORM_ABS;
  else if (fc == FCReason::diverged_nan) *reason = SNES_DIVERGED_FNORM_NAN;
  else *reason = SNES_DIVERGED_MAX_IT;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCNewton::solveImpl(const FCProblem &p, Vec r, Vec u, FCResult *res) {
  SNESConvergedReason sreason;
  PetscInt it;
  PetscFunctionBeginUser;
  PetscCheck(snes_, comm_, PETSC_ERR_ORDER, "-%stype %s: call setFromOptions() before solve()",
             prefix_.c_str(), type_.c_str());
  PetscCall(setUpProblem(p));
  PetscCall(setUpLinearSolver(p.nc));
  u_ = u;
  res_ = res;
  best_residual_ = std::numeric_limits<PetscReal>::infinity();
  fc_reason_ = FCReason::iterating;
  nfunc_ = njac_ = nlin_ = nkrylov_ = nkrylov_max_ = 0;
  merits_.clear();
  PetscCall(SNESSetFunction(snes_, F_, FormFunction, this));
  PetscCall(SNESSetJacobian(snes_, J_, J_, FormJacobian, this));
  PetscCall(SNESSetConvergenceTest(snes_, Converged, this, nullptr));
  PetscCall(SNESSolve(snes_, nullptr, r));
  PetscCall(SNESGetConvergedReason(snes_, &sreason));
  PetscCall(SNESGetIterationNumber(snes_, &it));

  // Our test's verdict when it stopped the iteration, else why SNES stopped.
  FCReason reason = fc_reason_;
  if (reason == FCReason::iterating) {
    switch (sreason) {
    case SNES_DIVERGED_LINE_SEARCH:
    case SNES_DIVERGED_LOCAL_MIN: reason = FCReason::diverged_line_search; break;
    case SNES_DIVERGED_LINEAR_SOLVE: reason = FCReason::diverged_linear_solve; break;
    case SNES_DIVERGED_FNORM_NAN: reason = FCReason::diverged_nan; break;
    case SNES_DIVERGED_MAX_IT:
    case SNES_DIVERGED_FUNCTION_COUNT: reason = FCReason::diverged_max_it; break;
    default: reason = FCReason::diverged_breakdown; break;
    }
  }
  if (!FCReasonConverged(reason) && std::isfinite(best_residual_)) {
    // Hand back the best iterate seen; it is finite, so a NaN met on the way is a breakdown of
    // the method, not NaN impulses.
    PetscCall(VecCopy(best_, r));
    if (reason == FCReason::diverged_nan) reason = FCReason::diverged_breakdown;
    PetscCall(PetscInfo(snes_, "%s: Newton stopped (%s, SNES reason %s); best residual %g returned\n",
                        p.name.c_str(), FCReasonName(reason), SNESConvergedReasons[sreason],
                        (double)best_residual_));
  }
  res->iterations = it;
  res->reason = reason;
  PetscCall(cleanUp());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
