// Every contact-wise / first-order solver (nsgs with each local solver, relaxation and
// ordering; pjacobi; apgd in both modes; admm through CHOLMOD, LU and CG, Anderson-mixed, over-relaxed) on small multi-contact problems built by hand, checked
// with the tests' own dense residual and against closed-form impulses. Run on PETSC_COMM_WORLD,
// so the same tests exercise MATMPIBAIJ under mpiexec -n 2 (see CMakeLists.txt).
#include "solvers/fc.hpp"
#include "test_problems.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>

using namespace delassus;
using namespace fctest;

namespace {

struct Config {
  std::string label, type;
  OptionList options;
};

using Outcome = SolveResult;

PetscErrorCode RunSolver(MPI_Comm comm, const DenseProblem &d, const Config &c, double rtol,
                         Outcome *out) {
  OptionList all = {{"rtol", std::to_string(rtol)}, {"max_it", "50000"}, {"on_failure", "continue"}};
  all.insert(all.end(), c.options.begin(), c.options.end());
  return SolveDense(comm, d, c.type, "ut_", all, out);
}

// Solves, then checks convergence with the tests' own residual (plain scaling).
Outcome ExpectSolves(const DenseProblem &d, const Config &c, double rtol) {
  Outcome o;
  const PetscErrorCode ierr = RunSolver(PETSC_COMM_WORLD, d, c, rtol, &o);
  EXPECT_EQ(ierr, 0) << c.label;
  if (ierr) return o;
  const double mine = NaturalMapResidual(d, o.r) / (1 + d.q.norm());
  EXPECT_TRUE(FCReasonConverged(o.res.reason))
      << c.label << ": " << FCReasonName(o.res.reason) << " after " << o.res.iterations
      << " iterations, residual " << o.res.residual;
  EXPECT_LE(mine, rtol * (1 + 1e-6)) << c.label;
  EXPECT_NEAR(o.res.residual, mine, 1e-9 * mine + 1e-3 * rtol) << c.label << ": reported residual";
  return o;
}

std::vector<Config> GeneralConfigs() {
  PetscMPIInt size;
  (void)MPI_Comm_size(PETSC_COMM_WORLD, &size);
  std::vector<Config> c = {
      {"nsgs", "nsgs", {}},
      {"nsgs_newton", "nsgs", {{"nsgs_local", "newton_ac"}}},
      {"nsgs_projection", "nsgs", {{"nsgs_local", "projection"}}},
      {"nsgs_under", "nsgs", {{"nsgs_omega", "0.8"}}},
      {"nsgs_reverse_check5", "nsgs", {{"nsgs_order", "reverse"}, {"nsgs_check_every", "5"}}},
      {"nsgs_scalar", "nsgs", {{"nsgs_simd", "0"}}},
      {"pjacobi", "pjacobi", {}},
      {"apgd", "apgd", {}},
      {"admm", "admm", {}},
      {"admm_lu_baij", "admm", {{"admm_mat_type", "baij"}, {"admm_pc_type", "lu"}}},
      {"admm_cg", "admm", {{"admm_ksp_type", "cg"}, {"admm_pc_type", "pbjacobi"}, {"admm_ksp_rtol", "1e-15"}}},
      {"admm_anderson", "admm", {{"admm_anderson_m", "5"}}},
      {"admm_relaxed", "admm", {{"admm_alpha", "1.6"}, {"admm_accelerate", "0"}}}};
  // Over-relaxation is for the pure Gauss–Seidel of one rank: with the Jacobi coupling between
  // ranks it diverges on these small, tightly coupled problems.
  if (size == 1)
    c.push_back({"nsgs_over_shuffle", "nsgs", {{"nsgs_omega", "1.2"}, {"nsgs_order", "shuffle"}}});
  return c;
}

std::vector<Config> SphereConfigs() {
  auto c = GeneralConfigs();
  c.push_back({"nsgs_analytic", "nsgs", {{"nsgs_local", "analytic"}}});
  return c;
}

} // namespace

TEST(Solvers, SphereColumnCarriesTheWeight) {
  const int k = 5;
  const double R = 0.01, m = 0.02, dt = 1e-3, g = 9.81;
  const DenseProblem d = SphereColumn(k, R, m, 0.3, dt, g);
  for (const Config &c : SphereConfigs()) {
    const Outcome o = ExpectSolves(d, c, 1e-10);
    for (int s = 0; s < k; s++) {
      EXPECT_NEAR(o.r(3 * s), (k - s) * m * g * dt, 1e-8 * k * m * g * dt) << c.label << " contact " << s;
      EXPECT_NEAR(o.r.segment<2>(3 * s + 1).norm(), 0, 1e-9 * m * g * dt) << c.label;
    }
  }
}

