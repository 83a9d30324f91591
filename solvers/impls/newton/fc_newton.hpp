// Semismooth Newton on a per-contact nonsmooth equation F(r) = Phi(r, W r + q) = 0 through
// PETSc SNES; newton_ac and newton_fb differ only in Phi (fc_ncp_functions.hpp).
//
// Formulation: the unknown is r alone (u = W r + q eliminated), as in Siconos' NSN solvers, so
// the system has 3 nc rows and its generalized Jacobian J = diag(A) W + diag(B) has exactly W's
// block sparsity (BAIJ bs 3); the alternative F(r, u) with u − W r − q = 0 doubles the size for
// nothing, since W is explicit here.
//
// Options (prefix <p> = the solver's, "fc_" by default):
//   -<p>newton_rho_strategy constant|spectral|split   scaling of u in Phi per contact:
//       rho = c, c/λmax(W_aa), or (c/W_aa,NN, c/λmax(W_aa,TT)) (split: AC only); c =
//       -<p>newton_rho (default 1). Default spectral, Siconos' default.
//   -<p>newton_snes_*, -<p>newton_ksp_*, -<p>newton_pc_*   the SNES, its line search and KSP:
//       default newtonls + our nonmonotone line search ("shell", fc_newton_linesearch.cpp),
//       preonly + lu; on more than one rank lu through MUMPS. PETSc's bt (cubic backtracking
//       on the same merit ½‖F‖², slope F·J d), l2, basic, cp are there with
//       -<p>newton_snes_linesearch_type.
//   -<p>newton_large_min_contacts N (default 2000), -<p>newton_large_prox s (3e-3)   from N
//       contacts on, the proximal regularization is s unless -<p>newton_prox is given, and
//       the LU goes through MUMPS (also on one rank; PETSc's own LU costs 3x more on a shear
//       step). Why: on the small cell's shear steps (6 900 contacts, hyperstatic) the variant
//       defaults (0.3, 0.1) damp the steps to a stall at e ~ 3e-3 against the case's 2.1e-3,
//       while s = 3e-3 with an exact solve converges (14 Newton steps on step 1500; 3e-4 crawls,
//       1e-3 oscillates more). -1: the variant's defaults at every size.
//   -<p>newton_iterative_min_contacts N (default -1: never)   from N contacts on, unless
//       -<p>newton_ksp_type or -<p>newton_pc_type is given, the linear solve is inexact: GMRES
//       + block ILU(0) of J (BAIJ, 3x3 blocks), Eisenstat-Walker forcing terms (SNESKSPSetUseEW),
//       at most 100 GMRES iterations, and a solve stopped at that cap still gives the step (the
//       line search judges it). 0.05 s per Newton step on a shear step against 1 s CPU for
//       MUMPS, the same iterates at s = 0.3, but at s = 3e-3 GMRES hits its cap at nearly every
//       step and Newton stalls at e ~ 1.2e-2: the default until 2026-12 from 2000 contacts on.
//   -<p>newton_ls_memory M (default 10), -<p>newton_ls_alpha a (1e-4)   the nonmonotone
//       Armijo test ½‖F(r − λd)‖² ≤ max(last M merits) − a λ F·J d (M = 1: monotone Armijo).
//   -<p>newton_prox s, -<p>newton_prox_min s_min   regularize the Newton matrix as the first
//       Newton step of the proximal problem (W + sigma I, q − sigma r_k) does: J + diag(A) sigma
//       with sigma = s_k/rho per row, s_k = s clamp((‖F_k‖/‖F_0‖)^p, s_min/s, 1) (p =
//       -<p>newton_prox_power, default 1; p = 2 saves steps on easy problems, fails on some hard
//       ones: GranularFCC for AC, Capsules-i101 for FB). It makes J
//       invertible where W is singular (redundant contacts sticking) and fades as F → 0.
//       Default s = 0.3 (newton_ac), 0.1 (newton_fb), s_min = 1e-10; s = 0 is plain Newton.
// -<p>monitor also prints each linear solve's Krylov iterations and reason; -<p>view the
// totals of the last solve.
// On split-bottom shear steps (hyperstatic closed contacts, r not unique) no configuration
// converges superlinearly; the large-problem defaults converge in 14-25 steps (docs/fc-tools.md).
// Convergence: the common -<p>rtol/-<p>atol on the natural-map residual (FCSolver's test),
// -<p>max_it Newton steps. The best iterate seen is returned when the solve fails.
#pragma once

#include "solvers/fc.hpp"

#include <petscsnes.h>

#include <vector>

