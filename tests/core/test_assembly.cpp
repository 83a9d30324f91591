// W assembled by delassus against PETSc's own products H M^-1 H^T; H against the geometric
// relative velocity at the contact points; the cell-list detection against all pairs.
#include "engine/assemble.hpp"
#include "engine/detect.hpp"
#include "packing.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

using namespace delassus;
using delassus::coretest::MakePacking;

namespace {

double FrobeniusDiff(Mat A, Mat B) {
  Mat D;
  PetscReal nd, nb;
  EXPECT_EQ(MatDuplicate(A, MAT_COPY_VALUES, &D), 0);
  EXPECT_EQ(MatAXPY(D, -1.0, B, DIFFERENT_NONZERO_PATTERN), 0);
  EXPECT_EQ(MatNorm(D, NORM_FROBENIUS, &nd), 0);
  EXPECT_EQ(MatNorm(B, NORM_FROBENIUS, &nb), 0);
  MatDestroy(&D);
  return nd / nb;
}

} // namespace

TEST(Assembly, DelassusEqualsHMinvHt) {
  World w = MakePacking(6, 5, 5, 7);
  ASSERT_EQ(DetectContacts(&w), 0);
  ASSERT_GT(w.c.size(), 300);
  Assembly a;
  a.lowrank_min_contacts = -1; // the piston's dense block in W itself
  ASSERT_EQ(AssembleProblem(w, w.s.v, w.s.w, 0.0, &a), 0);
  Mat H, HM, C, Waij;
  Vec minv;
  ASSERT_EQ(AssembleH(w, &H, &minv), 0);
  ASSERT_EQ(MatDuplicate(H, MAT_COPY_VALUES, &HM), 0);
  ASSERT_EQ(MatDiagonalScale(HM, nullptr, minv), 0);
  ASSERT_EQ(MatMatTransposeMult(HM, H, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &C), 0);
  ASSERT_EQ(MatConvert(a.fc.W, MATAIJ, MAT_INITIAL_MATRIX, &Waij), 0);
  EXPECT_LT(FrobeniusDiff(Waij, C), 1e-14);
  // The preallocation was exact: no block beyond those with values (MAT_NEW_NONZERO_ALLOCATION_ERR
  // would have failed assembly otherwise), and no unused preallocated block.
  MatInfo info;
  ASSERT_EQ(MatGetInfo(a.fc.W, MAT_LOCAL, &info), 0);
  EXPECT_EQ(info.nz_unneeded, 0.0);
  MatDestroy(&H), MatDestroy(&HM), MatDestroy(&C), MatDestroy(&Waij), VecDestroy(&minv);
  FCProblemDestroy(&a.fc);
}

TEST(Assembly, JacobianGivesContactPointVelocity) {
  World w = MakePacking(4, 4, 4, 11);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0, 1);
  for (PetscInt b = 0; b < w.s.size(); b++)
    if (w.s.kind[b] == BodyKind::mobile) {
      w.s.v.col(b) = Vec3(N(rng), N(rng), N(rng));
      w.s.w.col(b) = 100 * Vec3(N(rng), N(rng), N(rng));
    }
  w.piston.vz = N(rng);
  w.planes[0].velocity = Vec3(0.01, 0.02, 0);
  ASSERT_EQ(DetectContacts(&w), 0);
  const PetscInt n = w.s.size();
  double worst = 0;
  for (PetscInt k = 0; k < w.c.size(); k++) {
    Jac Ji, Jj;
    ContactJacobian(w, k, &Ji, &Jj);
    const PetscInt i = w.c.i[k], j = w.c.j[k];
    const Vec3 nrm = w.c.n.col(k);
    // Geometric velocity of the material point at the contact, body by body.
    const Vec3 pj = w.s.v.col(j) + w.s.w.col(j).cross(-w.s.radius(j) * nrm);
    Vec3 pi;
    if (i < n) {
      const bool mob = w.s.kind[i] == BodyKind::mobile;
      const Vec3 vi = mob ? Vec3(w.s.v.col(i)) : Vec3(w.s.v_drive.col(i));
      const Vec3 wi = mob ? Vec3(w.s.w.col(i)) : Vec3::Zero();
      pi = vi + wi.cross(w.s.radius(i) * nrm);
    }
    else if (i == w.pistonId()) pi = Vec3(0, 0, w.piston.vz);
    else pi = w.planes[i - n].velocity;
    const Vec3 rel = pj - pi;
    const Vec3 want(rel.dot(nrm), rel.dot(w.c.t1.col(k)), rel.dot(w.c.t2.col(k)));
    const Vec3 got = Ji * BodyVelocity(w, i, w.s.v, w.s.w, w.piston.vz) + Jj * BodyVelocity(w, j, w.s.v, w.s.w, w.piston.vz);
    worst = std::max(worst, (got - want).norm() / (1 + want.norm()));
    // The frame is orthonormal and right-handed.
    EXPECT_NEAR(nrm.cross(w.c.t1.col(k)).dot(w.c.t2.col(k)), 1.0, 1e-14);
  }
  EXPECT_LT(worst, 1e-13);
}

