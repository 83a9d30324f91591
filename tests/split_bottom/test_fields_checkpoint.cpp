// The coarse-grained field accumulator against closed-form answers (a loaded column, a branch
// cut by the grid, velocity fluctuations), and the checkpoint byte format (round trip,
// truncation, checksum, slot fallback).
#include "io/checkpoint.hpp"
#include "cases/split_bottom/fields.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace delassus;

namespace {

const double R = 1e-3, L = 5e-3, dt = 1e-4;

// Two spheres of radius R stacked at x = -R on a bottom plane (z = 0) under the piston (z = 4R).
World Column(double f) {
  World w;
  w.par.dt = dt;
  w.s.add(Vec3(-R, 0, R), R, 2400, BodyKind::mobile);
  w.s.add(Vec3(-R, 0, 3 * R), R, 2400, BodyKind::mobile);
  w.planes.push_back(Plane{});
  w.piston.active = true;
  w.piston.z = 4 * R;
  w.c.push(w.planeId(0), 0, Vec3::UnitZ(), 0, 0.2);
  w.c.push(0, 1, Vec3::UnitZ(), 0, 0.2);
  w.c.push(w.pistonId(), 1, -Vec3::UnitZ(), 0, 0.0);
  w.c.r_world.col(0) = Vec3(0, 0, f * dt);
  w.c.r_world.col(1) = Vec3(0, 0, f * dt);
  w.c.r_world.col(2) = Vec3(0, 0, -f * dt);
  return w;
}

FieldGrid Grid(int nx, int nz, double x0) {
  FieldGrid g;
  g.x0 = x0, g.dx = 2 * R, g.nx = nx, g.z0 = 0, g.dz = R, g.nz = nz, g.ly = L;
  return g;
}

} // namespace

TEST(Fields, LoadedColumnCarriesThePistonPressure) {
  const double f = 0.3; // N through the column
  World w = Column(f);
  FieldAccumulator acc;
  acc.setGrid(Grid(2, 4, -2 * R));
  for (int k = 0; k < 3; k++) acc.addStep(w);
  FieldWindow r;
  acc.result(&r);
  const double p = f / (2 * R * L); // the force over a cell's horizontal face
  for (int iz = 0; iz < 4; iz++) {
    EXPECT_NEAR(r.sigma_contact[9 * (iz * 2 + 0) + 8], p, 1e-12 * p) << "column cell z " << iz;
    EXPECT_EQ(r.sigma_contact[9 * (iz * 2 + 1) + 8], 0.0) << "empty column, z " << iz;
    for (int e = 0; e < 8; e++) EXPECT_EQ(r.sigma_contact[9 * (iz * 2) + e], 0.0);
  }
  const double m = 2400 * 4.0 / 3.0 * M_PI * R * R * R;
  // Centres at z = R and 3R lie on cell boundaries and belong to the cell above (z rows 1, 3).
  EXPECT_NEAR(r.mass[1 * 2 + 0], m, 1e-15 * m);
  EXPECT_NEAR(r.mass[3 * 2 + 0], m, 1e-15 * m);
  EXPECT_EQ(r.mass[0], 0.0);
  EXPECT_TRUE(std::isnan(r.v[0])); // no grain ever in cell (0, 0): velocity undefined
  EXPECT_EQ(r.v[3 * 2], 0.0);
  EXPECT_EQ(acc.steps(), 3);
  EXPECT_NEAR(acc.time(), 3 * dt, 1e-18);
}

TEST(Fields, BranchIsSplitByItsLengthInEachCell) {
  // A contact from (0.5, 0.5) to (2.5, 1.5) in cell units (dx = 2R, dz = R) crosses x = 1, 2
  // and z = 1 at 1/4, 3/4 and 1/2 of its length: four equal pieces.
  World w;
  w.par.dt = dt;
  const double r0 = 0.5 * R;
  w.s.add(Vec3(0.5 * 2 * R, 0, 0.5 * R), r0, 2400, BodyKind::driven);
  const Vec3 xj(2.5 * 2 * R, 0, 1.5 * R);
  w.s.add(xj, r0, 2400, BodyKind::mobile);
  const Vec3 d = xj - w.s.x.col(0);
  w.c.push(0, 1, d.normalized(), d.norm() - 2 * r0, 0.2);
  const Vec3 imp(1e-6, 2e-6, 3e-6);
  w.c.r_world.col(0) = imp;
  FieldAccumulator acc;
  acc.setGrid(Grid(3, 2, 0));
  acc.addStep(w);
  FieldWindow r;
  acc.result(&r);
  const double V = 2 * R * R * L;
  const Eigen::Matrix3d full = d * imp.transpose() / (V * dt);
  const int pieces[4][2] = {{0, 0}, {1, 0}, {1, 1}, {2, 1}}; // (ix, iz)
  double total = 0;
  for (auto [ix, iz] : pieces)
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) EXPECT_NEAR(r.sigma_contact[9 * (iz * 3 + ix) + 3 * a + b], 0.25 * full(a, b), 1e-9 * full.norm());
  for (double v : r.sigma_contact) total += v;
  EXPECT_NEAR(total, full.sum(), 1e-9 * full.norm());
  EXPECT_EQ(r.sigma_contact[9 * (0 * 3 + 2)], 0.0); // cell (2, 0) is not crossed
}

