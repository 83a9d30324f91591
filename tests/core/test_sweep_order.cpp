// The sweep order the engine gives nsgs (FCProblem::order, -assemble_sweep_order): the contacts
// by the height of their point, and nsgs visits them in that order (its reverse with
// -fc_nsgs_order reverse) to the same converged impulses.
#include "engine/assemble.hpp"
#include "cold_solve.hpp"
#include "engine/detect.hpp"
#include "packing.hpp"
#include "rel_diff.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <string>

using namespace delassus;
using namespace delassus::coretest;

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
  Solved rows, rev, given, height;
  ASSERT_EQ(SolveCold(a.fc, "nsgs", "order_rows_", 1e-10, 0, 20000, &rows), 0);
  ASSERT_EQ(SolveCold(a.fc, "nsgs", "order_rev_", 1e-10, 0, 20000, &rev, {{"nsgs_order", "reverse"}}), 0);
  // The rows reversed as the problem's order: the same arithmetic as -nsgs_order reverse.
  a.fc.order.resize(nc);
  std::iota(a.fc.order.rbegin(), a.fc.order.rend(), 0);
  ASSERT_EQ(SolveCold(a.fc, "nsgs", "order_given_", 1e-10, 0, 20000, &given), 0);
  EXPECT_EQ(given.res.iterations, rev.res.iterations);
  EXPECT_EQ(RelDiff(given.r, rev.r), 0) << "bit for bit";
  EXPECT_GT(RelDiff(rows.r, rev.r), 0) << "the two orders must differ for the check above to mean anything ("
                                       << rows.res.iterations << ", " << rev.res.iterations << " sweeps)";
  // By height: converged to the same impulses as in row order (the closed contacts make r unique here).
  Assembly b;
  b.sweep_order = Assembly::SweepOrder::top_down;
  ASSERT_EQ(AssembleProblem(w, w.s.v, w.s.w, -0.1, &b), 0);
  ASSERT_EQ(SolveCold(b.fc, "nsgs", "order_height_", 1e-10, 0, 20000, &height), 0);
  for (const Solved *o : {&rows, &rev, &given, &height}) EXPECT_TRUE(FCReasonConverged(o->res.reason));
  PetscReal nr;
  ASSERT_EQ(VecNorm(rows.r, NORM_2, &nr), 0);
  EXPECT_GT(nr, 0);
  EXPECT_LT(RelDiff(height.r, rows.r), 1e-7);
  EXPECT_NE(height.res.iterations, 0);
  FCProblemDestroy(&a.fc), FCProblemDestroy(&b.fc);
}
