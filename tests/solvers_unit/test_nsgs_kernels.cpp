// The pieces of an nsgs sweep that have a fast and a plain form give the same numbers: the
// block-row product with AVX2/FMA against the portable one (nsgs_rows.hpp), on random block rows
// with the diagonal block anywhere; FCNorm2 against std::hypot, also where the squares under-
// or overflow; and the Anderson mix (fc_anderson.hpp) against a dense type-II Anderson written
// here from its definition, on a linear fixed-point map.
#include "solvers/fc_anderson.hpp"
#include "solvers/fc_cone.hpp"
#include "solvers/impls/nsgs_rows.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <random>
#include <vector>

using namespace delassus;

TEST(NSGSKernels, BlockRowProductAVX2MatchesScalar) {
  if (!NSGSHaveAVX2()) GTEST_SKIP() << "no AVX2/FMA on this CPU: only the scalar product is used";
#ifdef DELASSUS_NSGS_AVX2
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  const PetscInt ncols = 40;
  std::vector<PetscScalar> r(3 * ncols);
  for (auto &x : r) x = U(rng);
  for (int trial = 0; trial < 200; trial++) {
    const PetscInt nb = 1 + trial % 17, kd = trial % nb; // blocks in the row, the diagonal one
    std::vector<PetscInt> ja(nb);
    std::vector<PetscScalar> wa(9 * nb); // exactly the row's blocks: a load past them would show in ASan/valgrind
    for (auto &c : ja) c = (PetscInt)(rng() % ncols);
    for (auto &x : wa) x = U(rng);
    PetscReal cs[3] = {0.5, -0.25, 0.125}, cv[3] = {0.5, -0.25, 0.125}, exact[3] = {0.5, -0.25, 0.125};
    for (PetscInt k = 0; k < nb; k++)
      if (k != kd)
        for (int a = 0; a < 3; a++)
          for (int b = 0; b < 3; b++) exact[a] += wa[9 * k + 3 * b + a] * r[3 * ja[k] + b];
    NSGSRowScalar::add(ja.data(), wa.data(), 0, kd, nb, r.data(), cs);
    NSGSRowAVX2::add(ja.data(), wa.data(), 0, kd, nb, r.data(), cv);
    for (int a = 0; a < 3; a++) {
      EXPECT_NEAR(cs[a], exact[a], 1e-13) << "scalar, trial " << trial;
      EXPECT_NEAR(cv[a], exact[a], 1e-13) << "AVX2, trial " << trial;
    }
  }
#endif
}

TEST(NSGSKernels, Norm2MatchesHypot) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1), E(-320, 300);
  for (int k = 0; k < 5000; k++) {
    const double a = U(rng) * std::pow(10.0, E(rng)), b = U(rng) * std::pow(10.0, E(rng));
    const double h = std::hypot(a, b);
    EXPECT_LE(std::fabs(FCNorm2(a, b) - h), 4e-16 * h) << a << ", " << b;
  }
  EXPECT_EQ(FCNorm2(0, 0), 0);
  EXPECT_DOUBLE_EQ(FCNorm2(3e200, 4e200), 5e200); // hypot's path: the squares overflow
  EXPECT_DOUBLE_EQ(FCNorm2(3e-200, 4e-200), 5e-200); // and underflow
  EXPECT_EQ(FCNorm2(-3, 4), 5);
}

namespace {

// Type-II Anderson (Walker & Ni) from its definition: the last m differences of f = G(x) - x
// and of g = G(x), gamma from the same regularised normal equations, no projection.
struct DenseAnderson {
  DenseAnderson(PetscInt m_, double safeguard_) : m(m_), safeguard(safeguard_) {}
  PetscInt m;
  double safeguard;
  std::deque<Eigen::VectorXd> dF, dG;
  Eigen::VectorXd f_prev, g_prev;
  double fn_prev = 0;
  bool have_prev = false, last_mixed = false;

  Eigen::VectorXd mix(const Eigen::VectorXd &x, const Eigen::VectorXd &g) {
    const Eigen::VectorXd f = g - x;
    const double fn = f.norm();
    if (have_prev && last_mixed && fn > safeguard * fn_prev) {
      dF.clear(), dG.clear();
    } else if (have_prev) {
      dF.push_back(f - f_prev), dG.push_back(g - g_prev);
      if ((PetscInt)dF.size() > m) dF.pop_front(), dG.pop_front();
    }
    f_prev = f, g_prev = g, fn_prev = fn, have_prev = true, last_mixed = false;
    if (dF.empty()) return g;
    const PetscInt c = (PetscInt)dF.size();
    Eigen::MatrixXd F(x.size(), c), Gd(x.size(), c);
    for (PetscInt i = 0; i < c; i++) F.col(i) = dF[i], Gd.col(i) = dG[i];
    Eigen::MatrixXd A = F.transpose() * F;
    A.diagonal().array() += 1e-12 * A.diagonal().maxCoeff();
    const Eigen::VectorXd gamma = A.ldlt().solve(F.transpose() * f);
    last_mixed = true;
    return g - Gd * gamma;
  }
};

} // namespace

TEST(NSGSKernels, AndersonMixMatchesTheDenseDefinition) {
  const PetscInt n = 12, m = 3;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::MatrixXd M(n, n);
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt j = 0; j < n; j++) M(i, j) = U(rng);
  M *= 0.9 / M.operatorNorm(); // a contraction, x <- M x + b
  Eigen::VectorXd b(n);
  for (PetscInt i = 0; i < n; i++) b(i) = U(rng);
  for (double safeguard : {1e300, 0.05}) { // never restarted; restarted when f falls by less than 20x
    FCAnderson aa;
    Vec x, g, next;
    ASSERT_EQ(VecCreateSeq(PETSC_COMM_SELF, n, &x), 0);
    ASSERT_EQ(VecDuplicate(x, &g), 0);
    ASSERT_EQ(VecDuplicate(x, &next), 0);
    ASSERT_EQ(aa.setUp(x, m, safeguard, 0), 0);
    aa.setProject(false);
    DenseAnderson ref(m, safeguard);
    Eigen::VectorXd xr = Eigen::VectorXd::Zero(n);
    ASSERT_EQ(VecSet(x, 0.0), 0);
    const FCProblem none; // only read to project
    for (int k = 0; k < 12; k++) {
      const Eigen::VectorXd gr = M * xr + b;
      PetscScalar *ga;
      ASSERT_EQ(VecGetArray(g, &ga), 0);
      for (PetscInt i = 0; i < n; i++) ga[i] = gr(i);
      ASSERT_EQ(VecRestoreArray(g, &ga), 0);
      ASSERT_EQ(aa.mix(none, x, g, next), 0);
      xr = ref.mix(xr, gr);
      const PetscScalar *na;
      ASSERT_EQ(VecGetArrayRead(next, &na), 0);
      for (PetscInt i = 0; i < n; i++) EXPECT_NEAR(na[i], xr(i), 1e-12 * (1 + xr.norm())) << "mix " << k << ", entry " << i;
      ASSERT_EQ(VecRestoreArrayRead(next, &na), 0);
      ASSERT_EQ(VecCopy(next, x), 0);
    }
    EXPECT_GT(aa.mixes(), 0);
    if (safeguard < 1) {
      EXPECT_GT(aa.restarts(), 0) << "the restart path was not exercised";
    }
    ASSERT_EQ(VecDestroy(&x), 0);
    ASSERT_EQ(VecDestroy(&g), 0);
    ASSERT_EQ(VecDestroy(&next), 0);
  }
}
