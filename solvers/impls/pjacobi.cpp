// pjacobi: projected (nonsmooth) Jacobi over contacts with 3x3 local solves.
//
// Iteration k: u = W r_k + q (one MatMult, parallel on MATMPIBAIJ), the residual of r_k from
// that u (so the test is free), then for every contact at once c_i = u_i − W_ii r_i, the
// local Coulomb solve (-fc_pjacobi_local, see fc_local.hpp) and the relaxed update
// r_i ← ω r_i^local + (1 − ω) r_i (-fc_pjacobi_omega; projected onto K when ω > 1).
// Contacts coupled through shared bodies make the plain Jacobi map (ω = 1) expansive for dense
// packings, hence the default ω = 0.5; where it still diverges (many contacts per body, e.g.
// stacked boxes and planks) the iteration stops with diverged_breakdown once the residual
// exceeds -fc_pjacobi_divtol times the best one, and returns the best iterate (as on any
// failure). Iterations count MatMults.
#include "solvers/fc.hpp"
#include "solvers/fc_cone.hpp"
#include "solvers/local/fc_local.hpp"

namespace delassus {

namespace {

PetscLogEvent FC_PJacobi_Local = 0;

class FCPJacobi : public FCSolver {
public:
  using FCSolver::FCSolver;

protected:
  PetscErrorCode setFromOptionsImpl(PetscOptionItems *PetscOptionsObject) override {
    PetscFunctionBeginUser;
    PetscOptionsHeadBegin(PetscOptionsObject, "Projected Jacobi options");
    PetscCall(FCLocalOptions(PetscOptionsObject, "pjacobi", &local_, &prm_));
    PetscCall(PetscOptionsReal("-pjacobi_omega", "Relaxation factor", "FCPJacobi", omega_,
                               &omega_, nullptr));
    PetscCall(PetscOptionsReal("-pjacobi_divtol",
                               "Stop as diverged when the residual exceeds this times the best one",
                               "FCPJacobi", divtol_, &divtol_, nullptr));
    PetscOptionsHeadEnd();
    PetscCheck(omega_ > 0 && omega_ < 2, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%spjacobi_omega must lie in (0, 2), got %g", prefix_.c_str(), (double)omega_);
    PetscCheck(divtol_ > 1, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%spjacobi_divtol must be > 1, got %g", prefix_.c_str(), (double)divtol_);
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode viewImpl(PetscViewer v) const override {
    PetscFunctionBeginUser;
    PetscCall(PetscViewerASCIIPrintf(v, "local solver %s (tol %g, max_it %" PetscInt_FMT "), omega %g, divtol %g\n",
                                     FCLocalKindNames[(int)local_], (double)prm_.tol,
                                     prm_.max_it, (double)omega_, (double)divtol_));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode solveImpl(const FCProblem &p, Vec r, Vec u, FCResult *res) override {
    PetscFunctionBeginUser;
    if (!FC_PJacobi_Local)
      PetscCall(PetscLogEventRegister("FCPJacobiLocal", MAT_CLASSID, &FC_PJacobi_Local));
    std::vector<FCLocalBlock> blocks;
    const std::string opt = "-" + prefix_ + "pjacobi_local";
    PetscCall(FCLocalBlocksFromProblem(p, local_, opt.c_str(), &blocks));
    const PetscInt n = (PetscInt)blocks.size();
    FCReason reason = FCReason::iterating;
    PetscInt it = 0, failed = 0;
    PetscReal best_res = PETSC_MAX_REAL;
    Vec best;
    PetscCall(VecDuplicate(r, &best));
    PetscReal scaled = 0, e = 0;
    for (;;) {
      PetscCall(FCResidual(p, r, u, residual_kind_, &scaled, &e)); // u = W r + q
      reason = checkConvergence(it, scaled, e, res);
      if (reason == FCReason::iterating && scaled > divtol_ * best_res)
        reason = FCReason::diverged_breakdown;
      if (reason != FCReason::iterating) break;
      if (scaled < best_res) {
        best_res = scaled;
        PetscCall(VecCopy(r, best));
      }
      const PetscScalar *ua, *mua;
      PetscScalar *ra;
      PetscCall(PetscLogEventBegin(FC_PJacobi_Local, 0, 0, 0, 0));
      PetscCall(VecGetArrayRead(u, &ua));
      PetscCall(VecGetArrayRead(p.mu, &mua));
      PetscCall(VecGetArray(r, &ra));
      failed = 0; // the reason reports the failures of the last update only
      for (PetscInt i = 0; i < n; i++) {
        const FCLocalBlock &b = blocks[i];
        PetscScalar *ri = ra + 3 * i;
        PetscReal c[3], rl[3] = {ri[0], ri[1], ri[2]};
        for (int d = 0; d < 3; d++)
          c[d] = ua[3 * i + d] - (b.A[d] * ri[0] + b.A[3 + d] * ri[1] + b.A[6 + d] * ri[2]);
        if (!FCLocalSolve(local_, mua[i], b, c, rl, prm_)) failed++;
        for (int d = 0; d < 3; d++) ri[d] = omega_ * rl[d] + (1 - omega_) * ri[d];
        if (omega_ > 1) FCProjectCone(mua[i], ri);
      }
      PetscCall(VecRestoreArray(r, &ra));
      PetscCall(VecRestoreArrayRead(p.mu, &mua));
      PetscCall(VecRestoreArrayRead(u, &ua));
      PetscCall(PetscLogEventEnd(FC_PJacobi_Local, 0, 0, 0, 0));
      it++;
    }
    if (reason == FCReason::diverged_max_it) {
      PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPIU_INT, MPI_SUM, comm_));
      if (failed) reason = FCReason::diverged_local;
    }
    // hand on the best iterate (scaled is the residual of the current r)
    if (!FCReasonConverged(reason) && best_res < scaled) PetscCall(VecCopy(best, r));
    PetscCall(VecDestroy(&best));
    res->iterations = it;
    res->reason = reason;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

private:
  FCLocalKind local_ = FCLocalKind::hybrid;
  FCLocalParams prm_;
  PetscReal omega_ = 0.5, divtol_ = 1e4;
};

} // namespace

std::unique_ptr<FCSolver> FCCreate_pjacobi(MPI_Comm comm) {
  return std::make_unique<FCPJacobi>(comm);
}

} // namespace delassus
