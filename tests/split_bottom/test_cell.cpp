// The split-bottom cell's geometry: rough surfaces where the options say, the split at lx/2, a
// gas without overlaps, the grain count from the filling height.
#include "cases/case.hpp"
#include "cases/split_bottom/case_split_bottom.hpp"

#include <gtest/gtest.h>

using namespace delassus;

TEST(SplitBottomCell, RoughSurfacesSplitAndGas) {
  SBParams p;
  p.n = 300, p.lx = 0.02, p.ly = 0.008, p.piston_mass = 1e-4; // (SBParamsFromOptions derives the mass)
  World w;
  std::vector<SBRole> roles;
  double H_gas;
  ASSERT_EQ(SBBuildCell(p, &w, &roles, &H_gas), 0);
  ASSERT_EQ(roles.size(), (size_t)w.s.size());
  const double s = p.surface(); // 1.8 mm: the mean glued diameter
  EXPECT_DOUBLE_EQ(s, 1.8e-3);
  double top = 0, left = 0, right = 0;
  int nb = 0, nl = 0, nr = 0, nbl = 0, nbr = 0, nm = 0;
  for (PetscInt b = 0; b < w.s.size(); b++) {
    const Vec3 x = w.s.x.col(b);
    const double r = w.s.radius(b);
    switch (roles[b]) {
    case SBRole::bottom_left:
    case SBRole::bottom_right:
      top += x.z() + r, nb++;
      EXPECT_NEAR(x.z() - r, -s, 1e-15); // resting on the back stop
      (roles[b] == SBRole::bottom_left ? nbl : nbr)++;
      EXPECT_EQ(roles[b] == SBRole::bottom_left, x.x() < p.lx / 2);
      break;
    case SBRole::wall_left: left += x.x() + r, nl++; break;
    case SBRole::wall_right: right += x.x() - r, nr++; break;
    case SBRole::mobile:
      nm++;
      EXPECT_TRUE(x.x() >= r && x.x() <= p.lx - r && x.z() >= r && x.z() <= H_gas - r);
      EXPECT_EQ(w.s.kind[b], BodyKind::mobile);
      break;
    }
    if (roles[b] != SBRole::mobile) {
      EXPECT_EQ(w.s.kind[b], BodyKind::driven);
    }
  }
  EXPECT_EQ(nm, 300);
  EXPECT_EQ(nbl, nbr);
  EXPECT_EQ(nl, nr);
  // The mean surface of each rough layer lies at z = 0, x = 0, x = lx within the scatter of its
  // radii (uniform on [0.8, 1] mm: sigma of one diameter 0.115 mm).
  EXPECT_NEAR(top / nb, 0, 4 * 0.115e-3 / std::sqrt(nb));
  EXPECT_NEAR(left / nl, 0, 4 * 0.115e-3 / std::sqrt(nl));
  EXPECT_NEAR(right / nr, p.lx, 4 * 0.115e-3 / std::sqrt(nr));
  // Side walls reach the gas height, so no grain can sit on top of a wall column.
  double zmax = -1;
  for (PetscInt b = 0; b < w.s.size(); b++)
    if (roles[b] == SBRole::wall_left) zmax = std::max(zmax, w.s.x(2, b) + w.s.radius(b));
  EXPECT_GE(zmax, H_gas - 2 * p.r_max);
  EXPECT_NEAR(w.piston.z, H_gas, 1e-15);
  EXPECT_NEAR(w.piston.force, p.pressure * p.area(), 1e-15);
  EXPECT_NEAR(H_gas * p.gas_fraction * p.area(), p.n * p.meanGrainVolume(), 1e-12);
  w.numberDofs();
  EXPECT_EQ(WorldValidate(w), 0); // no overlaps beyond the tolerance
}

TEST(SplitBottomCell, MeanGrainVolume) {
  SBParams p; // radii uniform on [0.8, 1] mm: <r^3> = (1 - 0.8^4) / (4 * 0.2) mm^3
  EXPECT_NEAR(p.meanGrainVolume(), 4.0 / 3.0 * M_PI * (1 - 0.4096) / 0.8 * 1e-9, 1e-22);
}

// -sb_n 0 means "from -sb_height" (its help says so): a run can give a height over a case file
// that names a grain count (sb-reproduce's ref-height runs on the ref case), and gets the N the
// height asks for; -sb_n 0 without a height is refused.
TEST(SplitBottomCell, GrainCountZeroTakesItFromTheHeight) {
  const auto count = [](bool height, SBParams *p) {
    PetscCall(PetscOptionsSetValue(nullptr, "-sb_n", "0"));
    if (height) PetscCall(PetscOptionsSetValue(nullptr, "-sb_height", "0.008"));
    PetscCall(PetscOptionsSetValue(nullptr, "-sb_lx", "0.08"));
    PetscCall(PetscOptionsSetValue(nullptr, "-sb_ly", "0.025"));
    PetscErrorCode ierr = SBParamsFromOptions(p);
    if (!ierr) {
      PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr));
      ierr = SBParamsComplete(p, Vec3::Zero());
      PetscCall(PetscPopErrorHandler());
    }
    for (const char *o : {"-sb_n", "-sb_height", "-sb_lx", "-sb_ly"}) PetscCall(PetscOptionsClearValue(nullptr, o));
    return ierr;
  };
  SBParams p;
  ASSERT_EQ(count(true, &p), 0);
  EXPECT_EQ(p.n, std::lround(p.phi_estimate * 0.08 * 0.025 * 0.008 / p.meanGrainVolume()));
  EXPECT_GT(p.n, 3000);
  SBParams q;
  EXPECT_NE(count(false, &q), 0);
}