namespace delassus {

class FCNewton : public FCSolver {
public:
  // default_prox: the variant's default -<p>newton_prox (measured on the FCLIB problems).
  FCNewton(MPI_Comm comm, PetscReal default_prox) : FCSolver(comm), prox_(default_prox) {}
  ~FCNewton() override;

protected:
  // The per-contact function Phi: F, and A = dF/du, B = dF/dr when both are non-null.
  virtual void contactFunction(PetscReal mu, const PetscReal rho[3], const PetscReal r[3],
                               const PetscReal u[3], PetscReal F[3], PetscReal A[9],
                               PetscReal B[9]) const = 0;
  virtual const char *functionName() const = 0;
  virtual bool splitRhoAllowed() const { return true; }
  // Options of the variant, read inside the solver's options block.
  virtual PetscErrorCode setFromOptionsVariant(PetscOptionItems *PetscOptionsObject) {
    (void)PetscOptionsObject;
    return PETSC_SUCCESS;
  }
  virtual PetscErrorCode viewVariant(PetscViewer v) const {
    (void)v;
    return PETSC_SUCCESS;
  }

  PetscErrorCode setFromOptionsImpl(PetscOptionItems *PetscOptionsObject) final;
  PetscErrorCode solveImpl(const FCProblem &p, Vec r, Vec u, FCResult *res) final;
  PetscErrorCode viewImpl(PetscViewer viewer) const final;

private:
  enum class RhoStrategy { constant, spectral, split };

  static PetscErrorCode FormFunction(SNES snes, Vec r, Vec F, void *ctx);
  static PetscErrorCode FormJacobian(SNES snes, Vec r, Mat J, Mat P, void *ctx);
  static PetscErrorCode Converged(SNES snes, PetscInt it, PetscReal xnorm, PetscReal snorm,
                                  PetscReal fnorm, SNESConvergedReason *reason, void *ctx);
  static PetscErrorCode NonmonotoneLineSearch(SNESLineSearch ls, void *ctx);
  static PetscErrorCode PreLinearSolve(KSP ksp, Vec b, Vec x, void *ctx);
  static PetscErrorCode PostLinearSolve(KSP ksp, Vec b, Vec x, void *ctx);

  PetscErrorCode setUpProblem(const FCProblem &p);
  PetscErrorCode setUpLinearSolver(PetscInt nc);
  PetscErrorCode computeU(Vec r);
  PetscErrorCode cleanUp();

  SNES snes_ = nullptr;
  RhoStrategy rho_strategy_ = RhoStrategy::spectral;
  PetscReal rho_scale_ = 1;
  // Proximal regularization of the Newton matrix: J + diag(A) sigma, sigma_j = s/rho_j per row,
  // s = prox_ * clamp((‖F‖/‖F_0‖)^prox_power_, prox_min_/prox_, 1) (0: plain Newton).
  PetscReal prox_, prox_min_ = 1e-10, prox_power_ = 1, fnorm0_ = 0, s_last_ = 0;
  PetscInt ls_memory_ = 10;
  PetscInt iterative_min_contacts_ = -1, large_min_contacts_ = 2000;
  PetscReal large_prox_ = 3e-3, prox_solve_ = 0; // prox_solve_: the s of the current solve
  PetscBool prox_set_ = PETSC_FALSE;               // -<p>newton_prox given
  bool linear_user_set_ = false; // -<p>newton_ksp_type or -<p>newton_pc_type given
  bool ksp_max_it_set_ = false;
  bool linear_iterative_ = false; // the last solve's choice (for -fc_view)
  PetscReal ls_alpha_ = 1e-4;
  std::vector<PetscReal> merits_; // the last merit values, for the nonmonotone test

  // Per solve: the problem, J (W's structure), the work vector u = W r + q, the SeqBAIJ parts of W and J (diagonal and, in parallel, off-diagonal), rho per contact.
  const FCProblem *p_ = nullptr;
  FCResult *res_ = nullptr;
  Mat J_ = nullptr;
  Vec F_ = nullptr, u_ = nullptr, best_ = nullptr;
  Mat W_ = nullptr; // W as one BAIJ (FCProblemAssembled)
  Mat Wd_ = nullptr, Wo_ = nullptr, Jd_ = nullptr, Jo_ = nullptr;
  std::vector<PetscInt> diag_; // position of the diagonal block of each local row in Wd_
  std::vector<PetscReal> rho_;
  PetscReal best_residual_ = 0;
  FCReason fc_reason_ = FCReason::iterating;
  PetscInt nfunc_ = 0, njac_ = 0, nlin_ = 0, nkrylov_ = 0, nkrylov_max_ = 0;
};

} // namespace delassus
