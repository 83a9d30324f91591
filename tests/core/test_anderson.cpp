// Anderson-accelerated nsgs (-nsgs_anderson_m) solves the same problem as plain nsgs: on a
// column of grains loaded by the piston (the slow mode of a sheared cell, with the piston as
// the low-rank term of W) and on a shared FCLIB sphere packing, it converges, and its r and
// u = W r + q agree with plain nsgs's to the solve tolerance, in fewer sweeps.
// The predicted convergence test (-nsgs_check_predict) stops on the same problems no earlier
// than the first converged sweep (a test every sweep finds it) and no later than the adaptive
// schedule alone, with the same r.
#include "engine/assemble.hpp"
#include "cold_solve.hpp"
#include "engine/detect.hpp"
#include "packing.hpp"
#include "rel_diff.hpp"
#include "solvers/fclib/fclib_io.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

using namespace delassus;
using namespace delassus::coretest;

namespace {

// Columns of grains stacked in contact from the floor to the piston, which comes down on them
// while the grains slide sideways: every contact of a column carries load, the bottom ones
// only after the piston's has travelled through the column (Gauss–Seidel's slow mode).
World LoadedColumns() {
  World w = MakePacking(4, 3, 8, 29);
  for (PetscInt b = 0; b < w.s.size(); b++) {
    if (w.s.kind[b] == BodyKind::mobile) w.s.v.col(b) = Vec3(0.02 * (b % 3 - 1), 0.01, 0);
    w.s.kind[b] = BodyKind::mobile; // no driven grains: the floor holds the columns
  }
  const PetscInt nx = 4, ny = 3, nz = 8;
  double top = 0;
  for (PetscInt c = 0; c < nx * ny; c++) {
    double z = 0;
    for (PetscInt k = 0; k < nz; k++) {
      const PetscInt b = c + nx * ny * k;
      w.s.x(2, b) = z + w.s.radius(b);
      z += 2 * w.s.radius(b);
    }
    top = std::max(top, z);
  }
  w.piston.z = top;
  w.numberDofs();
  EXPECT_EQ(DetectContacts(&w), 0);
  return w;
}

// nsgs from r = 0 at the relative tolerance rtol (Siconos' residual) or the absolute atol,
// Anderson depth m, further nsgs options (name without the prefix, value).
PetscErrorCode Solve(const FCProblem &p, PetscInt m, double rtol, Solved *out, double atol = 0,
                     const std::vector<std::pair<std::string, std::string>> &more = {}) {
  std::vector<std::pair<std::string, std::string>> opts = {{"nsgs_anderson_m", std::to_string(m)},
                                                           {"residual", "siconos"}};
  opts.insert(opts.end(), more.begin(), more.end());
  return SolveCold(p, "nsgs", "anderson_test_", rtol, atol, 50000, out, opts);
}

void ExpectSameSolution(const FCProblem &p, double rtol, double agree, const char *what) {
  Solved plain, aa;
  ASSERT_EQ(Solve(p, 0, rtol, &plain), 0);
  ASSERT_EQ(Solve(p, 5, rtol, &aa), 0);
  ASSERT_TRUE(FCReasonConverged(plain.res.reason)) << what << ": plain nsgs " << FCReasonName(plain.res.reason);
  ASSERT_TRUE(FCReasonConverged(aa.res.reason)) << what << ": Anderson nsgs " << FCReasonName(aa.res.reason);
  EXPECT_LE(aa.res.residual, rtol) << what;
  EXPECT_LT(RelDiff(aa.r, plain.r), agree) << what << ": r";
  EXPECT_LT(RelDiff(aa.u, plain.u), agree) << what << ": u = W r + q";
  EXPECT_LT(aa.res.iterations, plain.res.iterations) << what << ": Anderson should need fewer sweeps";
  std::printf("%s: plain nsgs %d sweeps, Anderson (m = 5) %d; |r_aa - r|/|r| = %.2e\n", what,
              (int)plain.res.iterations, (int)aa.res.iterations, RelDiff(aa.r, plain.r));
}

// Stops with the prediction at k_pred sweeps: k_every <= k_pred <= k_adaptive (k_every the
// first converged sweep, tested every sweep; k_adaptive the schedule alone), r as k_every's.
// Returns k_adaptive - k_pred (sweeps saved).
PetscInt ExpectPredictedStop(const FCProblem &p, double rtol, double atol, double agree, const char *what) {
  Solved every, adaptive, pred;
  EXPECT_EQ(Solve(p, 5, rtol, &every, atol, {{"nsgs_check_every", "1"}}), 0);
  EXPECT_EQ(Solve(p, 5, rtol, &adaptive, atol, {{"nsgs_check_predict", "0"}}), 0);
  EXPECT_EQ(Solve(p, 5, rtol, &pred, atol, {{"nsgs_check_predict", "1"}}), 0);
  for (const Solved *s : {&every, &adaptive, &pred})
    EXPECT_TRUE(FCReasonConverged(s->res.reason)) << what << ": " << FCReasonName(s->res.reason);
  EXPECT_GE(pred.res.iterations, every.res.iterations) << what << ": stopped before converging";
  EXPECT_LE(pred.res.iterations, adaptive.res.iterations) << what << ": the prediction delayed the test";
  EXPECT_LT(RelDiff(pred.r, every.r), agree) << what << ": r";
  std::printf("%s: converged at sweep %d; stopped at %d with the prediction, %d without\n", what,
              (int)every.res.iterations, (int)pred.res.iterations, (int)adaptive.res.iterations);
  return adaptive.res.iterations - pred.res.iterations;
}

} // namespace

