// The Alart–Curnier and SOC Fischer–Burmeister functions (fc_ncp_functions.hpp): Jacobians
// against central finite differences at random points away from the kinks; on the kinks, the
// element returned is the limit of the Jacobians from the documented side (checked with finite
// differences at points approaching the kink); zeros at hand-made one-contact solutions.
#include "solvers/fc_cone.hpp"
#include "solvers/local/fc_ncp_functions.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

using namespace delassus;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

using Fun = std::function<Vector3d(const Vector3d &, const Vector3d &)>;

// Central differences of F(r, u) in r (B) and in u (A).
void FiniteDifferences(const Fun &F, const Vector3d &r, const Vector3d &u, double h, Matrix3d *A,
                       Matrix3d *B) {
  for (int j = 0; j < 3; j++) {
    Vector3d e = Vector3d::Zero();
    e(j) = h;
    B->col(j) = (F(r + e, u) - F(r - e, u)) / (2 * h);
    A->col(j) = (F(r, u + e) - F(r, u - e)) / (2 * h);
  }
}

struct Eval {
  Vector3d F;
  Matrix3d A, B;
};

Eval AC(FCACVariant v, double mu, const Vector3d &rho, const Vector3d &r, const Vector3d &u) {
  Eval e;
  FCAlartCurnierFunction(v, mu, rho.data(), r.data(), u.data(), e.F.data(), e.A.data(), e.B.data());
  return e;
}

Eval FB(double mu, double rho, const Vector3d &r, const Vector3d &u) {
  Eval e;
  FCFischerBurmeisterFunction(mu, rho, r.data(), u.data(), e.F.data(), e.A.data(), e.B.data());
  return e;
}

Vector3d ACF(FCACVariant v, double mu, const Vector3d &rho, const Vector3d &r, const Vector3d &u) {
  Vector3d F;
  FCAlartCurnierFunction(v, mu, rho.data(), r.data(), u.data(), F.data(), nullptr, nullptr);
  return F;
}

// Distance of (r, u) to the kinks of the AC function: r_N − rho_N u_N = 0, ‖v_T‖ = R, R = 0.
double ACKinkDistance(FCACVariant v, double mu, const Vector3d &rho, const Vector3d &r,
                      const Vector3d &u) {
  const double rvn = r(0) - rho(0) * u(0);
  const double R = mu * std::max(0.0, v == FCACVariant::ac ? rvn : r(0));
  const double nv = std::hypot(r(1) - rho(1) * u(1), r(2) - rho(2) * u(2));
  return std::min({std::fabs(rvn), std::fabs(nv - R), std::fabs(v == FCACVariant::ac ? rvn : r(0))});
}

// λ1 / λ2 of w = x∘x + y∘y for the FB arguments of (r, u).
double FBSpectralRatio(double mu, double rho, const Vector3d &r, const Vector3d &u) {
  const double nt = u.tail<2>().norm();
  const Vector3d x(mu * r(0), r(1), r(2)), y(rho * (u(0) + mu * nt), rho * mu * u(1), rho * mu * u(2));
  const double w0 = x.squaredNorm() + y.squaredNorm();
  const double s = (2 * (x(0) * x.tail<2>() + y(0) * y.tail<2>())).norm();
  return (w0 - s) / (w0 + s);
}

} // namespace

TEST(NCPFunctions, AlartCurnierJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1), M(0.05, 1.5), P(0.2, 3);
  int tested = 0, regions[2][3] = {};
  for (FCACVariant v : {FCACVariant::ac, FCACVariant::jm}) {
    for (int k = 0; k < 4000; k++) {
      const double mu = M(rng);
      const Vector3d rho(P(rng), P(rng), P(rng)), r(U(rng), U(rng), U(rng)), u(U(rng), U(rng), U(rng));
      if (ACKinkDistance(v, mu, rho, r, u) < 1e-3) continue;
      const Eval e = AC(v, mu, rho, r, u);
      Matrix3d Afd, Bfd;
      FiniteDifferences([&](const Vector3d &rr, const Vector3d &uu) { return ACF(v, mu, rho, rr, uu); },
                        r, u, 1e-6, &Afd, &Bfd);
      EXPECT_LE((e.A - Afd).norm(), 1e-7 * (1 + Afd.norm())) << "A at sample " << k;
      EXPECT_LE((e.B - Bfd).norm(), 1e-7 * (1 + Bfd.norm())) << "B at sample " << k;
      EXPECT_LE((e.F - ACF(v, mu, rho, r, u)).norm(), 0.0);
      // Which tangential branch: stick (A_TT = rho_T I), slide (B_TN ≠ 0) or zero radius.
      const int t = e.B(1, 0) != 0 || e.B(2, 0) != 0 ? 1 : (e.A(1, 1) != 0 ? 0 : 2);
      regions[(int)v][t]++;
      tested++;
    }
  }
  EXPECT_GT(tested, 5000);
  for (auto &rv : regions)
    for (int c : rv) EXPECT_GT(c, 100) << "every branch of the AC function is exercised";
}

