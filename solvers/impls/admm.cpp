// admm: alternating direction method of multipliers on the De Saxcé-shifted cone QP, with
// Nesterov-type acceleration and restart and residual balancing of the penalty rho, the method
// of Siconos' FC3D ADMM (Acary, Brémond, Huber: fc3d_admm.c, symmetric variant). Per iteration:
//   u   = W z + q,  q_s = q + [mu‖u_T‖, 0, 0]                 (De Saxcé shift of the iterate)
//   (W + rho I) r = −q_s + rho (ẑ − ξ̂)                      (KSP, warm-started: previous r)
//   z   = P_K(r + ξ̂),  ξ = ξ̂ + r − z                          (projection, scaled multiplier)
//   primal ‖r − z‖, dual rho‖ẑ − z‖: accelerate ẑ, ξ̂ while their squared sum drops by eta,
//   else restart from the previous z, ξ (O'Donoghue et al.'s fast ADMM with restart);
//   rho ×/÷ tau when the scaled primal/dual residuals are more than phi apart (He, Yang, Wang).
// Why ADMM here: from r = 0 its rate does not degrade with the ill-conditioning that stalls
// Gauss-Seidel on dense granular packings (Siconos' ADMM was the one method reaching 1e-6 on
// a shear step), and its cost is one solve with the SPD matrix W + rho I, factored once for
// as long as rho stays (with PETSc's LU on the 6 896-contact shear step: factorization 14-20 s, a solve 30 ms;
// CG + point-block Jacobi, which needs no factorization, costs 2x that per iteration).
// The iterate returned and tested is z (in K): the common residual of the FCSolver.
// Options (prefix <p>):
//   -<p>admm_rho c          initial rho = c · mean diag(W) (default 1)
//   -<p>admm_adapt 0|1      residual balancing of rho (default 0), -<p>admm_phi (10),
//                           -<p>admm_tau (2); rho stays within [1e-3, 1e3] of its start.
//                           Off by default: on the shared FCLIB set a fixed rho converged
//                           further (GranularFCC 1.5e-7 against 8.1e-5 in 5 000 iterations,
//                           Capsules-i101 converged against 4e-7), and every change of rho is
//                           a new factorization.
//   -<p>admm_accelerate 0|1 acceleration with restart (default 1), -<p>admm_eta (0.999)
//   -<p>admm_alpha a        over-relaxation x ← a x + (1 − a) ẑ (Eckstein-Bertsekas; default 1)
//   -<p>admm_anderson_m m   Anderson mixing (fc_anderson.hpp, no projection) of the
//                           Douglas-Rachford point t = x + ξ̂ (z = P_K(t), ξ = t − z), in place
//                           of the acceleration (default 0: off), -<p>admm_anderson_safeguard.
//                           Measured from r = 0 on the 6 890-contact shear step 1500 (Siconos
//                           residual after 50/300 iterations): default 1.7e-3/5.9e-4, m = 5
//                           1.9e-3/5.0e-4, m = 10 with safeguard 10 2.0e-3/4.8e-4; unaccelerated
//                           1.3e-3 at 300, with a = 1.6 1.0e-3 (a = 1.6 with the acceleration:
//                           7.9e-4, worse). On a 5-layer sphere pyramid (unit test) plain 1 595
//                           iterations, Anderson 246, a = 1.6 993. Not the default: every rate
//                           stays sublinear on shear steps (see docs/fc-tools.md).
//   -<p>admm_ksp_*, -<p>admm_pc_*   the linear solver: default preonly + Cholesky through
//                           CHOLMOD on one rank when W is symmetric (W + rho I is SPD; LU
//                           otherwise), LU through MUMPS on more,
//                           factored once per rho; an iterative KSP is warm-started from the
//                           previous r (rtol 1e-10). On the 6 890-contact shear step 1500 the
//                           CHOLMOD factorization takes 0.6 s CPU against 4.5 s for PETSc's
//                           LU (-<p>admm_mat_type baij -<p>admm_pc_type lu), a solve 21 against
//                           35 Mflop, the same iterates.
//   -<p>admm_mat_type aij|sbaij|baij   storage of W + rho I handed to the KSP when the
//                           KSP/PC are chosen by options (default baij).
#include "solvers/fc.hpp"
#include "solvers/fc_anderson.hpp"
#include "solvers/fc_vec.hpp"

#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace delassus {