TEST(Detection, CellListFindsExactlyTheBruteForcePairs) {
  for (unsigned seed : {1u, 2u, 3u}) {
    World w = MakePacking(5, 3, 4, seed); // ny = 3 cells: the periodic wrap is exercised
    ASSERT_EQ(DetectContacts(&w), 0);
    std::set<std::pair<PetscInt, PetscInt>> found, brute;
    const PetscInt n = w.s.size();
    for (PetscInt k = 0; k < w.c.size(); k++)
      if (w.c.i[k] < n) {
        const auto pr = std::minmax(w.c.i[k], w.c.j[k]);
        EXPECT_TRUE(found.insert(pr).second) << "pair found twice";
      }
    const double alert = w.par.alert * w.s.radius.minCoeff();
    for (PetscInt a = 0; a < n; a++)
      for (PetscInt b = a + 1; b < n; b++) {
        if (w.s.kind[a] != BodyKind::mobile && w.s.kind[b] != BodyKind::mobile) continue;
        if (w.delta(w.s.x.col(a), w.s.x.col(b)).norm() - w.s.radius(a) - w.s.radius(b) < alert) brute.insert({a, b});
      }
    EXPECT_EQ(found, brute);
    EXPECT_GT(brute.size(), 100u);
  }
}

TEST(Assembly, FreeVelocityTermIsHvPlusGapOverDt) {
  World w = MakePacking(5, 4, 4, 5);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> N(0, 1);
  Points v = Points::Zero(3, w.s.size()), om = Points::Zero(3, w.s.size());
  for (PetscInt b = 0; b < w.s.size(); b++)
    if (w.s.kind[b] == BodyKind::mobile) v.col(b) = Vec3(N(rng), N(rng), N(rng)), om.col(b) = 100 * Vec3(N(rng), N(rng), N(rng));
  const double vz = N(rng);
  w.planes[0].velocity = Vec3(0.01, -0.02, 0);
  ASSERT_EQ(DetectContacts(&w), 0);
  Assembly a;
  ASSERT_EQ(AssembleProblem(w, v, om, vz, &a), 0);
  // q from PETSc's H times the dof vector, plus the velocities of the kinematic bodies.
  Mat H;
  Vec minv, x, hx;
  ASSERT_EQ(AssembleH(w, &H, &minv), 0);
  ASSERT_EQ(MatCreateVecs(H, &x, &hx), 0);
  for (PetscInt b = 0; b < w.s.size(); b++)
    for (int d = 0; d < 3 && w.s.dof[b] >= 0; d++) {
      ASSERT_EQ(VecSetValue(x, w.s.dof[b] + d, v(d, b), INSERT_VALUES), 0);
      ASSERT_EQ(VecSetValue(x, w.s.dof[b] + 3 + d, om(d, b), INSERT_VALUES), 0);
    }
  ASSERT_EQ(VecSetValue(x, w.piston.dof, vz, INSERT_VALUES), 0);
  ASSERT_EQ(VecAssemblyBegin(x), 0);
  ASSERT_EQ(VecAssemblyEnd(x), 0);
  ASSERT_EQ(MatMult(H, x, hx), 0);
  const PetscScalar *q, *h;
  ASSERT_EQ(VecGetArrayRead(a.fc.q, &q), 0);
  ASSERT_EQ(VecGetArrayRead(hx, &h), 0);
  double worst = 0;
  const PetscInt n = w.s.size();
  for (PetscInt k = 0; k < w.c.size(); k++) {
    const PetscInt i = w.c.i[k], j = w.c.j[k];
    Vec3 want(h[3 * k] + w.c.gap[k] / w.par.dt, h[3 * k + 1], h[3 * k + 2]);
    // Kinematic bodies have no columns in H: their prescribed velocity enters q directly.
    for (auto [b, sgn] : {std::pair{i, -1.0}, std::pair{j, 1.0}}) {
      Vec3 vb = Vec3::Zero();
      if (b < n && w.s.kind[b] != BodyKind::mobile) vb = w.s.v_drive.col(b);
      if (b >= n && b < w.pistonId()) vb = w.planes[b - n].velocity;
      want += sgn * Vec3(w.c.n.col(k).dot(vb), w.c.t1.col(k).dot(vb), w.c.t2.col(k).dot(vb));
    }
    worst = std::max(worst, (Vec3(q[3 * k], q[3 * k + 1], q[3 * k + 2]) - want).norm() / (1 + want.norm()));
  }
  EXPECT_GT(w.c.size(), 100);
  EXPECT_LT(worst, 1e-12);
  VecRestoreArrayRead(a.fc.q, &q), VecRestoreArrayRead(hx, &h);
  MatDestroy(&H), VecDestroy(&minv), VecDestroy(&x), VecDestroy(&hx);
  FCProblemDestroy(&a.fc);
}
