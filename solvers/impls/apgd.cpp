// apgd: accelerated projected gradient (Nesterov, with backtracking on the step and adaptive
// restart; Mazhar, Heyn, Negrut, Tasora, ACM TOG 34(3) 2015, "APGD") inside a De Saxcé fixed
// point on the friction-dependent shift.
//
// For a fixed shift s (one number per contact) the convexified problem
//   min_r ½ rᵀW r + (q + s̃)ᵀ r  over r ∈ K,   s̃ = [s, 0, 0] per contact,
// is a convex cone-constrained QP whose optimality conditions are K* ∋ W r + q + s̃ ⊥ r ∈ K.
// With s = mu‖u_T‖ (u = W r + q) at the solution these are exactly the Coulomb / De Saxcé
// conditions of the FC problem. The two modes (-fc_apgd_desaxce):
//   1 (default) the Coulomb problem: APGD iterates on the convex problem with the current s;
//     once the convexified residual of an iterate falls below -fc_apgd_shift_ratio times its
//     Coulomb residual, s is updated to mu‖u_T‖ of that iterate and APGD restarts from it.
//     Convergence is tested on the Coulomb residual of every iterate (the same one FCSolver
//     recomputes), and the best iterate is returned.
//   0 only the convexified problem with s = 0 (the cone complementarity problem of Anitescu
//     and Tasora): convergence is tested on its residual ‖r − P_K(r − u)‖ (scaled like the
//     Coulomb one). Its solution lets sliding contacts separate (u_N = mu‖u_T‖ instead of 0),
//     so the Coulomb residual that solve() reports stays above rtol wherever contacts slide.
// One iteration costs one MatMult (W y is kept by linearity: W y = W r + β(W r − W r_prev))
// plus one more per rejected step; the step test is the exact quadratic one dᵀW d ≤ L‖d‖².
// Every operation is a PETSc Vec/Mat operation or per contact, so it runs on MATMPIBAIJ.
#include "solvers/fc.hpp"
#include "solvers/fc_cone.hpp"
#include "solvers/fc_vec.hpp"

#include <cmath>

