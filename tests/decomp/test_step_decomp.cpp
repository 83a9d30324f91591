// The time step on a decomposed world (Stepper with a Decomposition over PETSC_COMM_WORLD)
// against closed forms and against the one-rank step of the whole world, which every rank also
// runs on its own (PETSC_COMM_SELF). On one rank and under mpiexec -n 2, -n 3.
#include "engine/decomp.hpp"
#include "engine/step.hpp"

#include <gtest/gtest.h>

#include <petscsys.h>

#include <cmath>
#include <map>

using namespace delassus;

namespace {

constexpr double kR = 1e-3, kRho = 2500, kG = 9.81, kDt = 1e-4;

int Size() {
  int s;
  MPI_Comm_size(PETSC_COMM_WORLD, &s);
  return s;
}

double Mass() { return kRho * 4.0 / 3.0 * M_PI * kR * kR * kR; }

World Base(double ly) {
  World w;
  w.par.dt = kDt;
  w.par.gravity = Vec3(0, 0, -kG);
  w.par.alert = 0.1;
  w.par.periodic_y = true;
  w.par.y_lo = 0;
  w.par.y_hi = ly;
  Plane floor;
  floor.name = "floor";
  floor.mu = 0.8;
  w.planes.push_back(floor);
  w.mu_spheres = 0.8;
  return w;
}

struct Options {
  explicit Options(const char *type) {
    PetscCallAbort(PETSC_COMM_WORLD, PetscOptionsSetValue(nullptr, "-fc_type", type));
    PetscCallAbort(PETSC_COMM_WORLD, PetscOptionsSetValue(nullptr, "-fc_rtol", "1e-12"));
    PetscCallAbort(PETSC_COMM_WORLD, PetscOptionsSetValue(nullptr, "-fc_max_it", "100000"));
  }
  ~Options() {
    PetscCallAbort(PETSC_COMM_WORLD, PetscOptionsClearValue(nullptr, "-fc_type"));
    PetscCallAbort(PETSC_COMM_WORLD, PetscOptionsClearValue(nullptr, "-fc_rtol"));
    PetscCallAbort(PETSC_COMM_WORLD, PetscOptionsClearValue(nullptr, "-fc_max_it"));
  }
};

// Every rank's contacts by key (global ids): world impulse and gap, gathered to all ranks.
std::map<uint64_t, std::array<double, 4>> AllContacts(const World &w, MPI_Comm comm) {
  std::vector<double> mine, all;
  for (PetscInt k = 0; k < w.c.size(); k++)
    mine.insert(mine.end(), {(double)w.c.key[k], w.c.r_world(0, k), w.c.r_world(1, k), w.c.r_world(2, k), w.c.gap[k]});
  int n = (int)mine.size(), size;
  MPI_Comm_size(comm, &size);
  std::vector<int> counts(size), displs(size + 1, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int r = 0; r < size; r++) displs[r + 1] = displs[r] + counts[r];
  all.resize(displs[size]);
  MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, comm);
  std::map<uint64_t, std::array<double, 4>> out;
  for (size_t e = 0; e < all.size(); e += 5) {
    EXPECT_EQ(out.count((uint64_t)all[e]), 0u) << "a contact held by two ranks";
    out[(uint64_t)all[e]] = {all[e + 1], all[e + 2], all[e + 3], all[e + 4]};
  }
  return out;
}

// The same world stepped on one rank (serial) and decomposed over all ranks, step by step:
// the records' sums and (when the problem has one solution, unique) every contact's impulse
// agree to the solver's tolerance; check() adds the closed form.
template <class Check>
void StepBoth(World global, PetscInt steps, double tol, bool unique, Check check) {
  World serial = global, w = global;
  serial.numberDofs();
  Decomposition dec;
  ASSERT_EQ(dec.setUp(PETSC_COMM_WORLD, w.par, 2 * kR + w.par.alert * kR), 0);
  ASSERT_EQ(dec.distribute(&w), 0);
  Stepper one(&serial), many(&w, &dec);
  ASSERT_EQ(one.setUp(), 0);
  ASSERT_EQ(many.setUp(), 0);
  for (PetscInt s = 0; s < steps; s++) {
    StepRecord a, b;
    ASSERT_EQ(one.step(&a), 0);
    ASSERT_EQ(many.step(&b), 0);
    ASSERT_TRUE(FCReasonConverged((FCReason)b.fc_reason)) << "step " << s;
    EXPECT_EQ(a.n_contacts, b.n_contacts) << "step " << s;
    if (unique) {
      EXPECT_EQ(a.n_closed, b.n_closed) << "step " << s;
    }
    const double fscale = std::fabs(a.plane_force[2]) + std::fabs(a.piston_force);
    for (size_t d = 0; d < a.plane_force.size(); d++) EXPECT_NEAR(a.plane_force[d], b.plane_force[d], tol * fscale);
    EXPECT_NEAR(a.piston_force, b.piston_force, tol * fscale);
    EXPECT_NEAR(a.piston_z, b.piston_z, tol * kR);
    const auto ca = AllContacts(serial, PETSC_COMM_SELF), cb = AllContacts(w, PETSC_COMM_WORLD);
    ASSERT_EQ(ca.size(), cb.size()) << "step " << s;
    for (const auto &[key, ra] : ca) {
      ASSERT_EQ(cb.count(key), 1u) << "contact " << (key >> 32) << "-" << (key & 0xffffffff) << ", step " << s;
      const auto &rb = cb.at(key);
      for (int d = 0; d < 3 && unique; d++) EXPECT_NEAR(ra[d], rb[d], tol * fscale * kDt) << "step " << s;
      EXPECT_NEAR(ra[3], rb[3], 1e-9 * kR) << "gap, step " << s;
    }
    check(s, b, cb);
  }
}

} // namespace