TEST(NCPFunctions, AlartCurnierKinksGiveTheClosedSideLimit) {
  // On each kink the element must be the Jacobian of the active / sticking side, i.e. the limit
  // of finite-difference Jacobians at points that approach the kink from that side, and must
  // differ from the other side's limit (so the test sees the choice).
  // Binary-exact numbers, so that the points lie exactly on the kinks.
  const double mu = 0.625;
  const Vector3d rho(0.5, 0.5, 0.5);
  struct Kink {
    Vector3d r, u, into_closed; // a point on the kink and a direction (in r) into the closed side
  };
  std::vector<Kink> kinks;
  // r_N − rho_N u_N = 0 (and v_T = 0 = R): the closed side is the active contact.
  kinks.push_back({Vector3d(0.5, 0.0, 0.0), Vector3d(1.0, 0.0, 0.0), Vector3d(1, 0, 0)});
  // ‖v_T‖ = R: r_N − rho_N u_N = 1, R = mu = 0.625 = ‖(0.375, 0.5)‖; closed side = stick.
  kinks.push_back({Vector3d(1.25, 0.625, 0.375), Vector3d(0.5, 0.5, -0.25), -Vector3d(0, 0.6, 0.8)});
  for (const Kink &k : kinks) {
    const Eval e = AC(FCACVariant::ac, mu, rho, k.r, k.u);
    auto fd_at = [&](double t) {
      Matrix3d A, B;
      FiniteDifferences([&](const Vector3d &rr, const Vector3d &uu) { return ACF(FCACVariant::ac, mu, rho, rr, uu); },
                        k.r + t * k.into_closed, k.u, 1e-3 * t, &A, &B);
      return std::make_pair(A, B);
    };
    for (double t : {1e-2, 1e-4}) {
      auto [A, B] = fd_at(t);
      EXPECT_LE((e.A - A).norm() + (e.B - B).norm(), 20 * t) << "closed side, t = " << t;
      auto [Ao, Bo] = fd_at(-t);
      EXPECT_GT((e.A - Ao).norm() + (e.B - Bo).norm(), 0.1) << "the open side differs";
    }
  }
}

TEST(NCPFunctions, FischerBurmeisterJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1), M(0.05, 1.5), P(0.2, 3);
  int tested = 0;
  for (int k = 0; k < 4000; k++) {
    const double mu = k % 50 == 0 ? 0.0 : M(rng), rho = P(rng);
    const Vector3d r(U(rng), U(rng), U(rng)), u(U(rng), U(rng), U(rng));
    if (mu > 0 && (FBSpectralRatio(mu, rho, r, u) < 1e-3 || u.tail<2>().norm() < 1e-3)) continue;
    const Eval e = FB(mu, rho, r, u);
    Matrix3d Afd, Bfd;
    FiniteDifferences([&](const Vector3d &rr, const Vector3d &uu) {
      Vector3d F;
      FCFischerBurmeisterFunction(mu, rho, rr.data(), uu.data(), F.data(), nullptr, nullptr);
      return F;
    }, r, u, 1e-6, &Afd, &Bfd);
    EXPECT_LE((e.A - Afd).norm(), 1e-7 * (1 + Afd.norm())) << "A at sample " << k;
    EXPECT_LE((e.B - Bfd).norm(), 1e-7 * (1 + Bfd.norm())) << "B at sample " << k;
    tested++;
  }
  EXPECT_GT(tested, 2000);
}

