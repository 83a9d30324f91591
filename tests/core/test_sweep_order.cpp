// The sweep order the engine gives nsgs (FCProblem::order, -assemble_sweep_order): the contacts
// by the height of their point, and nsgs visits them in that order (its reverse with
// -fc_nsgs_order reverse) to the same converged impulses.
#include "engine/assemble.hpp"
#include "engine/detect.hpp"
#include "packing.hpp"
#include "rel_diff.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <string>

using namespace delassus;
using delassus::coretest::MakePacking;
using delassus::coretest::RelDiff;

namespace {

// Grains of one radius nearly touching on the jittered lattice, compressed towards the bottom
// (the closing speed grows with height) and sheared: most contacts close, coupled in columns.
// The masses stay those of the radii first drawn: any positive masses do here.
World Packing() {
  World w = MakePacking(5, 4, 4, 21);
  for (PetscInt b = 0; b < w.s.size(); b++) {
    w.s.radius(b) = 2.05e-3 / 2 - 1.2e-4;
    if (w.s.kind[b] == BodyKind::mobile) w.s.v.col(b) = Vec3(0.01, 0.02, -2 * w.s.x(2, b) / 2.05e-3);
  }
  w.piston.z = 4 * 2.05e-3 + 1e-4;
  EXPECT_EQ(DetectContacts(&w), 0);
  return w;
}

double PointZ(const World &w, PetscInt k) { return w.s.x(2, w.c.j[k]) - w.s.radius(w.c.j[k]) * w.c.n(2, k); }

PetscErrorCode SolveNSGS(const FCProblem &p, const char *prefix, Vec *r, FCResult *res) {
  std::unique_ptr<FCSolver> s;
  Vec u;
  PetscFunctionBeginUser;
  PetscCall(FCSolverCreate(PETSC_COMM_SELF, "nsgs", &s));
  PetscCall(s->setFromOptions(prefix));
  s->setTolerances(1e-10, 0, 20000);
  s->setWarmStart(false);
  PetscCall(MatCreateVecs(FCProblemSparse(p), r, &u));
  PetscCall(s->solve(p, *r, u, res));
  PetscCall(VecDestroy(&u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

TEST(SweepOrder, ContactsByHeight) {
  const World w = Packing();
  const PetscInt nc = w.c.size();
  ASSERT_GT(nc, 50);
  for (auto o : {Assembly::SweepOrder::top_down, Assembly::SweepOrder::bottom_up}) {
    Assembly a;
    a.sweep_order = o;
    ASSERT_EQ(AssembleProblem(w, w.s.v, w.s.w, -0.1, &a), 0);
    const std::vector<PetscInt> &ord = a.fc.order;
    ASSERT_EQ((PetscInt)ord.size(), nc);
    std::vector<PetscInt> sorted = ord;
    std::sort(sorted.begin(), sorted.end());
    for (PetscInt k = 0; k < nc; k++) ASSERT_EQ(sorted[k], k) << "not a permutation";
    const double sign = o == Assembly::SweepOrder::top_down ? 1 : -1;
    for (PetscInt n = 1; n < nc; n++) EXPECT_GE(sign * PointZ(w, ord[n - 1]), sign * PointZ(w, ord[n])) << n;
    EXPECT_GT(std::abs(PointZ(w, ord.front()) - PointZ(w, ord.back())), 4e-3) << "spans the packing";
    FCProblemDestroy(&a.fc);
  }
  Assembly rows;
  ASSERT_EQ(AssembleProblem(w, w.s.v, w.s.w, -0.1, &rows), 0);
  EXPECT_TRUE(rows.fc.order.empty());
  FCProblemDestroy(&rows.fc);
}

TEST(SweepOrder, NSGSFollowsTheProblemsOrder) {
  const World w = Packing();
  Assembly a;
  ASSERT_EQ(AssembleProblem(w, w.s.v, w.s.w, -0.1, &a), 0);
  const PetscInt nc = w.c.size();
  Vec r_rows, r_rev, r_given, r_height;
  FCResult res_rows, res_rev, res_given, res_height;
  ASSERT_EQ(SolveNSGS(a.fc, "order_rows_", &r_rows, &res_rows), 0);
  ASSERT_EQ(PetscOptionsSetValue(nullptr, "-order_rev_nsgs_order", "reverse"), 0);
  ASSERT_EQ(SolveNSGS(a.fc, "order_rev_", &r_rev, &res_rev), 0);
  // The rows reversed as the problem's order: the same arithmetic as -nsgs_order reverse.
  a.fc.order.resize(nc);
  std::iota(a.fc.order.rbegin(), a.fc.order.rend(), 0);
  ASSERT_EQ(SolveNSGS(a.fc, "order_given_", &r_given, &res_given), 0);
  EXPECT_EQ(res_given.iterations, res_rev.iterations);
  EXPECT_EQ(RelDiff(r_given, r_rev), 0) << "bit for bit";
  EXPECT_GT(RelDiff(r_rows, r_rev), 0) << "the two orders must differ for the check above to mean anything ("
                                        << res_rows.iterations << ", " << res_rev.iterations << " sweeps)";
  // By height: converged to the same impulses as in row order (the closed contacts make r unique here).
  Assembly b;
  b.sweep_order = Assembly::SweepOrder::top_down;
  ASSERT_EQ(AssembleProblem(w, w.s.v, w.s.w, -0.1, &b), 0);
  ASSERT_EQ(SolveNSGS(b.fc, "order_height_", &r_height, &res_height), 0);
  for (const FCResult *res : {&res_rows, &res_rev, &res_given, &res_height}) EXPECT_TRUE(FCReasonConverged(res->reason));
  PetscReal nr;
  ASSERT_EQ(VecNorm(r_rows, NORM_2, &nr), 0);
  EXPECT_GT(nr, 0);
  EXPECT_LT(RelDiff(r_height, r_rows), 1e-7);
  EXPECT_NE(res_height.iterations, 0);
  VecDestroy(&r_rows), VecDestroy(&r_rev), VecDestroy(&r_given), VecDestroy(&r_height);
  FCProblemDestroy(&a.fc), FCProblemDestroy(&b.fc);
}
