// Projection onto the Coulomb cone (fc_cone.hpp) against its defining properties and against
// brute-force minimisation of the distance over a parametrisation of K.
#include "brute_force.hpp"
#include "solvers/fc_cone.hpp"
#include "test_problems.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace delassus;
using Eigen::Vector3d;

namespace {

Vector3d Project(double mu, const Vector3d &z) {
  Vector3d p = z;
  FCProjectCone(mu, p.data());
  return p;
}

// Random points in all three regions (inside K, inside the polar cone, in between).
struct Sample {
  double mu;
  Vector3d z;
};
std::vector<Sample> Samples(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), M(0.05, 2);
  std::vector<Sample> s;
  for (int k = 0; k < n; k++) s.push_back({M(rng), Vector3d(U(rng), U(rng), U(rng))});
  return s;
}

} // namespace

TEST(ConeProjection, PropertiesOnRandomPoints) {
  int inside = 0, polar = 0, boundary = 0;
  for (const Sample &s : Samples(2000, 1)) {
    const Vector3d p = Project(s.mu, s.z), w = s.z - p;
    const double scale = s.z.norm();
    // P(z) ∈ K
    EXPECT_LE(p.tail<2>().norm(), s.mu * p(0) + 1e-14 * scale);
    // idempotent
    EXPECT_LE((Project(s.mu, p) - p).norm(), 1e-14 * scale);
    // z − P(z) lies in the polar cone −K* = {w_N + mu‖w_T‖ ≤ 0} ...
    EXPECT_LE(w(0) + s.mu * w.tail<2>().norm(), 1e-13 * scale);
    // ... and is orthogonal to P(z)
    EXPECT_NEAR(w.dot(p), 0, 1e-14 * scale * scale);
    if (w.norm() == 0) inside++;
    else if (p.norm() == 0) polar++;
    else boundary++;
  }
  // all three cases of the closed form were exercised
  EXPECT_GT(inside, 100);
  EXPECT_GT(polar, 100);
  EXPECT_GT(boundary, 100);
}

TEST(ConeProjection, MatchesBruteForceMinimisation) {
  for (const Sample &s : Samples(40, 2)) {
    const Vector3d p = Project(s.mu, s.z);
    const Vector3d b = fctest::MinimizeOverCone(
        s.mu, 2 * s.z.norm(), [&](const Vector3d &x) { return (x - s.z).squaredNorm(); });
    EXPECT_LE((p - b).norm(), 1e-6 * s.z.norm()) << "mu " << s.mu << " z " << s.z.transpose();
    // nothing on the grid is closer than the closed form
    EXPECT_LE((p - s.z).norm(), (b - s.z).norm() + 1e-14);
  }
}

TEST(ConeProjection, TestsOwnProjectionAgrees) {
  // the tests' independent residual uses its own projection: both must agree
  for (const Sample &s : Samples(500, 3))
    EXPECT_LE((Project(s.mu, s.z) - fctest::ProjectCone(s.mu, s.z)).norm(), 1e-15 * s.z.norm() + 1e-300);
}

TEST(ConeProjection, NaturalMapVanishesOnKnownSolutions) {
  const double mu = 0.4;
  // take-off: r = 0, u_N > 0
  const double r0[3] = {0, 0, 0}, u0[3] = {0.3, 0.1, -0.2};
  EXPECT_EQ(FCNaturalMapSq(mu, r0, u0), 0);
  // stick: r strictly inside K, u = 0
  const double r1[3] = {1, 0.1, 0.2}, u1[3] = {0, 0, 0};
  EXPECT_EQ(FCNaturalMapSq(mu, r1, u1), 0);
  // slide: r on the boundary opposite u_T, u_N = 0
  const double r2[3] = {1, -0.4 * 0.6, -0.4 * 0.8}, u2[3] = {0, 0.6, 0.8};
  EXPECT_LT(FCNaturalMapSq(mu, r2, u2), 1e-30);
  // a non-solution: sliding with the wrong direction
  const double r3[3] = {1, 0.4 * 0.6, 0.4 * 0.8};
  EXPECT_GT(FCNaturalMapSq(mu, r3, u2), 0.1);
}
