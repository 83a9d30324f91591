// The local 3x3 solvers (fc_local.hpp) on random one-contact problems: the natural-map
// residual of the answer, optimality against brute-force minimisation of the convexified
// energy with the answer's own De Saxcé shift, agreement of all solvers on diag(a,b,b)
// blocks, and the Alart–Curnier Jacobian against finite differences.
#include "brute_force.hpp"
#include "solvers/local/fc_local.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace delassus;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

struct LocalCase {
  double mu;
  Matrix3d A; // SPD
  Vector3d c;
};

enum class Regime { takeoff, stick, slide };

Regime Classify(const LocalCase &k, const Vector3d &r) {
  if (r.norm() == 0) return Regime::takeoff;
  return r.tail<2>().norm() < k.mu * r(0) * (1 - 1e-9) ? Regime::stick : Regime::slide;
}

std::vector<LocalCase> RandomCases(int n, bool diagonal, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), E(0.3, 3), M(0.1, 1.0);
  std::vector<LocalCase> cs;
  for (int k = 0; k < n; k++) {
    LocalCase lc;
    lc.mu = M(rng);
    if (diagonal) {
      const double a = E(rng);
      lc.A = Vector3d(a, 3.5 * a * E(rng) / 1.65, 0).asDiagonal();
      lc.A(2, 2) = lc.A(1, 1);
    } else {
      Matrix3d G;
      for (int e = 0; e < 9; e++) G.data()[e] = U(rng);
      const Matrix3d Q = Eigen::HouseholderQR<Matrix3d>(G).householderQ();
      lc.A = Q * Vector3d(E(rng), E(rng), E(rng)).asDiagonal() * Q.transpose();
    }
    lc.c = Vector3d(U(rng), U(rng), U(rng));
    cs.push_back(lc);
  }
  return cs;
}

FCLocalBlock Block(const Matrix3d &A, FCLocalKind kind) {
  FCLocalBlock b;
  FCLocalBlockSetUp(A.data(), kind, &b); // Eigen is column-major, like BAIJ blocks
  return b;
}

Vector3d Solve(FCLocalKind kind, const LocalCase &k, bool *ok) {
  Vector3d r = Vector3d::Zero();
  FCLocalParams prm;
  prm.max_it = 100;
  *ok = FCLocalSolve(kind, k.mu, Block(k.A, kind), k.c.data(), r.data(), prm);
  return r;
}

double Residual(const LocalCase &k, const Vector3d &r) {
  return FCLocalResidual(k.mu, k.A.data(), k.c.data(), r.data());
}

// r solves the local Coulomb problem iff it minimises ½xᵀAx + (c + s e_N)ᵀx over K with its
// own shift s = mu‖u_T(r)‖ (A symmetric): compare with a brute-force minimiser.
void ExpectBruteForceOptimal(const LocalCase &k, const Vector3d &r) {
  const Vector3d u = k.A * r + k.c;
  const Vector3d cs = k.c + Vector3d(k.mu * u.tail<2>().norm(), 0, 0);
  auto f = [&](const Vector3d &x) { return 0.5 * x.dot(k.A * x) + cs.dot(x); };
  const double lmin = Eigen::SelfAdjointEigenSolver<Matrix3d>(k.A).eigenvalues()(0);
  const Vector3d b = fctest::MinimizeOverCone(k.mu, 2 * cs.norm() / lmin + 1e-3, f);
  EXPECT_LE(f(r), f(b) + 1e-12) << "r is not the minimiser: mu " << k.mu;
  EXPECT_LE((r - b).norm(), 1e-5 * (1 + r.norm()));
}

} // namespace

TEST(LocalSolvers, NewtonOnGeneralSPDBlocks) {
  int regimes[3] = {0, 0, 0};
  for (const LocalCase &k : RandomCases(400, false, 10)) {
    bool ok;
    const Vector3d r = Solve(FCLocalKind::newton_ac, k, &ok);
    EXPECT_TRUE(ok);
    EXPECT_LE(Residual(k, r), 1e-10) << "mu " << k.mu << "\nA\n" << k.A << "\nc " << k.c.transpose();
    regimes[(int)Classify(k, r)]++;
  }
  for (int g = 0; g < 3; g++) EXPECT_GT(regimes[g], 15) << "regime " << g << " barely exercised";
}