namespace {

PetscLogEvent FC_ADMM_LinearSolve = 0;

class FCADMM : public FCSolver {
public:
  using FCSolver::FCSolver;
  ~FCADMM() override { (void)KSPDestroy(&ksp_); }

protected:
  PetscErrorCode setFromOptionsImpl(PetscOptionItems *PetscOptionsObject) override {
    PetscBool adapt = adapt_ ? PETSC_TRUE : PETSC_FALSE;
    PetscBool accel = accelerate_ ? PETSC_TRUE : PETSC_FALSE;
    PetscFunctionBeginUser;
    if (!FC_ADMM_LinearSolve)
      PetscCall(PetscLogEventRegister("FCADMMLinSolve", KSP_CLASSID, &FC_ADMM_LinearSolve));
    PetscOptionsHeadBegin(PetscOptionsObject, "ADMM options");
    PetscCall(PetscOptionsReal("-admm_rho", "Initial penalty rho as a multiple of mean diag(W)",
                               "FCADMM", rho_scale_, &rho_scale_, nullptr));
    PetscCall(PetscOptionsBool("-admm_adapt", "Residual balancing of rho", "FCADMM", adapt,
                               &adapt, nullptr));
    PetscCall(PetscOptionsReal("-admm_phi", "Residual ratio that changes rho", "FCADMM", phi_,
                               &phi_, nullptr));
    PetscCall(PetscOptionsReal("-admm_tau", "Factor rho changes by", "FCADMM", tau_, &tau_,
                               nullptr));
    PetscCall(PetscOptionsReal("-admm_alpha", "Over-relaxation alpha in (0, 2) (1: none)", "FCADMM",
                               alpha_, &alpha_, nullptr));
    PetscCall(PetscOptionsInt("-admm_anderson_m", "Anderson acceleration depth on the Douglas-Rachford point (0: none; replaces -admm_accelerate)",
                              "FCADMM", anderson_m_, &anderson_m_, nullptr));
    PetscCall(PetscOptionsReal("-admm_anderson_safeguard", "Drop the Anderson history when the fixed-point residual grows by more",
                               "FCADMM", anderson_safeguard_, &anderson_safeguard_, nullptr));
    PetscCall(PetscOptionsBool("-admm_accelerate", "Acceleration with restart", "FCADMM", accel,
                               &accel, nullptr));
    PetscCall(PetscOptionsReal("-admm_eta", "Restart when the combined residual does not drop by this factor",
                               "FCADMM", eta_, &eta_, nullptr));
    char mt[64];
    PetscBool mset;
    PetscCall(PetscOptionsString("-admm_mat_type", "Storage of W + rho I for the linear solver (baij, sbaij, aij)",
                                 "FCADMM", mat_type_.c_str(), mt, sizeof mt, &mset));
    if (mset) mat_type_ = mt;
    PetscOptionsHeadEnd();
    PetscCheck(rho_scale_ > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%sadmm_rho must be positive, got %g", prefix_.c_str(), (double)rho_scale_);
    PetscCheck(phi_ > 1 && tau_ > 1, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%sadmm_phi and -%sadmm_tau must be > 1, got %g and %g", prefix_.c_str(),
               prefix_.c_str(), (double)phi_, (double)tau_);
    PetscCheck(anderson_m_ >= 0 && anderson_safeguard_ > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%sadmm_anderson_m must be >= 0 and _safeguard > 0, got %" PetscInt_FMT " and %g",
               prefix_.c_str(), anderson_m_, (double)anderson_safeguard_);
    PetscCheck(alpha_ > 0 && alpha_ < 2, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%sadmm_alpha must lie in (0, 2), got %g", prefix_.c_str(), (double)alpha_);
    PetscCheck(eta_ > 0 && eta_ <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%sadmm_eta must lie in (0, 1], got %g", prefix_.c_str(), (double)eta_);
    adapt_ = adapt;
    accelerate_ = accel;
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(comm_, &size));
    if (!ksp_) {
      PC pc;
      PetscCall(KSPCreate(comm_, &ksp_));
      PetscCall(KSPSetType(ksp_, KSPPREONLY));
      PetscCall(KSPGetPC(ksp_, &pc));
      PetscCall(PCSetType(pc, PCLU));
      if (size > 1) PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
      PetscCall(KSPSetTolerances(ksp_, 1e-10, 0, PETSC_DEFAULT, 1000)); // for -<p>admm_ksp_type cg
    }
    const std::string kp = prefix_ + "admm_";
    PetscCall(KSPSetOptionsPrefix(ksp_, kp.c_str()));
    PetscCall(KSPSetFromOptions(ksp_));
    PetscBool kset, pset;
    PetscCall(PetscOptionsHasName(nullptr, kp.c_str(), "-ksp_type", &kset));
    PetscCall(PetscOptionsHasName(nullptr, kp.c_str(), "-pc_type", &pset));
#if defined(PETSC_HAVE_SUITESPARSE)
    auto_cholesky_ = size == 1 && !kset && !pset && !mset;
#else
    auto_cholesky_ = false;
#endif
    PetscBool preonly;
    PetscCall(PetscObjectTypeCompare((PetscObject)ksp_, KSPPREONLY, &preonly));
    PetscCall(KSPSetInitialGuessNonzero(ksp_, preonly ? PETSC_FALSE : PETSC_TRUE)); // a direct solve takes none
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode viewImpl(PetscViewer v) const override {
    PetscFunctionBeginUser;
    PetscCall(PetscViewerASCIIPrintf(
        v, "rho %g x mean diag(W) (last %g), balancing %d (phi %g, tau %g), over-relaxation alpha %g, acceleration %d (eta %g)\n",
        (double)rho_scale_, (double)rho_last_, (int)adapt_, (double)phi_, (double)tau_,
        (double)alpha_, (int)accelerate_, (double)eta_));
    if (anderson_m_ > 0)
      PetscCall(PetscViewerASCIIPrintf(v, "Anderson acceleration: depth %" PetscInt_FMT ", safeguard %g (last solve: %" PetscInt_FMT " mixes, %" PetscInt_FMT " restarts)\n",
                                       anderson_m_, (double)anderson_safeguard_, aa_.mixes(), aa_.restarts()));
    PetscCall(PetscViewerASCIIPrintf(v, "last solve: %" PetscInt_FMT " linear iterations, %" PetscInt_FMT " rho changes\n",
                                     lin_its_, rho_changes_));
    if (auto_cholesky_ && asymmetry_ >= 0)
      PetscCall(PetscViewerASCIIPrintf(v, "last solve: max|W - W^T|/max|W| = %g, so %s\n", (double)asymmetry_,
                                       cholesky_ ? "Cholesky (CHOLMOD)" : "LU"));
    else if (auto_cholesky_)
      PetscCall(PetscViewerASCIIPrintf(v, "W + rho I: Cholesky (CHOLMOD) when W is symmetric to %g, else LU\n",
                                       (double)kSymmetryTol));
    if (ksp_) PetscCall(KSPView(ksp_, v));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode solveImpl(const FCProblem &p, Vec r, Vec u, FCResult *res) override {
    PetscFunctionBeginUser;
    // Work vectors: z (the iterate, in K), ẑ, z_k, ξ, ξ̂, ξ_k, x (the linear solve's r), q_s,
    // the right-hand side, the best iterate.
    Vec z = r, zh, zk, xi, xih, xik, x, xa, t, tk, qs, b, best;
    Vec *w[] = {&zh, &zk, &xi, &xih, &xik, &x, &xa, &t, &tk, &qs, &b, &best};
    for (Vec *v : w) PetscCall(VecDuplicate(r, v));

    // rho on the scale of W: its mean diagonal, taken from W as one BAIJ (the low-rank term,
    // if any, is in it: MATLRC has no diagonal), which is also the matrix factored.
    Mat A, Wf;
    PetscReal dsum;
    PetscCall(FCProblemAssembled(p, &Wf));
    PetscCall(MatGetDiagonal(Wf, b));
    PetscCall(VecSum(b, &dsum));
    const PetscReal dmean = dsum / (3 * p.nc);
    const PetscReal rho0 = rho_scale_ * (dmean > 0 ? dmean : 1);
    PetscReal rho = rho0;
    PetscCall(MatDuplicate(Wf, MAT_COPY_VALUES, &A));
    PetscCall(MatDestroy(&Wf));
    PetscCall(MatShift(A, rho));
    PetscCall(setUpFactorization(&A));
    PetscCall(KSPSetOperators(ksp_, A, A));

    // Start: z = P_K(r), ξ = −(u + s)/rho (the scaled multiplier of a solution), x = z.
    PetscCall(FCProjectConeVec(p, z));
    PetscCall(MatMultAdd(p.W, z, p.q, u));
    PetscCall(FCDeSaxceShift(p, u, qs));
    PetscCall(VecAXPBYPCZ(xi, -1 / rho, -1 / rho, 0.0, u, qs));
    PetscCall(VecAXPY(xi, 1 / rho, p.q)); // ξ = −(W z + q_s)/rho
    PetscCall(VecCopy(xi, xih));
    PetscCall(VecCopy(xi, xik));
    PetscCall(VecCopy(z, zh));
    PetscCall(VecCopy(z, zk));
    PetscCall(VecCopy(z, x));
    PetscCall(VecCopy(z, best));
    const bool anderson = anderson_m_ > 0;
    if (anderson) {
      PetscCall(aa_.setUp(r, anderson_m_, anderson_safeguard_, 0));
      aa_.setProject(false);
      PetscCall(VecWAXPY(tk, 1.0, z, xi)); // the Douglas-Rachford point t = z + ξ
    }

    PetscReal e_k = std::numeric_limits<PetscReal>::infinity(), tau_k = 1;
    PetscReal best_res = std::numeric_limits<PetscReal>::infinity();
    FCReason reason = FCReason::iterating;
    PetscInt it = 0;
    lin_its_ = rho_changes_ = 0;
    for (;;) {
      PetscReal scaled, e;
      PetscCall(FCResidualKnownU(p, z, u, residual_kind_, &scaled, &e));
      if (scaled < best_res) {
        best_res = scaled;
        PetscCall(VecCopy(z, best));
      }
      reason = checkConvergence(it, scaled, e, res);
      if (reason != FCReason::iterating) break;
      it++;

      // The linear solve: (W + rho I) x = −q_s + rho (ẑ − ξ̂).
      PetscCall(FCDeSaxceShift(p, u, qs));
      PetscCall(VecWAXPY(b, -1.0, xih, zh));
      PetscCall(VecAXPBY(b, -1.0, rho, qs));
      PetscCall(PetscLogEventBegin(FC_ADMM_LinearSolve, 0, 0, 0, 0));
      PetscCall(KSPSolve(ksp_, b, x));
      PetscCall(PetscLogEventEnd(FC_ADMM_LinearSolve, 0, 0, 0, 0));
      KSPConvergedReason kreason;
      PetscInt kits;
      PetscCall(KSPGetConvergedReason(ksp_, &kreason));
      PetscCall(KSPGetIterationNumber(ksp_, &kits));
      lin_its_ += kits;
      if (kreason < 0 && kreason != KSP_DIVERGED_ITS) {
        reason = FCReason::diverged_linear_solve;
        break;
      }

      // x_a = alpha x + (1 − alpha) ẑ; t = x_a + ξ̂ (Anderson-mixed from the last ones: it is
      // the iterate of Douglas-Rachford's fixed-point map); z = P_K(t); ξ = t − z; primal
      // ‖x − z‖ and dual residuals.
      PetscReal pr, dr, nx, nz, nxi;
      PetscCall(VecAXPBYPCZ(xa, alpha_, 1 - alpha_, 0.0, x, zh));
      PetscCall(VecWAXPY(t, 1.0, xa, xih));
      if (anderson) {
        PetscCall(aa_.mix(p, tk, t));
        PetscCall(VecCopy(t, tk));
      }
      PetscCall(VecCopy(t, z));
      PetscCall(FCProjectConeVec(p, z));
      PetscCall(VecWAXPY(xi, -1.0, z, x));
      PetscCall(VecNorm(xi, NORM_2, &pr));
      PetscCall(VecWAXPY(xi, -1.0, z, t));
      PetscCall(VecWAXPY(b, -1.0, z, zh));
      PetscCall(VecNorm(b, NORM_2, &dr));
      dr *= rho;
      PetscCall(VecNorm(x, NORM_2, &nx));
      PetscCall(VecNorm(z, NORM_2, &nz));
      PetscCall(VecNorm(xi, NORM_2, &nxi));
      const PetscReal ecomb = pr * pr + dr * dr;

      if (anderson) {
        PetscCall(VecCopy(z, zh));
        PetscCall(VecCopy(xi, xih));
      } else if (accelerate_ && ecomb < eta_ * e_k) {
        const PetscReal t = 0.5 * (1 + std::sqrt(1 + 4 * tau_k * tau_k)), alpha = (tau_k - 1) / t;
        PetscCall(VecAXPBYPCZ(zh, 1 + alpha, -alpha, 0.0, z, zk));
        PetscCall(VecAXPBYPCZ(xih, 1 + alpha, -alpha, 0.0, xi, xik));
        tau_k = t;
        e_k = ecomb;
      } else if (accelerate_) { // restart from the previous iterate
        tau_k = 1;
        e_k /= eta_;
        PetscCall(VecCopy(zk, zh));
        PetscCall(VecCopy(xik, xih));
      } else {
        PetscCall(VecCopy(z, zh));
        PetscCall(VecCopy(xi, xih));
      }

      if (adapt_) {
        const PetscReal rs = pr / std::max(std::max(nx, nz), PETSC_SMALL);
        const PetscReal ss = dr / std::max(rho * nxi, PETSC_SMALL);
        PetscReal rho_new = rho;
        if (rs > phi_ * ss) rho_new = std::min(rho * tau_, 1e3 * rho0);
        else if (ss > phi_ * rs) rho_new = std::max(rho / tau_, 1e-3 * rho0);
        if (rho_new != rho) {
          // The scaled multiplier is y/rho: keep y.
          PetscCall(VecScale(xi, rho / rho_new));
          PetscCall(VecScale(xih, rho / rho_new));
          PetscCall(MatShift(A, rho_new - rho));
          PetscCall(KSPSetOperators(ksp_, A, A));
          rho = rho_new;
          rho_changes_++;
          if (anderson) { // t is on the old scale of ξ: start a new history
            aa_.reset();
            PetscCall(VecWAXPY(tk, 1.0, z, xi));
          }
        }
      }
      PetscCall(VecCopy(z, zk));
      PetscCall(VecCopy(xi, xik));
      PetscCall(MatMultAdd(p.W, z, p.q, u));
    }
    if (!FCReasonConverged(reason)) PetscCall(VecCopy(best, r));
    rho_last_ = rho;
    res->iterations = it;
    res->reason = reason;
    PetscCall(KSPReset(ksp_));
    PetscCall(MatDestroy(&A));
    for (Vec *v : w) PetscCall(VecDestroy(v));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

private:
  // The matrix handed to the KSP: converted to -admm_mat_type; by default on one rank W + rho I
  // goes to CHOLMOD's Cholesky as AIJ when W is symmetric (to 1e-12 of its largest entry),
  // else to PETSc's LU (FCLIB problems from other codes are not always symmetric).
  PetscErrorCode setUpFactorization(Mat *A) {
    PetscFunctionBeginUser;
    cholesky_ = false;
    const std::string type = auto_cholesky_ ? std::string(MATAIJ) : mat_type_;
    if (type != MATBAIJ) PetscCall(MatConvert(*A, type.c_str(), MAT_INPLACE_MATRIX, A));
    if (auto_cholesky_) {
      PetscReal amax, dmax;
      Mat D;
      PC pc;
      PetscCall(MatNorm(*A, NORM_MAX, &amax));
      PetscCall(MatTranspose(*A, MAT_INITIAL_MATRIX, &D));
      PetscCall(MatAXPY(D, -1.0, *A, DIFFERENT_NONZERO_PATTERN));
      PetscCall(MatNorm(D, NORM_MAX, &dmax));
      PetscCall(MatDestroy(&D));
      asymmetry_ = amax > 0 ? dmax / amax : 0;
      PetscCall(KSPGetPC(ksp_, &pc));
      if (asymmetry_ <= kSymmetryTol) {
        PetscCall(MatSetOption(*A, MAT_SPD, PETSC_TRUE));
        PetscCall(PCSetType(pc, PCCHOLESKY));
        PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERCHOLMOD));
        cholesky_ = true;
      } else {
        PetscCall(PCSetType(pc, PCLU));
        PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERPETSC));
      }
    }
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  KSP ksp_ = nullptr;
  PetscReal rho_scale_ = 1, phi_ = 10, tau_ = 2, eta_ = 0.999, rho_last_ = 0, alpha_ = 1;
  PetscInt anderson_m_ = 0;
  PetscReal anderson_safeguard_ = 1;
  FCAnderson aa_;
  bool adapt_ = false, accelerate_ = true;
  std::string mat_type_ = MATBAIJ;
  bool auto_cholesky_ = false, cholesky_ = false;
  PetscReal asymmetry_ = -1; // max |W - W^T| / max |W| of the last solve (auto mode)
  static constexpr PetscReal kSymmetryTol = 1e-12;
  PetscInt lin_its_ = 0, rho_changes_ = 0;
};

} // namespace

std::unique_ptr<FCSolver> FCCreate_admm(MPI_Comm comm) { return std::make_unique<FCADMM>(comm); }

} // namespace delassus