// A layer of spheres on the floor, touching along x and y across every slab face and the
// periodic boundary, under a piston: after one step the floor carries the grains, the piston's
// weight and its load; the piston carries its weight and load (its term is the low-rank one).
// How the piston's load splits over the grains is statically indeterminate: only sums compare.
TEST(StepDecomposed, PistonLayerForceBalance) {
  const int nx = 3, ny = 6 * Size();
  World w = Base(2 * kR * ny);
  for (int ix = 0; ix < nx; ix++)
    for (int iy = 0; iy < ny; iy++) w.s.add(Vec3(2 * kR * ix, 2 * kR * (iy + 0.5), kR), kR, kRho, BodyKind::mobile);
  w.piston.active = true;
  w.piston.z = 2 * kR;
  w.piston.mass = 0.02;
  w.piston.force = 0.5;
  const double grains = nx * ny * Mass() * kG, lid = w.piston.mass * kG + w.piston.force;
  for (const char *type : {"nsgs", "pjacobi", "apgd"}) {
    Options o(type);
    StepBoth(w, 3, 1e-6, false, [&](PetscInt s, const StepRecord &rec, const auto &) {
      EXPECT_NEAR(rec.plane_force[2], -(grains + lid), 1e-6 * (grains + lid)) << type << " step " << s;
      EXPECT_NEAR(rec.piston_force, lid, 1e-6 * lid) << type << " step " << s;
      EXPECT_LT(rec.kinetic, 1e-12) << type;
    });
  }
}

// Two frictional pyramids (two grains on the floor, apart, and one resting on both), one
// across the periodic boundary and one across the face between slabs 0 and 1: the static
// solution is unique, and by symmetry each floor contact carries 3/2 of a grain's weight.
TEST(StepDecomposed, PyramidsAcrossSlabFaces) {
  const double ly = 12 * kR * std::max(2, Size()), half = 1.1 * kR, h = std::sqrt(4 - 1.1 * 1.1) * kR;
  World w = Base(ly);
  for (const auto &[x, y] : {std::pair{0.0, 0.0}, {8 * kR, ly / std::max(2, Size())}}) {
    w.s.add(Vec3(x, std::fmod(y - half + ly, ly), kR), kR, kRho, BodyKind::mobile);
    w.s.add(Vec3(x, y + half, kR), kR, kRho, BodyKind::mobile);
    w.s.add(Vec3(x, y, kR + h), kR, kRho, BodyKind::mobile);
  }
  const PetscInt floor = w.s.size();
  Options o("nsgs");
  StepBoth(w, 3, 1e-6, true, [&](PetscInt s, const StepRecord &rec, const auto &c) {
    EXPECT_NEAR(rec.plane_force[2], -6 * Mass() * kG, 1e-6 * Mass() * kG);
    for (PetscInt b : {0, 1, 3, 4}) {
      const uint64_t key = (uint64_t)b << 32 | (uint64_t)floor;
      ASSERT_EQ(c.count(key), 1u) << "floor contact of sphere " << b;
      EXPECT_NEAR(c.at(key)[2], 1.5 * Mass() * kG * kDt, 1e-6 * Mass() * kG * kDt) << "sphere " << b << ", step " << s;
    }
  });
}

// A column of two grains sliding along y on a frictionless floor, once round the periodic cell
// across every slab face: every step it keeps its two contacts with the closed-form impulses
// (each carries the weight above it), carried across the migrations as warm starts.
TEST(StepDecomposed, ColumnCrossingSlabFacesKeepsContacts) {
  const double ly = 12 * kR, vy = 0.25 * kR / kDt;
  World w = Base(ly);
  w.planes[0].mu = 0;
  w.s.add(Vec3(0, 0.2 * kR, kR), kR, kRho, BodyKind::mobile);
  w.s.add(Vec3(0, 0.2 * kR, 3 * kR), kR, kRho, BodyKind::mobile);
  for (PetscInt b : {0, 1}) w.s.v.col(b) = Vec3(0, vy, 0);
  const PetscInt steps = (PetscInt)std::ceil(ly / (vy * kDt)) + 4;
  const uint64_t floor_key = (uint64_t)0 << 32 | 2, pair_key = (uint64_t)0 << 32 | 1;
  const double mg = Mass() * kG * kDt;
  Options o("nsgs");
  StepBoth(w, steps, 1e-6, true, [&](PetscInt s, const StepRecord &rec, const auto &c) {
    EXPECT_EQ(rec.n_contacts, 2) << "step " << s;
    ASSERT_EQ(c.count(floor_key), 1u) << "step " << s;
    ASSERT_EQ(c.count(pair_key), 1u) << "step " << s;
    EXPECT_NEAR(c.at(floor_key)[2], 2 * mg, 1e-6 * mg) << "step " << s;
    EXPECT_NEAR(c.at(pair_key)[2], mg, 1e-6 * mg) << "step " << s;
    EXPECT_NEAR(c.at(floor_key)[1], 0, 1e-9 * mg) << "step " << s;
  });
}
