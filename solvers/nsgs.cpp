// nsgs: nonsmooth (projected) Gauss-Seidel over contacts with 3x3 local solves.
// The sweep reads W's blocks in place (block CSR from MatGetRowIJ + MatSeqBAIJGetArray), so a
// sweep with the analytic local solver costs about one MatMult.
#include "fc.hpp"
#include "fc_cone.hpp"
#include "fc_local.hpp"

#include <petscmat.h>

#include <algorithm>
#include <numeric>
#include <random>

namespace delassus {

namespace {

PetscLogEvent FC_NSGS_Sweep = 0;

class FCNSGS : public FCSolver {
public:
  using FCSolver::FCSolver;

protected:
  PetscErrorCode setFromOptionsImpl(PetscOptionItems *PetscOptionsObject) override {
    const char *locals[] = {"analytic", "projection", "newton_ac", "hybrid"};
    const char *orders[] = {"natural", "reverse", "shuffle"};
    PetscInt il = (PetscInt)local_, io = order_;
    PetscFunctionBeginUser;
    PetscOptionsHeadBegin(PetscOptionsObject, "NSGS options");
    PetscCall(PetscOptionsEList("-nsgs_local", "Local 3x3 solver", "FCNSGS", locals, 4,
                                locals[il], &il, nullptr));
    PetscCall(PetscOptionsReal("-nsgs_omega", "Relaxation factor", "FCNSGS", omega_, &omega_,
                               nullptr));
    PetscCall(PetscOptionsEList("-nsgs_order", "Contact ordering", "FCNSGS", orders, 3,
                                orders[io], &io, nullptr));
    PetscCall(PetscOptionsInt("-nsgs_seed", "Seed of the shuffled ordering", "FCNSGS", seed_,
                              &seed_, nullptr));
    PetscCall(PetscOptionsReal("-nsgs_local_tol", "Tolerance of iterative local solvers",
                               "FCNSGS", local_tol_, &local_tol_, nullptr));
    PetscCall(PetscOptionsInt("-nsgs_local_max_it", "Iteration cap of iterative local solvers",
                              "FCNSGS", local_max_it_, &local_max_it_, nullptr));
    PetscOptionsHeadEnd();
    PetscCheck(omega_ > 0 && omega_ < 2, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%snsgs_omega must lie in (0, 2), got %g", prefix_.c_str(), (double)omega_);
    local_ = (FCLocalKind)il;
    order_ = (int)io;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode viewImpl(PetscViewer v) const override {
    const char *locals[] = {"analytic", "projection", "newton_ac", "hybrid"};
    const char *orders[] = {"natural", "reverse", "shuffle"};
    PetscFunctionBeginUser;
    PetscCall(PetscViewerASCIIPrintf(v, "local solver %s, omega %g, order %s\n",
                                     locals[(int)local_], (double)omega_, orders[order_]));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode solveImpl(const FCProblem &p, Vec r, Vec u, FCResult *res) override {
    PetscMPIInt size;
    PetscFunctionBeginUser;
    PetscCallMPI(MPI_Comm_size(comm_, &size));
    PetscCheck(size == 1, comm_, PETSC_ERR_SUP,
               "nsgs runs on one rank; under MPI use -fc_type pjacobi, apgd or newton_*");
    if (!FC_NSGS_Sweep) PetscCall(PetscLogEventRegister("FCNSGSSweep", MAT_CLASSID, &FC_NSGS_Sweep));

    PetscInt n;
    const PetscInt *ia, *ja;
    PetscBool done;
    PetscScalar *wa;
    PetscCall(MatGetRowIJ(p.W, 0, PETSC_FALSE, PETSC_TRUE, &n, &ia, &ja, &done));
    PetscCheck(done, comm_, PETSC_ERR_SUP, "nsgs needs W as (Seq)BAIJ with block size 3");
    PetscCall(MatSeqBAIJGetArray(p.W, &wa));

    // Diagonal block of each row and whether the closed form applies to it.
    std::vector<PetscInt> diag(n, -1);
    std::vector<PetscReal> da(n), db(n);
    std::vector<char> sphere(n);
    for (PetscInt i = 0; i < n; i++) {
      for (PetscInt k = ia[i]; k < ia[i + 1]; k++)
        if (ja[k] == i) diag[i] = k;
      PetscCheck(diag[i] >= 0, comm_, PETSC_ERR_ARG_WRONG,
                 "%s: contact %" PetscInt_FMT " has no diagonal block in W", p.name.c_str(), i);
      sphere[i] = FCLocalIsSphereBlock(wa + 9 * diag[i], 1e-10, &da[i], &db[i]);
      if (local_ == FCLocalKind::analytic)
        PetscCheck(sphere[i], comm_, PETSC_ERR_ARG_WRONG,
                   "%s: -%snsgs_local analytic needs diagonal blocks diag(a,b,b); contact %" PetscInt_FMT
                   " has a general block (use hybrid)",
                   p.name.c_str(), prefix_.c_str(), i);
    }
    std::vector<PetscInt> order(n);
    std::iota(order.begin(), order.end(), 0);
    if (order_ == 1) std::reverse(order.begin(), order.end());
    std::mt19937_64 rng(seed_);

    const PetscScalar *qa, *mua;
    PetscScalar *ra;
    PetscCall(VecGetArrayRead(p.q, &qa));
    PetscCall(VecGetArrayRead(p.mu, &mua));
    FCReason reason = FCReason::iterating;
    PetscInt it = 0;
    bool local_failed = false;
    while (reason == FCReason::iterating) {
      if (order_ == 2) std::shuffle(order.begin(), order.end(), rng);
      PetscCall(PetscLogEventBegin(FC_NSGS_Sweep, 0, 0, 0, 0));
      PetscCall(VecGetArray(r, &ra));
      for (PetscInt i : order) {
        PetscReal c[3] = {qa[3 * i], qa[3 * i + 1], qa[3 * i + 2]};
        for (PetscInt k = ia[i]; k < ia[i + 1]; k++) {
          if (k == diag[i]) continue;
          const PetscScalar *B = wa + 9 * k, *rb = ra + 3 * ja[k];
          c[0] += B[0] * rb[0] + B[3] * rb[1] + B[6] * rb[2];
          c[1] += B[1] * rb[0] + B[4] * rb[1] + B[7] * rb[2];
          c[2] += B[2] * rb[0] + B[5] * rb[1] + B[8] * rb[2];
        }
        PetscReal *ri = ra + 3 * i, rnew[3] = {ri[0], ri[1], ri[2]};
        if (!FCLocalSolve(local_, mua[i], wa + 9 * diag[i], sphere[i], da[i], db[i], c, rnew,
                          local_tol_, local_max_it_))
          local_failed = true;
        for (int d = 0; d < 3; d++) ri[d] = omega_ * rnew[d] + (1 - omega_) * ri[d];
        if (omega_ > 1) FCProjectCone(mua[i], ri);
      }
      PetscCall(VecRestoreArray(r, &ra));
      PetscCall(PetscLogEventEnd(FC_NSGS_Sweep, 0, 0, 0, 0));
      it++;
      PetscReal scaled, e;
      PetscCall(FCResidual(p, r, u, residual_kind_, &scaled, &e));
      reason = checkConvergence(it, scaled, e, res);
      if (reason == FCReason::diverged_max_it && local_failed) reason = FCReason::diverged_local;
      local_failed = false;
    }
    PetscCall(VecRestoreArrayRead(p.mu, &mua));
    PetscCall(VecRestoreArrayRead(p.q, &qa));
    PetscCall(MatSeqBAIJRestoreArray(p.W, &wa));
    PetscCall(MatRestoreRowIJ(p.W, 0, PETSC_FALSE, PETSC_TRUE, &n, &ia, &ja, &done));
    res->iterations = it;
    res->reason = reason;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

private:
  FCLocalKind local_ = FCLocalKind::hybrid;
  PetscReal omega_ = 1.0, local_tol_ = 1e-14;
  PetscInt seed_ = 0, local_max_it_ = 200;
  int order_ = 0;
};

} // namespace

std::unique_ptr<FCSolver> FCCreate_nsgs(MPI_Comm comm) { return std::make_unique<FCNSGS>(comm); }

} // namespace delassus