TEST(LocalSolvers, PureNewtonFromZeroWithoutShortcuts) {
  // FCLocalNewtonAC itself (no take-off / stick shortcut) converges from r = 0.
  int failures = 0;
  for (const LocalCase &k : RandomCases(400, false, 11)) {
    Vector3d r = Vector3d::Zero();
    if (!FCLocalNewtonAC(k.mu, k.A.data(), k.c.data(), r.data(), 1e-14, 100)) failures++;
    else EXPECT_LE(Residual(k, r), 1e-10);
  }
  EXPECT_LE(failures, 4); // the semismooth Newton may stall on a few; FCLocalSolve falls back
}

TEST(LocalSolvers, ProjectionOnGeneralSPDBlocks) {
  // A fixed point with a linear rate: on ill-conditioned blocks a few reach the iteration cap
  // before the 1e-14 relative change, but the residual is small on all.
  int capped = 0;
  for (const LocalCase &k : RandomCases(200, false, 12)) {
    bool ok;
    const Vector3d r = Solve(FCLocalKind::projection, k, &ok);
    capped += !ok;
    EXPECT_LE(Residual(k, r), 1e-10);
  }
  EXPECT_LE(capped, 4);
}

TEST(LocalSolvers, BruteForceOptimality) {
  for (const LocalCase &k : RandomCases(25, false, 13)) {
    bool ok;
    ExpectBruteForceOptimal(k, Solve(FCLocalKind::newton_ac, k, &ok));
  }
  for (const LocalCase &k : RandomCases(25, true, 14)) {
    bool ok;
    ExpectBruteForceOptimal(k, Solve(FCLocalKind::analytic, k, &ok));
  }
}

TEST(LocalSolvers, AllAgreeOnSphereBlocks) {
  int regimes[3] = {0, 0, 0};
  for (const LocalCase &k : RandomCases(400, true, 15)) {
    bool ok_a, ok_p, ok_n, ok_h;
    const Vector3d ra = Solve(FCLocalKind::analytic, k, &ok_a);
    const Vector3d rp = Solve(FCLocalKind::projection, k, &ok_p);
    const Vector3d rn = Solve(FCLocalKind::newton_ac, k, &ok_n);
    const Vector3d rh = Solve(FCLocalKind::hybrid, k, &ok_h);
    ASSERT_TRUE(ok_a && ok_p && ok_n && ok_h);
    EXPECT_LE(Residual(k, ra), 1e-12);
    EXPECT_LE((ra - rp).norm(), 1e-9 * (1 + ra.norm()));
    EXPECT_LE((ra - rn).norm(), 1e-9 * (1 + ra.norm()));
    EXPECT_EQ((ra - rh).norm(), 0); // hybrid is the closed form here
    regimes[(int)Classify(k, ra)]++;
  }
  for (int g = 0; g < 3; g++) EXPECT_GT(regimes[g], 40) << "regime " << g << " barely exercised";
}

TEST(LocalSolvers, AnalyticRejectsGeneralBlocks) {
  const LocalCase k = RandomCases(1, false, 16)[0];
  bool ok;
  Solve(FCLocalKind::analytic, k, &ok);
  EXPECT_FALSE(ok);
  EXPECT_FALSE(Block(k.A, FCLocalKind::analytic).sphere);
}

TEST(LocalSolvers, AlartCurnierJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(-1, 1);
  int checked = 0;
  for (const LocalCase &k : RandomCases(300, false, 18)) {
    const Vector3d r(U(rng) + 0.5, U(rng), U(rng));
    const double rn = 1 / k.A(0, 0), rt = 2 / (k.A(1, 1) + k.A(2, 2));
    Vector3d phi;
    Matrix3d J;
    FCLocalAlartCurnier(k.mu, k.A.data(), k.c.data(), r.data(), rn, rt, phi.data(), J.data());
    // central differences, skipped where a kink lies within the stencil (active set changes)
    const double h = 1e-6;
    Matrix3d Jfd;
    bool smooth = true;
    for (int j = 0; j < 3; j++) {
      Vector3d rp = r, rm = r, pp, pm;
      rp(j) += h, rm(j) -= h;
      Matrix3d Jp, Jm;
      FCLocalAlartCurnier(k.mu, k.A.data(), k.c.data(), rp.data(), rn, rt, pp.data(), Jp.data());
      FCLocalAlartCurnier(k.mu, k.A.data(), k.c.data(), rm.data(), rn, rt, pm.data(), Jm.data());
      if ((Jp - Jm).norm() > 1e-3 * (1 + J.norm())) smooth = false;
      Jfd.col(j) = (pp - pm) / (2 * h);
    }
    if (!smooth) continue;
    checked++;
    EXPECT_LE((J - Jfd).norm(), 1e-6 * (1 + J.norm()));
  }
  EXPECT_GT(checked, 250);
}
