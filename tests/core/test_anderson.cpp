// Anderson-accelerated nsgs (-nsgs_anderson_m) solves the same problem as plain nsgs: on a
// column of grains loaded by the piston (the slow mode of a sheared cell, with the piston as
// the low-rank term of W) and on a shared FCLIB sphere packing, it converges, and its r and
// u = W r + q agree with plain nsgs's to the solve tolerance, in fewer sweeps.
#include "engine/assemble.hpp"
#include "engine/detect.hpp"
#include "packing.hpp"
#include "rel_diff.hpp"
#include "solvers/fclib/fclib_io.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace delassus;
using delassus::coretest::MakePacking;
using delassus::coretest::RelDiff;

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

struct Solved {
  Vec r = nullptr, u = nullptr;
  FCResult res;
  ~Solved() { VecDestroy(&r), VecDestroy(&u); }
};

// nsgs from r = 0 at the relative tolerance rtol (Siconos' residual), Anderson depth m.
PetscErrorCode Solve(const FCProblem &p, PetscInt m, double rtol, Solved *out) {
  std::unique_ptr<FCSolver> s;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsSetValue(nullptr, "-anderson_test_nsgs_anderson_m", std::to_string(m).c_str()));
  PetscCall(PetscOptionsSetValue(nullptr, "-anderson_test_residual", "siconos"));
  PetscCall(FCSolverCreate(PETSC_COMM_SELF, "nsgs", &s));
  PetscCall(s->setFromOptions("anderson_test_"));
  PetscCall(PetscOptionsClearValue(nullptr, "-anderson_test_nsgs_anderson_m"));
  PetscCall(PetscOptionsClearValue(nullptr, "-anderson_test_residual"));
  s->setTolerances(rtol, 0, 50000);
  s->setWarmStart(false);
  PetscCall(MatCreateVecs(FCProblemSparse(p), &out->r, &out->u));
  PetscCall(s->solve(p, out->r, out->u, &out->res));
  PetscFunctionReturn(PETSC_SUCCESS);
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

} // namespace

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