TEST(NCPFunctions, FischerBurmeisterDegeneratePointsGiveAPathLimit) {
  // Where w = x∘x + y∘y is on the cone's boundary the element is the limit of the Jacobians
  // along (x + t e, y + t e): compare with finite differences at t > 0, which approach it as t
  // decreases; at x = y = 0 the limit is (1 − 1/√2) I for both arguments.
  auto phi = [](const Vector3d &x, const Vector3d &y) {
    Vector3d p;
    FCSOCFischerBurmeister(x.data(), y.data(), p.data(), nullptr, nullptr);
    return p;
  };
  const Vector3d e(1, 0, 0);
  const double c45 = std::sqrt(0.5);
  struct Pt {
    Vector3d x, y;
  };
  const std::vector<Pt> pts = {
      {Vector3d(1, 0.6, 0.8), Vector3d::Zero()},            // x on bd K, y = 0 (slide, u = 0)
      {Vector3d::Zero(), Vector3d(2, 0, -2)},               // x = 0, y on bd K (grazing take-off)
      {Vector3d(1, c45, c45), Vector3d(0.5, 0.5 * c45, 0.5 * c45)}, // both on one boundary ray
      {Vector3d::Zero(), Vector3d::Zero()}};
  for (const Pt &p : pts) {
    Vector3d f;
    Matrix3d Dx, Dy;
    FCSOCFischerBurmeister(p.x.data(), p.y.data(), f.data(), Dx.data(), Dy.data());
    ASSERT_TRUE(Dx.allFinite() && Dy.allFinite());
    double prev = 1e300;
    for (double t : {1e-2, 1e-3, 1e-4}) {
      Matrix3d Ax, Ay;
      FiniteDifferences(phi, p.x + t * e, p.y + t * e, 1e-4 * t, &Ay, &Ax);
      const double d = (Dx - Ax).norm() + (Dy - Ay).norm();
      EXPECT_LE(d, 30 * t) << "t = " << t;
      EXPECT_LE(d, prev * 1.01) << "approaches the limit";
      prev = d;
    }
  }
  Vector3d f;
  Matrix3d Dx, Dy;
  const Vector3d z = Vector3d::Zero();
  FCSOCFischerBurmeister(z.data(), z.data(), f.data(), Dx.data(), Dy.data());
  EXPECT_LE((Dx - (1 - c45) * Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_LE((Dy - (1 - c45) * Matrix3d::Identity()).norm(), 1e-15);
}

TEST(NCPFunctions, ZeroAtHandMadeOneContactSolutions) {
  // One contact, W = diag(a, b, b): take-off (q_N ≥ 0: r = 0), stick (r = −W⁻¹q in K), slide
  // (r_N = −q_N/a, r_T = −mu r_N q_T/‖q_T‖, when b mu r_N < ‖q_T‖). Both functions vanish
  // there, and do not vanish at a wrong answer.
  const double a = 2.0, b = 7.0, mu = 0.3;
  const Vector3d rho(1 / a, 1 / b, 1 / b);
  struct Case {
    const char *name;
    Vector3d q, r;
  };
  std::vector<Case> cases;
  cases.push_back({"take-off", Vector3d(0.4, -1.0, 2.0), Vector3d::Zero()});
  {
    const Vector3d q(-1.0, 0.1, -0.05);
    cases.push_back({"stick", q, Vector3d(-q(0) / a, -q(1) / b, -q(2) / b)});
  }
  {
    const Vector3d q(-1.0, 3.0, -4.0);
    const double rn = -q(0) / a;
    cases.push_back({"slide", q, Vector3d(rn, -mu * rn * 0.6, mu * rn * 0.8)});
  }
  for (const Case &c : cases) {
    const Vector3d u = Vector3d(a, b, b).cwiseProduct(c.r) + c.q;
    const double scale = c.q.norm();
    EXPECT_LE(FCNaturalMapSq(mu, c.r.data(), u.data()), 1e-28 * scale * scale) << c.name;
    for (FCACVariant v : {FCACVariant::ac, FCACVariant::jm})
      EXPECT_LE(ACF(v, mu, rho, c.r, u).norm(), 1e-14 * scale) << c.name;
    EXPECT_LE(FB(mu, 1 / b, c.r, u).F.norm(), 1e-14 * scale) << c.name;
    const Vector3d wrong = c.r + Vector3d(0.01, 0.02, 0);
    const Vector3d uw = Vector3d(a, b, b).cwiseProduct(wrong) + c.q;
    EXPECT_GT(ACF(FCACVariant::ac, mu, rho, wrong, uw).norm(), 1e-4) << c.name;
    EXPECT_GT(FB(mu, 1 / b, wrong, uw).F.norm(), 1e-4) << c.name;
  }
}