TEST(Solvers, TwoSpheresOnPlane) {
  const DenseProblem d = TwoSpheresOnPlane(0.3, 1e-3);
  for (const Config &c : SphereConfigs()) ExpectSolves(d, c, 1e-10);
}

TEST(Solvers, SpherePyramid) {
  for (double mu : {0.1, 0.5}) {
    const DenseProblem d = SpherePyramid(5, mu, 1e-3, 7);
    for (const Config &c : SphereConfigs()) ExpectSolves(d, c, 1e-9);
  }
}

TEST(Solvers, SlidingBoxGeneralBlocks) {
  const double mu = 0.3, dt = 1e-3, m = 0.05, g = 9.81;
  const DenseProblem d = BoxesOnPlane(false, 0.1, mu, dt);
  for (const Config &c : GeneralConfigs()) {
    const Outcome o = ExpectSolves(d, c, 1e-10);
    // W is singular (12 rows, 6 dofs): only the resultant is unique. Sliding along +x.
    double sn = 0, st1 = 0, st2 = 0;
    for (int a = 0; a < 4; a++) sn += o.r(3 * a), st1 += o.r(3 * a + 1), st2 += o.r(3 * a + 2);
    EXPECT_NEAR(sn, m * g * dt, 1e-7 * m * g * dt) << c.label;
    EXPECT_NEAR(st1, -mu * m * g * dt, 1e-7 * m * g * dt) << c.label;
    EXPECT_NEAR(st2, 0, 1e-7 * m * g * dt) << c.label;
  }
}

TEST(Solvers, StackedBoxes) {
  const double dt = 1e-3, m = 0.05, g = 9.81;
  const DenseProblem d = BoxesOnPlane(true, 0.05, 0.5, dt);
  for (const Config &c : GeneralConfigs()) {
    const Outcome o = ExpectSolves(d, c, 1e-9);
    double bottom = 0, top = 0;
    for (int a = 0; a < 4; a++) bottom += o.r(3 * a), top += o.r(3 * (a + 4));
    EXPECT_NEAR(top, m * g * dt, 1e-6 * m * g * dt) << c.label;
    EXPECT_NEAR(bottom, 2 * m * g * dt, 1e-6 * m * g * dt) << c.label;
  }
}

TEST(Solvers, ApgdConvexifiedModeSolvesTheConvexProblem) {
  // With -apgd_desaxce 0 the answer solves K* ∋ W r + q ⊥ r ∈ K (no shift): a sliding box then
  // lifts off the plane (u_N = mu‖u_T‖ > 0), which the Coulomb residual reports.
  const double mu = 0.3;
  const DenseProblem d = BoxesOnPlane(false, 0.1, mu, 1e-3);
  Outcome o;
  ASSERT_EQ(RunSolver(PETSC_COMM_WORLD, d, {"apgd_cvx", "apgd", {{"apgd_desaxce", "0"}}}, 1e-10, &o), 0);
  EXPECT_TRUE(FCReasonConverged(o.res.reason));
  const VectorXd u = d.W * o.r + d.q;
  double cvx = 0;
  for (int a = 0; a < d.nc(); a++)
    cvx += (o.r.segment<3>(3 * a) - ProjectCone(d.mu[a], o.r.segment<3>(3 * a) - u.segment<3>(3 * a))).squaredNorm();
  EXPECT_LE(std::sqrt(cvx) / (1 + d.q.norm()), 1e-10 * (1 + 1e-6));
  EXPECT_GT(o.res.residual, 1e-6); // not a Coulomb solution
  for (int a = 0; a < d.nc(); a++) EXPECT_NEAR(u(3 * a), mu * u.segment<2>(3 * a + 1).norm(), 1e-8);
}

