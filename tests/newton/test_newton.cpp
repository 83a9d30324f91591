// newton_ac, newton_fb and the fallback chain on problems built by hand (tests/solvers_unit's
// test_problems): one-contact closed forms (take-off, stick, slide), a column of spheres that
// carries its weight, spheres and boxes with sliding contacts; every answer checked with the
// tests' own dense residual, not the solver's. NewtonSolvers.* run on PETSC_COMM_WORLD, so the
// same tests exercise MATMPIBAIJ + MUMPS under mpiexec -n 2 (CMakeLists.txt).
#include "solvers/fc.hpp"
#include "test_problems.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>

using namespace delassus;
using namespace fctest;

namespace {

using Options = OptionList;
using Outcome = SolveResult;

// Solves d with a fresh solver of `type` under the prefix "nt_" (failures reported, not fatal).
PetscErrorCode Solve(MPI_Comm comm, const DenseProblem &d, const std::string &type,
                     const Options &opts, Outcome *out) {
  Options all = {{"on_failure", "continue"}};
  all.insert(all.end(), opts.begin(), opts.end());
  return SolveDense(comm, d, type, "nt_", all, out);
}

// Solves d with an existing solver (its settings as they are).
PetscErrorCode SolveAgain(FCSolver &s, const DenseProblem &d, Outcome *out) {
  FCProblem p;
  Vec r, u;
  PetscFunctionBeginUser;
  PetscCall(MakeFCProblem(PETSC_COMM_WORLD, d, "again", &p));
  PetscCall(MatCreateVecs(p.W, &r, &u));
  PetscCall(s.solve(p, r, u, &out->res));
  out->r = Gather(r);
  PetscCall(VecDestroy(&r));
  PetscCall(VecDestroy(&u));
  PetscCall(FCProblemDestroy(&p));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Solves and checks convergence at rtol (plain residual) with the tests' own residual.
Outcome ExpectSolves(const DenseProblem &d, const std::string &type, const Options &opts, double rtol,
                 PetscInt max_newton_it) {
  Outcome o;
  Options all = {{"rtol", std::to_string(rtol)}};
  all.insert(all.end(), opts.begin(), opts.end());
  EXPECT_EQ(Solve(PETSC_COMM_WORLD, d, type, all, &o), 0);
  std::string label = type;
  for (auto &kv : opts) label += " -" + kv.first + " " + kv.second;
  const double mine = NaturalMapResidual(d, o.r) / (1 + d.q.norm());
  EXPECT_TRUE(FCReasonConverged(o.res.reason))
      << label << ": " << FCReasonName(o.res.reason) << " after " << o.res.iterations
      << " iterations, residual " << o.res.residual;
  EXPECT_LE(mine, rtol) << label;
  EXPECT_NEAR(o.res.residual, mine, 1e-9 * mine + 1e-15) << label << ": reported residual";
  EXPECT_LE(o.res.iterations, max_newton_it) << label;
  return o;
}

DenseProblem OneContact(const Matrix3d &W, const Vector3d &q, double mu) {
  DenseProblem d;
  d.W = W;
  d.q = q;
  d.mu = {mu};
  return d;
}

const std::vector<std::string> kNewtons = {"newton_ac", "newton_fb"};

} // namespace

TEST(NewtonSolvers, OneContactClosedForms) {
  // diag(a, b, b) blocks: take-off, stick and slide in closed form; a general SPD block in
  // stick (r = −W⁻¹q inside the cone).
  const double a = 2.0, b = 7.0, mu = 0.3;
  const Matrix3d D = Vector3d(a, b, b).asDiagonal();
  Matrix3d G;
  G << 3.0, 0.4, -0.2, 0.4, 2.0, 0.3, -0.2, 0.3, 2.5;
  struct Case {
    const char *name;
    Matrix3d W;
    Vector3d q, r;
  };
  const Vector3d qs(-1.0, 0.1, -0.05), ql(-1.0, 3.0, -4.0), qg(-1.0, 0.05, 0.1);
  const std::vector<Case> cases = {
      {"take-off", D, Vector3d(0.4, -1.0, 2.0), Vector3d::Zero()},
      {"stick", D, qs, Vector3d(-qs(0) / a, -qs(1) / b, -qs(2) / b)},
      {"slide", D, ql, Vector3d(0.5, -mu * 0.5 * 0.6, mu * 0.5 * 0.8)},
      {"stick, general block", G, qg, -G.ldlt().solve(qg)}};
  ASSERT_LE(cases[3].r.tail<2>().norm(), mu * cases[3].r(0));
  for (const Case &c : cases)
    for (const std::string &type : kNewtons)
      for (const char *rho : {"spectral", "constant"}) {
        const Outcome o = ExpectSolves(OneContact(c.W, c.q, mu), type, {{"newton_rho_strategy", rho}},
                                   1e-12, 30);
        EXPECT_LE((o.r - c.r).norm(), 1e-10 * (1 + c.r.norm())) << c.name << " " << type << " " << rho;
      }
}

TEST(NewtonSolvers, SphereColumnCarriesTheWeight) {
  // A column of 5 spheres on the plane under gravity: r_N = (k − s) m g dt, r_T = 0.
  const int k = 5;
  const double R = 0.01, m = 0.02, dt = 1e-3, g = 9.81;
  const DenseProblem d = SphereColumn(k, R, m, 0.3, dt, g);
  const std::vector<Options> variants = {
      {},
      {{"newton_snes_linesearch_type", "basic"}},
      {{"newton_snes_linesearch_type", "l2"}},
      {{"newton_ksp_type", "gmres"}, {"newton_pc_type", "bjacobi"}, {"newton_ksp_rtol", "1e-12"}},
      {{"newton_iterative_min_contacts", "0"}}, // GMRES + ILU(0), EW
      {{"newton_large_min_contacts", "0"}},     // the large-problem default: s = 3e-3, MUMPS LU
      {{"newton_rho_strategy", "constant"}, {"newton_rho", "100"}}};
  for (const std::string &type : kNewtons)
    for (const Options &v : variants) {
      const Outcome o = ExpectSolves(d, type, v, 1e-12, 30);
      for (int s = 0; s < k; s++) {
        EXPECT_NEAR(o.r(3 * s), (k - s) * m * g * dt, 1e-9 * k * m * g * dt) << type << " contact " << s;
        EXPECT_NEAR(o.r.segment<2>(3 * s + 1).norm(), 0, 1e-10 * m * g * dt) << type;
      }
    }
  // split rho is an Alart–Curnier option only
  ExpectSolves(d, "newton_ac", {{"newton_rho_strategy", "split"}, {"newton_ac_radius", "jm"}}, 1e-12, 30);
}

TEST(NewtonSolvers, SlidingSpheresAndBoxes) {
  struct P {
    const char *name;
    DenseProblem d;
  };
  const std::vector<P> problems = {{"two spheres", TwoSpheresOnPlane(0.3, 1e-3)},
                                   {"pyramid", SpherePyramid(3, 0.3, 1e-3, 5)},
                                   {"sliding box", BoxesOnPlane(false, 0.2, 0.3, 1e-3)},
                                   {"stacked boxes", BoxesOnPlane(true, 0.1, 0.5, 1e-3)}};
  for (const P &p : problems)
    for (const std::string &type : kNewtons) {
      SCOPED_TRACE(p.name);
      ExpectSolves(p.d, type, {{"max_it", "100"}}, 1e-10, 100);
      // The inexact linear solve (GMRES + block ILU(0), Eisenstat-Walker) forced on.
      ExpectSolves(p.d, type, {{"max_it", "100"}, {"newton_iterative_min_contacts", "0"}}, 1e-10, 100);
      // The large-problem defaults (s = 3e-3, LU through MUMPS) forced on.
      ExpectSolves(p.d, type, {{"max_it", "100"}, {"newton_large_min_contacts", "0"}}, 1e-10, 100);
    }
}

TEST(NewtonSolvers, OneSolverManyProblems) {
  // The same solver object on problems of different sizes (SNES reset between solves) gives
  // the same answers as fresh solvers.
  const std::vector<DenseProblem> ds = {SphereColumn(3, 0.01, 0.02, 0.3, 1e-3, 9.81),
                                        SpherePyramid(3, 0.3, 1e-3, 2),
                                        SphereColumn(3, 0.01, 0.02, 0.3, 1e-3, 9.81)};
  for (const std::string &type : kNewtons) {
    std::unique_ptr<FCSolver> s;
    ASSERT_EQ(FCSolverCreate(PETSC_COMM_WORLD, type.c_str(), &s), 0);
    ASSERT_EQ(s->setFromOptions("nt_"), 0);
    s->setTolerances(1e-10, 0, 100);
    for (size_t i = 0; i < ds.size(); i++) {
      Outcome kept, fresh;
      ASSERT_EQ(SolveAgain(*s, ds[i], &kept), 0);
      ASSERT_EQ(Solve(PETSC_COMM_WORLD, ds[i], type, {{"rtol", "1e-10"}, {"atol", "0"}, {"max_it", "100"}}, &fresh), 0);
      EXPECT_TRUE(FCReasonConverged(kept.res.reason)) << type << " problem " << i;
      EXPECT_EQ(kept.res.iterations, fresh.res.iterations) << type << " problem " << i;
      EXPECT_LE((kept.r - fresh.r).norm(), 1e-12 * (1 + fresh.r.norm()));
    }
  }
}

TEST(NewtonSolvers, FailureReturnsTheBestIterate) {
  // Capped at one step, the solve reports diverged_max_it, one iteration, and an r whose
  // residual is no worse than that of the start r = 0.
  const DenseProblem d = SpherePyramid(3, 0.3, 1e-3, 5);
  const double r0 = NaturalMapResidual(d, VectorXd::Zero(d.q.size())) / (1 + d.q.norm());
  for (const std::string &type : kNewtons) {
    Outcome o;
    ASSERT_EQ(Solve(PETSC_COMM_WORLD, d, type, {{"max_it", "1"}, {"rtol", "1e-14"}}, &o), 0);
    EXPECT_EQ(o.res.reason, FCReason::diverged_max_it) << type;
    EXPECT_EQ(o.res.iterations, 1) << type;
    const double mine = NaturalMapResidual(d, o.r) / (1 + d.q.norm());
    EXPECT_LE(mine, r0) << type;
    EXPECT_NEAR(o.res.residual, mine, 1e-9 * mine) << type;
  }
}

// The chain needs nsgs, which runs on one rank only.
TEST(Fallback, HandsTheIterateOn) {
  int size;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  if (size > 1) GTEST_SKIP() << "nsgs stages run on one rank";
  // nsgs capped at 3 sweeps, then nsgs again from its iterate, is exactly nsgs (3 sweeps) from
  // r = 0 followed by a second nsgs solve from its result: with the default Anderson mixing each
  // stage, like each solve, starts a new history, so only the handed-on iterate links them.
  const DenseProblem d = SpherePyramid(3, 0.3, 1e-3, 5);
  Outcome first, second, fresh, chain;
  ASSERT_EQ(Solve(PETSC_COMM_SELF, d, "nsgs", {{"rtol", "1e-10"}, {"max_it", "3"}}, &first), 0);
  ASSERT_EQ(SolveDenseFrom(PETSC_COMM_SELF, d, "nsgs", "nt_", {{"on_failure", "continue"}, {"rtol", "1e-10"}},
                           &first.r, &second), 0);
  ASSERT_EQ(Solve(PETSC_COMM_SELF, d, "nsgs", {{"rtol", "1e-10"}}, &fresh), 0);
  ASSERT_EQ(Solve(PETSC_COMM_SELF, d, "fallback",
                  {{"rtol", "1e-10"}, {"fallback_types", "nsgs,nsgs"}, {"fallback_0_max_it", "3"}}, &chain), 0);
  ASSERT_EQ(first.res.iterations, 3);
  ASSERT_FALSE(FCReasonConverged(first.res.reason));
  ASSERT_TRUE(FCReasonConverged(second.res.reason));
  EXPECT_TRUE(FCReasonConverged(chain.res.reason));
  EXPECT_EQ(chain.res.iterations, 3 + second.res.iterations);
  EXPECT_LE((chain.r - second.r).norm(), 1e-14 * second.r.norm());
  // The restart is visible: one solve from r = 0 takes another path to another iterate.
  EXPECT_GT((fresh.r - second.r).norm(), 0.0);
}

TEST(Fallback, StopsAtTheFirstConvergedStage) {
  int size;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  if (size > 1) GTEST_SKIP() << "nsgs stages run on one rank";
  const DenseProblem d = TwoSpheresOnPlane(0.3, 1e-3);
  Outcome newton, chain, rescued;
  ASSERT_EQ(Solve(PETSC_COMM_SELF, d, "newton_ac", {{"rtol", "1e-10"}}, &newton), 0);
  ASSERT_EQ(Solve(PETSC_COMM_SELF, d, "fallback",
                  {{"rtol", "1e-10"}, {"fallback_types", "newton_ac,nsgs"}}, &chain), 0);
  ASSERT_TRUE(FCReasonConverged(newton.res.reason));
  EXPECT_TRUE(FCReasonConverged(chain.res.reason));
  EXPECT_EQ(chain.res.iterations, newton.res.iterations); // nsgs never ran
  EXPECT_LE((chain.r - newton.r).norm(), 1e-14 * newton.r.norm());
  // A Newton stage capped at one step hands over to nsgs, which finishes the job.
  ASSERT_EQ(Solve(PETSC_COMM_SELF, d, "fallback",
                  {{"rtol", "1e-10"}, {"fallback_types", "newton_fb,nsgs"}, {"fallback_0_max_it", "1"}},
                  &rescued), 0);
  EXPECT_TRUE(FCReasonConverged(rescued.res.reason));
  EXPECT_GT(rescued.res.iterations, 1);
  EXPECT_LE(NaturalMapResidual(d, rescued.r) / (1 + d.q.norm()), 1e-10);
}

TEST(NewtonSolvers, PlainNewtonFailsOnRedundantContacts) {
  // Without the proximal term the Alart–Curnier Jacobian of the pyramid (111 contact rows, 78
  // body dofs: W singular) is singular at r = 0 where all contacts stick: the solve must say
  // why it stopped and hand back its best iterate (here the start), never garbage. (PETSc's own
  // LU; MUMPS, the parallel default, copes with the singular matrix and converges.)
  int size;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  if (size > 1) GTEST_SKIP() << "MUMPS factors the singular Jacobian";
  const DenseProblem d = SpherePyramid(3, 0.3, 1e-3, 5);
  const double r0 = NaturalMapResidual(d, VectorXd::Zero(d.q.size())) / (1 + d.q.norm());
  Outcome o;
  ASSERT_EQ(Solve(PETSC_COMM_WORLD, d, "newton_ac", {{"newton_prox", "0"}, {"max_it", "50"}}, &o), 0);
  EXPECT_FALSE(FCReasonConverged(o.res.reason));
  EXPECT_TRUE(o.res.reason == FCReason::diverged_line_search ||
              o.res.reason == FCReason::diverged_linear_solve)
      << FCReasonName(o.res.reason);
  EXPECT_TRUE(o.r.allFinite());
  const double mine = NaturalMapResidual(d, o.r) / (1 + d.q.norm());
  EXPECT_LE(mine, r0);
  EXPECT_NEAR(o.res.residual, mine, 1e-9 * mine);
  // ... and with it (the default) the same problem is solved.
  ExpectSolves(d, "newton_ac", {}, 1e-10, 40);
}
