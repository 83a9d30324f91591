// The piston as a low-rank term of W (W = Ws + U C U^T, MATLRC): the same operator as the
// piston's dense block assembled into W, and every solver gives the same r with either form.
#include "engine/assemble.hpp"
#include "cold_solve.hpp"
#include "engine/detect.hpp"
#include "packing.hpp"
#include "rel_diff.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

using namespace delassus;
using namespace delassus::coretest;

namespace {

// The piston comes down on a packing whose grains slide sideways: the contacts it closes carry
// normal and friction impulses, coupled densely through the piston, while the gaps between
// grains stay open in this step. Each closed contact has a grain of its own, so H is of full
// row rank on them and r is unique: the two forms must give the same r, not just the same u.
World SqueezedPacking() {
  World w = MakePacking(5, 4, 4, 13);
  double top = 0;
  for (PetscInt b = 0; b < w.s.size(); b++) {
    top = std::max(top, w.s.x(2, b) + w.s.radius(b));
    if (w.s.kind[b] == BodyKind::mobile) w.s.v.col(b) = Vec3(0.05, 0.02, 0);
  }
  // The top layer raised to touch the plane z = top, the piston 2 um above it.
  for (PetscInt b = 0; b < w.s.size(); b++)
    if (w.s.x(2, b) > 3 * 2.05e-3) w.s.x(2, b) = top - w.s.radius(b);
  w.piston.z = top + 2e-6;
  EXPECT_EQ(DetectContacts(&w), 0);
  return w;
}

PetscErrorCode Assemble(const World &w, PetscInt min_contacts, Assembly *a) {
  PetscFunctionBeginUser;
  a->lowrank_min_contacts = min_contacts;
  PetscCall(AssembleProblem(w, w.s.v, w.s.w, -0.1, a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Solve(const FCProblem &p, const std::string &type, double rtol, Solved *out) {
  return delassus::coretest::SolveCold(p, type, "lowrank_test_", rtol, 0, 20000, out);
}

} // namespace

TEST(LowRank, SameOperatorAsTheAssembledPiston) {
  const World w = SqueezedPacking();
  Assembly dense, lowrank;
  ASSERT_EQ(Assemble(w, -1, &dense), 0);
  ASSERT_EQ(Assemble(w, 1, &lowrank), 0);
  PetscBool is_lrc;
  ASSERT_EQ(PetscObjectTypeCompare((PetscObject)lowrank.fc.W, MATLRC, &is_lrc), 0);
  ASSERT_TRUE(is_lrc);
  ASSERT_EQ(dense.fc.U, nullptr);
  // The piston's blocks are gone from the sparse part: 20 contacts coupled pairwise.
  MatInfo id, is;
  ASSERT_EQ(MatGetInfo(dense.fc.W, MAT_LOCAL, &id), 0);
  ASSERT_EQ(MatGetInfo(lowrank.fc.Ws, MAT_LOCAL, &is), 0);
  EXPECT_GE(id.nz_used - is.nz_used, 9.0 * 20 * 19);
  // W assembled back from the low-rank form is the dense-piston W; products agree.
  Mat full;
  ASSERT_EQ(FCProblemAssembled(lowrank.fc, &full), 0);
  Mat D;
  PetscReal nd, nw;
  ASSERT_EQ(MatDuplicate(full, MAT_COPY_VALUES, &D), 0);
  ASSERT_EQ(MatAXPY(D, -1.0, dense.fc.W, DIFFERENT_NONZERO_PATTERN), 0);
  ASSERT_EQ(MatNorm(D, NORM_FROBENIUS, &nd), 0);
  ASSERT_EQ(MatNorm(dense.fc.W, NORM_FROBENIUS, &nw), 0);
  EXPECT_LT(nd / nw, 1e-14);
  Vec x, y1, y2;
  ASSERT_EQ(MatCreateVecs(dense.fc.W, &x, &y1), 0);
  ASSERT_EQ(VecDuplicate(y1, &y2), 0);
  ASSERT_EQ(VecSetRandom(x, nullptr), 0);
  ASSERT_EQ(MatMultAdd(dense.fc.W, x, dense.fc.q, y1), 0);
  ASSERT_EQ(MatMultAdd(lowrank.fc.W, x, lowrank.fc.q, y2), 0);
  EXPECT_LT(RelDiff(y2, y1), 1e-14);
  ASSERT_EQ(MatMult(lowrank.fc.W, x, y2), 0);
  ASSERT_EQ(MatMultAdd(dense.fc.W, x, dense.fc.q, y1), 0);
  ASSERT_EQ(VecAXPY(y2, 1.0, lowrank.fc.q), 0);
  EXPECT_LT(RelDiff(y2, y1), 1e-14);
  VecDestroy(&x), VecDestroy(&y1), VecDestroy(&y2), MatDestroy(&D), MatDestroy(&full);
  FCProblemDestroy(&dense.fc), FCProblemDestroy(&lowrank.fc);
}

// The two forms run the same iteration with the same numbers up to the order of the sums: every
// solver, direct or iterative, agrees to round-off here (1e-16..1e-15 measured). Not carrying
// s = U^T r through the nsgs sweep (recomputing it only per sweep) differs by 6e-10.
TEST(LowRank, EverySolverGivesTheSameImpulses) {
  const World w = SqueezedPacking();
  Assembly dense, lowrank;
  ASSERT_EQ(Assemble(w, -1, &dense), 0);
  ASSERT_EQ(Assemble(w, 1, &lowrank), 0);
  const struct {
    std::string type;
    double rtol, agree;
  } cases[] = {{"nsgs", 1e-10, 1e-12}, {"pjacobi", 1e-10, 1e-12}, {"apgd", 1e-10, 1e-12},
               {"newton_ac", 1e-13, 1e-12}, {"newton_fb", 1e-13, 1e-12}, {"admm", 1e-10, 1e-12}};
  for (const auto &c : cases) {
    Solved a, b;
    ASSERT_EQ(Solve(dense.fc, c.type, c.rtol, &a), 0) << c.type;
    ASSERT_EQ(Solve(lowrank.fc, c.type, c.rtol, &b), 0) << c.type;
    EXPECT_TRUE(FCReasonConverged(a.res.reason)) << c.type << " (dense piston): " << FCReasonName(a.res.reason);
    EXPECT_TRUE(FCReasonConverged(b.res.reason)) << c.type << " (low-rank piston): " << FCReasonName(b.res.reason);
    PetscReal nr;
    ASSERT_EQ(VecNorm(a.r, NORM_2, &nr), 0);
    EXPECT_GT(nr, 0) << c.type << ": the piston closes contacts";
    EXPECT_LT(RelDiff(b.r, a.r), c.agree) << c.type << ": r";
    EXPECT_LT(RelDiff(b.u, a.u), 10 * c.agree) << c.type << ": u = W r + q";
    if (c.type == "nsgs") {
      EXPECT_EQ(a.res.iterations, b.res.iterations) << "the same sweeps";
    }
  }
  FCProblemDestroy(&dense.fc), FCProblemDestroy(&lowrank.fc);
}