TEST(SolversMultiRank, SameResidualOnAnyNumberOfRanks) {
  // The residual reported on PETSC_COMM_WORLD is the one of the gathered r on one rank; pjacobi
  // and apgd do the same arithmetic on any number of ranks (up to reduction order).
  PetscMPIInt size;
  (void)MPI_Comm_size(PETSC_COMM_WORLD, &size);
  // On one rank both runs are the same computation: the comparison would hold trivially.
  ASSERT_GE(size, 2) << "run under mpiexec -n 2 or more (CTest: solvers_unit_mpi2)";
  const DenseProblem d = SpherePyramid(6, 0.3, 1e-3, 9);
  for (const Config &c : {Config{"nsgs", "nsgs", {}}, Config{"pjacobi", "pjacobi", {}},
                          Config{"apgd", "apgd", {}}}) {
    Outcome world, self;
    ASSERT_EQ(RunSolver(PETSC_COMM_WORLD, d, c, 1e-9, &world), 0);
    ASSERT_EQ(RunSolver(PETSC_COMM_SELF, d, c, 1e-9, &self), 0);
    EXPECT_TRUE(FCReasonConverged(world.res.reason)) << c.label;
    EXPECT_TRUE(FCReasonConverged(self.res.reason)) << c.label;
    const double mine = NaturalMapResidual(d, world.r) / (1 + d.q.norm());
    EXPECT_NEAR(world.res.residual, mine, 1e-9 * mine + 1e-12) << c.label;
    if (c.type != "nsgs") {
      // rounding in the reductions moves apgd's restarts and backtracking: 4314 iterations on one
      // rank, 4427 on 2 (2.6%) once the cone projection's norm lost std::hypot's rounding
      EXPECT_NEAR((double)world.res.iterations, (double)self.res.iterations, 1 + 0.05 * self.res.iterations) << c.label;
      EXPECT_LE((world.r - self.r).norm(), 1e-6 * self.r.norm()) << c.label;
    }
  }
}

TEST(Solvers, NeverSilentNaN) {
  DenseProblem d = TwoSpheresOnPlane(0.3, 1e-3);
  d.q(0) = std::nan("");
  for (const Config &c : {Config{"nsgs", "nsgs", {}}, Config{"pjacobi", "pjacobi", {}},
                          Config{"apgd", "apgd", {}}, Config{"admm", "admm", {}}}) {
    Outcome o;
    ASSERT_EQ(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), 0);
    const PetscErrorCode ierr = RunSolver(PETSC_COMM_WORLD, d, c, 1e-10, &o);
    ASSERT_EQ(PetscPopErrorHandler(), 0);
    // either an error (PETSC_ERR_FP from FCSolver::solve) or a diverged_nan reason, never "converged"
    if (!ierr) EXPECT_EQ(o.res.reason, FCReason::diverged_nan) << c.label;
    else EXPECT_EQ(ierr, PETSC_ERR_FP) << c.label;
  }
}

TEST(Solvers, AdmmAndersonAndRelaxationCutIterations) {
  // On a pyramid of spheres plain ADMM converges linearly; Anderson mixing of its
  // Douglas-Rachford point and over-relaxation must each reach the same tolerance in fewer
  // iterations (the mixing is then actually taken, not only restarted away). Measured: 1595, 246, 993.
  const DenseProblem d = SpherePyramid(5, 0.5, 1e-3, 7);
  Outcome plain, aa, relaxed;
  ASSERT_EQ(RunSolver(PETSC_COMM_WORLD, d, {"plain", "admm", {{"admm_accelerate", "0"}}}, 1e-9, &plain), 0);
  ASSERT_EQ(RunSolver(PETSC_COMM_WORLD, d, {"aa", "admm", {{"admm_anderson_m", "5"}}}, 1e-9, &aa), 0);
  ASSERT_EQ(RunSolver(PETSC_COMM_WORLD, d, {"relaxed", "admm", {{"admm_accelerate", "0"}, {"admm_alpha", "1.6"}}}, 1e-9, &relaxed), 0);
  for (const Outcome *o : {&plain, &aa, &relaxed}) ASSERT_TRUE(FCReasonConverged(o->res.reason));
  std::printf("admm iterations on the pyramid: plain %d, Anderson %d, alpha 1.6 %d\n", (int)plain.res.iterations,
              (int)aa.res.iterations, (int)relaxed.res.iterations);
  EXPECT_LT(aa.res.iterations, plain.res.iterations);
  EXPECT_LT(relaxed.res.iterations, plain.res.iterations);
  // Coulomb friction need not have a unique solution (u differs by 1e-3 between the three
  // here): each is checked by the tests' own residual.
  for (const Outcome *o : {&plain, &aa, &relaxed})
    EXPECT_LE(NaturalMapResidual(d, o->r) / (1 + d.q.norm()), 1e-9 * (1 + 1e-6));
}