namespace delassus {

namespace {

PetscLogEvent FC_APGD_Step = 0;

class FCAPGD : public FCSolver {
public:
  using FCSolver::FCSolver;

protected:
  PetscErrorCode setFromOptionsImpl(PetscOptionItems *PetscOptionsObject) override {
    PetscBool desaxce = desaxce_ ? PETSC_TRUE : PETSC_FALSE;
    PetscBool restart = restart_ ? PETSC_TRUE : PETSC_FALSE;
    PetscFunctionBeginUser;
    PetscOptionsHeadBegin(PetscOptionsObject, "APGD options");
    PetscCall(PetscOptionsBool("-apgd_desaxce",
                               "1: Coulomb problem (De Saxce fixed point on the shift); 0: only "
                               "the convexified problem",
                               "FCAPGD", desaxce, &desaxce, nullptr));
    PetscCall(PetscOptionsReal("-apgd_shift_ratio",
                               "Update the shift when the convexified residual is below this "
                               "times the Coulomb residual",
                               "FCAPGD", shift_ratio_, &shift_ratio_, nullptr));
    PetscCall(PetscOptionsBool("-apgd_restart", "Adaptive restart of the momentum", "FCAPGD",
                               restart, &restart, nullptr));
    PetscCall(PetscOptionsReal("-apgd_shrink", "Factor on the Lipschitz estimate after each step",
                               "FCAPGD", shrink_, &shrink_, nullptr));
    PetscOptionsHeadEnd();
    PetscCheck(shift_ratio_ > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%sapgd_shift_ratio must be positive, got %g", prefix_.c_str(),
               (double)shift_ratio_);
    PetscCheck(shrink_ > 0 && shrink_ <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%sapgd_shrink must lie in (0, 1], got %g", prefix_.c_str(), (double)shrink_);
    desaxce_ = desaxce;
    restart_ = restart;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode viewImpl(PetscViewer v) const override {
    PetscFunctionBeginUser;
    PetscCall(PetscViewerASCIIPrintf(
        v, "%s, shift ratio %g, restart %d, shrink %g\n",
        desaxce_ ? "De Saxce fixed point (Coulomb problem)" : "convexified problem only (s = 0)",
        (double)shift_ratio_, (int)restart_, (double)shrink_));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode solveImpl(const FCProblem &p, Vec r, Vec u, FCResult *res) override {
    PetscFunctionBeginUser;
    if (!FC_APGD_Step) PetscCall(PetscLogEventRegister("FCAPGDStep", MAT_CLASSID, &FC_APGD_Step));
    Vec rnew, y, Wr, Wrnew, Wy, g, qs, best;
    PetscCall(VecDuplicate(r, &rnew));
    PetscCall(VecDuplicate(r, &y));
    PetscCall(VecDuplicate(r, &Wr));
    PetscCall(VecDuplicate(r, &Wrnew));
    PetscCall(VecDuplicate(r, &Wy));
    PetscCall(VecDuplicate(r, &g));
    PetscCall(VecDuplicate(r, &qs));
    PetscCall(VecDuplicate(r, &best));

    PetscCall(projectCone(p, r)); // the start must be feasible
    PetscCall(MatMult(p.W, r, Wr));
    PetscCall(VecWAXPY(u, 1.0, p.q, Wr));
    PetscCall(setShift(p, u, qs));
    PetscReal L = 1;
    PetscCall(lipschitzEstimate(p, g, y, &L));
    PetscCall(VecCopy(r, y));
    PetscCall(VecCopy(Wr, Wy));
    PetscCall(VecCopy(r, best));
    PetscReal theta = 1, best_res = PETSC_MAX_REAL;
    FCReason reason = FCReason::iterating;
    PetscInt it = 0;
    for (;;) {
      // Test the current iterate (u = W r + q is known).
      PetscReal scaled = 0, e = 0, cscaled = 0, ce = 0;
      PetscCall(FCResidualKnownU(p, r, u, residual_kind_, &scaled, &e));
      PetscCall(convexResidual(p, r, u, qs, scaled, e, &cscaled, &ce));
      const PetscReal test = desaxce_ ? scaled : cscaled;
      if (test < best_res || it == 0) {
        best_res = test;
        PetscCall(VecCopy(r, best));
      }
      reason = desaxce_ ? checkConvergence(it, scaled, e, res) : checkConvergence(it, cscaled, ce, res);
      if (reason != FCReason::iterating) break;
      if (desaxce_ && cscaled <= shift_ratio_ * scaled) { // inner problem solved well enough
        PetscCall(setShift(p, u, qs));
        PetscCall(VecCopy(r, y));
        PetscCall(VecCopy(Wr, Wy));
        theta = 1;
      }

      // One APGD step from y: rnew = P_K(y − g/L) with backtracking on L.
      PetscCall(PetscLogEventBegin(FC_APGD_Step, 0, 0, 0, 0));
      PetscCall(VecWAXPY(g, 1.0, qs, Wy)); // gradient at y
      bool accepted = false;
      for (int bt = 0; bt < 60 && !accepted; bt++) {
        PetscReal dWd, dd;
        PetscCall(VecWAXPY(rnew, -1 / L, g, y));
        PetscCall(projectCone(p, rnew));
        PetscCall(MatMult(p.W, rnew, Wrnew));
        // d = rnew − y and W d = Wrnew − Wy, formed in place and undone below.
        PetscCall(VecAXPY(rnew, -1.0, y));
        PetscCall(VecAXPY(Wrnew, -1.0, Wy));
        PetscCall(VecDot(rnew, Wrnew, &dWd));
        PetscCall(VecDot(rnew, rnew, &dd));
        PetscCall(VecAXPY(rnew, 1.0, y));
        PetscCall(VecAXPY(Wrnew, 1.0, Wy));
        if (std::isnan(dWd) || std::isnan(L)) break;
        if (dWd <= L * dd * (1 + 1e-10)) accepted = true;
        else L *= 2;
      }
      PetscCall(PetscLogEventEnd(FC_APGD_Step, 0, 0, 0, 0));
      if (!accepted) {
        reason = FCReason::diverged_breakdown;
        break;
      }
      // Momentum, or restart when the step goes against the gradient.
      PetscReal gdot;
      PetscCall(VecAXPY(r, -1.0, rnew)); // r := r_old − rnew
      PetscCall(VecDot(g, r, &gdot));    // = −gᵀ(rnew − r_old)
      const PetscReal theta_new = 0.5 * (-theta * theta + theta * std::sqrt(theta * theta + 4));
      const PetscReal beta = theta * (1 - theta) / (theta * theta + theta_new);
      theta = theta_new;
      if (restart_ && -gdot > 0) {
        PetscCall(VecCopy(rnew, y));
        PetscCall(VecCopy(Wrnew, Wy));
        theta = 1;
      } else { // y = rnew + β(rnew − r_old), and likewise for W y
        PetscCall(VecWAXPY(y, -beta, r, rnew));
        PetscCall(VecAXPY(Wr, -1.0, Wrnew)); // Wr := W r_old − W rnew
        PetscCall(VecWAXPY(Wy, -beta, Wr, Wrnew));
      }
      PetscCall(VecCopy(rnew, r));
      PetscCall(VecCopy(Wrnew, Wr));
      PetscCall(VecWAXPY(u, 1.0, p.q, Wr));
      L *= shrink_;
      it++;
    }
    if (!FCReasonConverged(reason)) PetscCall(VecCopy(best, r)); // hand on the best iterate
    res->iterations = it;
    res->reason = reason;
    PetscCall(VecDestroy(&rnew));
    PetscCall(VecDestroy(&y));
    PetscCall(VecDestroy(&Wr));
    PetscCall(VecDestroy(&Wrnew));
    PetscCall(VecDestroy(&Wy));
    PetscCall(VecDestroy(&g));
    PetscCall(VecDestroy(&qs));
    PetscCall(VecDestroy(&best));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

private:
  PetscErrorCode projectCone(const FCProblem &p, Vec x) const { return FCProjectConeVec(p, x); }

  // qs = q + [s, 0, 0] per contact with s = mu‖u_T‖ (De Saxcé mode), or qs = q (s = 0).
  PetscErrorCode setShift(const FCProblem &p, Vec u, Vec qs) const {
    return desaxce_ ? FCDeSaxceShift(p, u, qs) : VecCopy(p.q, qs);
  }

  // Natural-map residual of the convexified problem with the shift in qs − q, scaled by the
  // same denominator as the Coulomb residual (e / scaled).
  PetscErrorCode convexResidual(const FCProblem &p, Vec r, Vec u, Vec qs, PetscReal scaled,
                                PetscReal e, PetscReal *cscaled, PetscReal *ce) const {
    const PetscScalar *ra, *ua, *qa, *sa, *mua;
    PetscInt n;
    PetscFunctionBeginUser;
    PetscCall(VecGetLocalSize(p.mu, &n));
    PetscCall(VecGetArrayRead(r, &ra));
    PetscCall(VecGetArrayRead(u, &ua));
    PetscCall(VecGetArrayRead(p.q, &qa));
    PetscCall(VecGetArrayRead(qs, &sa));
    PetscCall(VecGetArrayRead(p.mu, &mua));
    PetscReal sum = 0;
    for (PetscInt i = 0; i < n; i++) {
      const PetscScalar *ri = ra + 3 * i, *ui = ua + 3 * i;
      const PetscReal s = sa[3 * i] - qa[3 * i];
      PetscReal z[3] = {ri[0] - (ui[0] + s), ri[1] - ui[1], ri[2] - ui[2]};
      FCProjectCone(mua[i], z);
      for (int d = 0; d < 3; d++) sum += (ri[d] - z[d]) * (ri[d] - z[d]);
    }
    PetscCall(VecRestoreArrayRead(p.mu, &mua));
    PetscCall(VecRestoreArrayRead(qs, &sa));
    PetscCall(VecRestoreArrayRead(p.q, &qa));
    PetscCall(VecRestoreArrayRead(u, &ua));
    PetscCall(VecRestoreArrayRead(r, &ra));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPIU_REAL, MPIU_SUM, comm_));
    *ce = std::sqrt(sum);
    *cscaled = e > 0 ? *ce * (scaled / e) : *ce;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  // L ≈ ‖W d‖/‖d‖ for d = (1, 1, ...), the start of the backtracking (Mazhar et al.).
  PetscErrorCode lipschitzEstimate(const FCProblem &p, Vec d, Vec Wd, PetscReal *L) const {
    PetscReal nd, nWd;
    PetscFunctionBeginUser;
    PetscCall(VecSet(d, 1.0));
    PetscCall(MatMult(p.W, d, Wd));
    PetscCall(VecNorm(d, NORM_2, &nd));
    PetscCall(VecNorm(Wd, NORM_2, &nWd));
    *L = nWd > 0 ? nWd / nd : 1;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  bool desaxce_ = true, restart_ = true;
  PetscReal shift_ratio_ = 0.2, shrink_ = 0.9;
};

} // namespace

std::unique_ptr<FCSolver> FCCreate_apgd(MPI_Comm comm) { return std::make_unique<FCAPGD>(comm); }

} // namespace delassus