TEST(Fields, KineticStressIsTheFluctuationAboutTheCellMean) {
  World w;
  w.par.dt = dt;
  const double u = 0.01, vy = 0.007;
  w.s.add(Vec3(0.5 * R, 0, 0.5 * R), 0.4 * R, 2400, BodyKind::mobile);
  w.s.add(Vec3(1.5 * R, 0, 0.5 * R), 0.4 * R, 2400, BodyKind::mobile);
  w.s.v.col(0) = Vec3(u, vy, 0);
  w.s.v.col(1) = Vec3(-u, vy, 0);
  FieldAccumulator acc;
  acc.setGrid(Grid(1, 1, 0));
  acc.addStep(w);
  w.s.v.col(0) = Vec3(-u, vy, 0), w.s.v.col(1) = Vec3(u, vy, 0);
  acc.addStep(w);
  FieldWindow r;
  acc.result(&r);
  const double m = 2400 * 4.0 / 3.0 * M_PI * std::pow(0.4 * R, 3), V = 2 * R * R * L;
  EXPECT_NEAR(r.mass[0], 2 * m, 1e-15);
  EXPECT_NEAR(r.v[0], 0, 1e-15);
  EXPECT_NEAR(r.v[1], vy, 1e-15);
  EXPECT_NEAR(r.sigma_kinetic[0], 2 * m * u * u / V, 1e-9 * 2 * m * u * u / V); // xx
  EXPECT_NEAR(r.sigma_kinetic[4], 0, 1e-12);                                     // yy: no fluctuation
  EXPECT_NEAR(r.sigma_kinetic[1], 0, 1e-12);
}

TEST(Checkpoint, BytesRoundTripAndTruncationIsAnError) {
  ByteWriter o;
  o.put<double>(0.1);
  o.putVector(std::vector<int>{1, 2, 3});
  o.putString("window");
  std::vector<char> b = o.bytes();
  ByteReader in(b, "test");
  double x;
  std::vector<int> v;
  std::string s;
  EXPECT_EQ(in.get(&x), 0);
  EXPECT_EQ(in.getVector(&v), 0);
  EXPECT_EQ(in.getString(&s), 0);
  EXPECT_EQ(x, 0.1);
  EXPECT_EQ(v, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(s, "window");
  EXPECT_EQ(in.left(), 0u);
  b.resize(b.size() - 2);
  ByteReader cut(b, "test");
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  EXPECT_EQ(cut.get(&x), 0);
  EXPECT_EQ(cut.getVector(&v), 0);
  EXPECT_NE(cut.getString(&s), 0); // 2 bytes short
  PetscPopErrorHandler();
}

TEST(Checkpoint, Fnv1aKnownValues) {
  EXPECT_EQ(Fnv1a64("", 0), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a64("a", 1), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a64("foobar", 6), 0x85944171f73967e8ULL);
}

TEST(Checkpoint, NewestValidSlotAndFallback) {
  const std::string dir = std::filesystem::temp_directory_path() / ("delassus-ckpt-test-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  const std::vector<char> a(1000, 'a'), b(1200, 'b');
  ASSERT_EQ(CheckpointWrite(dir, 4, 40, 0.4, a), 0);
  ASSERT_EQ(CheckpointWrite(dir, 5, 50, 0.5, b), 0);
  std::vector<char> p;
  uint64_t seq;
  PetscInt step;
  ASSERT_EQ(CheckpointReadNewest(dir, &p, &seq, &step), 0);
  EXPECT_EQ(seq, 5u);
  EXPECT_EQ(step, 50);
  EXPECT_EQ(p, b);
  { // flip one payload byte of the newest slot (sequence 5 -> slot 1)
    std::fstream f(CheckpointSlotPath(dir, 1), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('x');
  }
  ASSERT_EQ(CheckpointReadNewest(dir, &p, &seq, &step), 0);
  EXPECT_EQ(seq, 4u);
  EXPECT_EQ(p, a);
  std::filesystem::resize_file(CheckpointSlotPath(dir, 0), 30); // both bad now
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  EXPECT_NE(CheckpointReadNewest(dir, &p, &seq, &step), 0);
  PetscPopErrorHandler();
  std::filesystem::remove_all(dir);
}