TEST(Anderson, PredictedConvergenceTestStopsBetweenTheConvergedSweepAndTheSchedule) {
  const World w = LoadedColumns();
  Assembly a;
  a.lowrank_min_contacts = 1;
  ASSERT_EQ(AssembleProblem(w, w.s.v, w.s.w, -0.05, &a), 0);
  const PetscInt saved_columns = ExpectPredictedStop(a.fc, 1e-10, 0, 1e-6, "loaded columns, rtol");
  FCProblemDestroy(&a.fc);
  const char *dir = std::getenv("DELASSUS_FCLIB_DIR");
  const std::string path = std::string(dir ? dir : DELASSUS_FCLIB_DIR_DEFAULT) + "/GranularFCC-6x6x6-s1.hdf5";
  FCProblem p;
  ASSERT_EQ(FCProblemLoadFCLIB(PETSC_COMM_SELF, path.c_str(), &p), 0) << path;
  const PetscInt saved_fcc = ExpectPredictedStop(p, 1e-10, 0, 1e-6, "GranularFCC-6x6x6-s1, rtol");
  FCProblemDestroy(&p);
  EXPECT_GT(saved_columns + saved_fcc, 0) << "the prediction never stopped earlier than the schedule";
}

TEST(Anderson, SameImpulsesOnLoadedColumnsWithTheLowRankPiston) {
  const World w = LoadedColumns();
  Assembly a;
  a.lowrank_min_contacts = 1;
  ASSERT_EQ(AssembleProblem(w, w.s.v, w.s.w, -0.05, &a), 0);
  PetscBool is_lrc;
  ASSERT_EQ(PetscObjectTypeCompare((PetscObject)a.fc.W, MATLRC, &is_lrc), 0);
  ASSERT_TRUE(is_lrc) << "the piston as a low-rank term";
  ExpectSameSolution(a.fc, 1e-10, 1e-6, "loaded columns");
  FCProblemDestroy(&a.fc);
}

TEST(Anderson, SameImpulsesOnAnFCLIBSpherePacking) {
  const char *dir = std::getenv("DELASSUS_FCLIB_DIR");
  const std::string path = std::string(dir ? dir : DELASSUS_FCLIB_DIR_DEFAULT) + "/GranularFCC-6x6x6-s1.hdf5";
  FCProblem p;
  ASSERT_EQ(FCProblemLoadFCLIB(PETSC_COMM_SELF, path.c_str(), &p), 0) << path;
  ExpectSameSolution(p, 1e-8, 1e-4, "GranularFCC-6x6x6-s1");
  FCProblemDestroy(&p);
}
