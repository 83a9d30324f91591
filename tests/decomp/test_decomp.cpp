// Decomposition over the ranks of PETSC_COMM_WORLD, checked against every rank's replicated
// copy of the whole world: who owns what, which ghosts each rank holds, what they carry.
#include "engine/decomp.hpp"
#include "engine/detect.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

using namespace delassus;

namespace {

constexpr double kRmax = 1e-3, kRmin = 0.5e-3, kAlert = 0.1, kL = 12e-3;
constexpr double kReach = 2 * kRmax + kAlert * kRmin;

int Rank() {
  int r;
  MPI_Comm_rank(PETSC_COMM_WORLD, &r);
  return r;
}
int Size() {
  int s;
  MPI_Comm_size(PETSC_COMM_WORLD, &s);
  return s;
}

WorldParams Params() {
  WorldParams p;
  p.periodic_y = true;
  p.y_lo = 0;
  p.y_hi = kL;
  p.alert = kAlert;
  return p;
}

double Wrap(double y) { return y - kL * std::floor(y / kL); }

// The same random world on every rank (same seed): a third of the spheres driven.
World RandomWorld(PetscInt n, unsigned seed) {
  World w;
  w.par = Params();
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (PetscInt k = 0; k < n; k++) {
    const PetscInt b = w.s.add(Vec3(10e-3 * u(gen), kL * u(gen), 10e-3 * u(gen)), kRmin + (kRmax - kRmin) * u(gen),
                               2500, k % 3 == 2 ? BodyKind::driven : BodyKind::mobile);
    w.s.v.col(b) = Vec3(u(gen), u(gen), u(gen));
    w.s.w.col(b) = Vec3(u(gen), u(gen), u(gen));
    if (w.s.kind[b] == BodyKind::driven) w.s.v_drive.col(b) = Vec3(0.1, 0, 0);
  }
  return w;
}

// Slab r of P is [r L/P, (r+1) L/P); the distance of y to it over the periodic images.
int BruteSlab(double y) { return std::min(Size() - 1, (int)std::floor(Wrap(y) / kL * Size())); }
double BruteDistance(double y, int r) {
  const double a = kL * r / Size(), b = kL * (r + 1) / Size();
  double d = INFINITY;
  for (int k = -1; k <= 1; k++) {
    const double yy = y + k * kL;
    d = std::min(d, yy < a ? a - yy : yy > b ? yy - b : 0.0);
  }
  return d;
}

// Every local sphere carries the state of its global id; owned = this slab's, ascending; ghosts
// = the others within reach, ascending; each sphere owned by exactly one rank.
void ExpectMatches(const Decomposition &dec, const World &w, const World &global, bool some_ghosts = false) {
  const PetscInt N = global.s.size();
  std::set<PetscInt> own, ghosts, want_own, want_ghosts;
  for (PetscInt g = 0; g < N; g++) {
    const int r = BruteSlab(global.s.x(1, g));
    if (r == Rank()) want_own.insert(g);
    else if (BruteDistance(global.s.x(1, g), Rank()) < kReach) want_ghosts.insert(g);
  }
  EXPECT_EQ(w.s.size(), (PetscInt)(want_own.size() + want_ghosts.size()));
  EXPECT_EQ(dec.owned(), (PetscInt)want_own.size());
  std::vector<PetscInt> count(N, 0), total(N, 0);
  for (PetscInt b = 0; b < w.s.size(); b++) {
    const PetscInt g = dec.globalId(b);
    if (b > 0 && b != dec.owned()) {
      EXPECT_LT(dec.globalId(b - 1), g) << "local order by global id";
    }
    (b < dec.owned() ? own : ghosts).insert(g);
    if (b < dec.owned()) count[g]++;
    EXPECT_EQ(w.s.x.col(b), global.s.x.col(g)) << "sphere " << g;
    EXPECT_EQ(w.s.v.col(b), global.s.v.col(g)) << "sphere " << g;
    EXPECT_EQ(w.s.w.col(b), global.s.w.col(g)) << "sphere " << g;
    EXPECT_EQ(w.s.v_drive.col(b), global.s.v_drive.col(g)) << "sphere " << g;
    EXPECT_EQ(w.s.radius(b), global.s.radius(g));
    EXPECT_EQ(w.s.invm(b), global.s.invm(g));
    EXPECT_EQ(w.s.invI(b), global.s.invI(g));
    EXPECT_EQ(w.s.kind[b], global.s.kind[g]);
    EXPECT_EQ(dec.localBody(w, g), b);
  }
  EXPECT_TRUE(!some_ghosts || Size() == 1 || !want_ghosts.empty()) << "a test without ghosts";
  EXPECT_EQ(own, want_own);
  EXPECT_EQ(ghosts, want_ghosts);
  MPI_Allreduce(count.data(), total.data(), (int)N, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  for (PetscInt g = 0; g < N; g++) EXPECT_EQ(total[g], 1) << "owners of sphere " << g;
}

} // namespace

TEST(Decomposition, OwnersAndGhostsEqualBruteForceThroughMigrations) {
  World global = RandomWorld(300, 7), w = global;
  Decomposition dec;
  ASSERT_EQ(dec.setUp(PETSC_COMM_WORLD, w.par, kReach), 0);
  ASSERT_EQ(dec.distribute(&w), 0);
  ExpectMatches(dec, w, global, true);
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int round = 0; round < 6; round++) {
    // Moves of up to half the cell in y (across faces and the periodic boundary), new velocities.
    for (PetscInt g = 0; g < global.s.size(); g++) {
      global.s.x(1, g) = Wrap(global.s.x(1, g) + 0.5 * kL * u(gen));
      global.s.x(0, g) += 1e-4 * u(gen);
      global.s.v.col(g) = Vec3(u(gen), u(gen), u(gen));
    }
    for (PetscInt b = 0; b < dec.owned(); b++) {
      w.s.x.col(b) = global.s.x.col(dec.globalId(b));
      w.s.v.col(b) = global.s.v.col(dec.globalId(b));
    }
    ASSERT_EQ(dec.migrate(&w), 0);
    ExpectMatches(dec, w, global, true);
    // The owners change x, v, w in place; their ghosts follow.
    for (PetscInt g = 0; g < global.s.size(); g++) {
      global.s.x(2, g) += 1e-5 * (round + 1);
      global.s.v.col(g) *= -0.5;
      global.s.w.col(g) = Vec3(g, round, -g);
    }
    for (PetscInt b = 0; b < dec.owned(); b++) {
      const PetscInt g = dec.globalId(b);
      w.s.x.col(b) = global.s.x.col(g);
      w.s.v.col(b) = global.s.v.col(g);
      w.s.w.col(b) = global.s.w.col(g);
    }
    ASSERT_EQ(dec.refreshGhosts(&w), 0);
    ExpectMatches(dec, w, global);
  }
}

// Contributions held in ghost columns arrive at their owners, summed over every rank holding a
// copy (the owner's own included); the ghost columns are left zero.
TEST(Decomposition, GhostContributionsSumAtOwners) {
  World global = RandomWorld(300, 9), w = global;
  Decomposition dec;
  ASSERT_EQ(dec.setUp(PETSC_COMM_WORLD, w.par, kReach), 0);
  ASSERT_EQ(dec.distribute(&w), 0);
  Points p(3, w.s.size());
  for (PetscInt b = 0; b < w.s.size(); b++) p.col(b) = Vec3((double)dec.globalId(b), 1, Rank() + 1);
  ASSERT_EQ(dec.addGhostsToOwners(&p), 0);
  for (PetscInt b = 0; b < w.s.size(); b++) {
    const PetscInt g = dec.globalId(b);
    if (b >= dec.owned()) {
      EXPECT_EQ(p.col(b), Vec3::Zero().eval()) << "ghost of sphere " << g;
      continue;
    }
    double copies = 0, ranks = 0; // the holders of sphere g: its owner and the ranks within reach
    for (int r = 0; r < Size(); r++)
      if (r == BruteSlab(global.s.x(1, g)) || BruteDistance(global.s.x(1, g), r) < kReach) copies++, ranks += r + 1;
    EXPECT_EQ(p.col(b), Vec3(g * copies, copies, ranks)) << "sphere " << g;
  }
}

// A cluster (spheres 0, 1, 2 touching in a row along y, sphere 0 on a plane) carried once round
// the periodic cell: after every step its contacts sit once, on the rank owning their lower
// sphere, on the right columns, with their frame, gap and impulse.
TEST(Decomposition, CrossingSpheresKeepContactsAndImpulses) {
  World global;
  global.par = Params();
  const double y0 = kL - 1.2e-3; // sphere 0 starts just below the periodic boundary
  for (int k = 0; k < 3; k++) global.s.add(Vec3(2e-3, Wrap(y0 + 2e-3 * k), 1e-3), kRmax, 2500, BodyKind::mobile);
  global.s.add(Vec3(8e-3, 5e-3, 5e-3), kRmax, 2500, BodyKind::driven); // far away, no contact
  Plane floor;
  floor.name = "floor";
  global.planes.push_back(floor);
  const PetscInt N = global.s.size(), plane = global.planeId(0);
  struct Want {
    PetscInt i, j;
    Vec3 r;
  };
  const std::vector<Want> want = {{plane, 0, Vec3(0.1, 0.2, 3.0)}, {0, 1, Vec3(-1.5, 0.25, 0.5)},
                                  {1, 2, Vec3(2.5, -0.75, 0.125)}};
  for (const Want &c : want) {
    global.c.push(c.i, c.j, Vec3::UnitY(), 1e-6 * (c.j + 1), 0.3);
    global.c.r_world.col(global.c.size() - 1) = c.r;
  }
  const Contacts ref = global.c;
  World w = global;
  Decomposition dec;
  ASSERT_EQ(dec.setUp(PETSC_COMM_WORLD, w.par, kReach), 0);
  ASSERT_EQ(dec.distribute(&w), 0);
  const int steps = 24;
  std::vector<int> owned0(Size(), 0), visited(Size(), 0); // ranks that owned sphere 0
  for (int step = 0; step <= steps; step++) {
    ExpectMatches(dec, w, global);
    if (dec.localBody(w, 0) >= 0 && dec.localBody(w, 0) < dec.owned()) owned0[Rank()] = 1;
    PetscInt mine = 0, all = 0;
    for (PetscInt k = 0; k < w.c.size(); k++) {
      const PetscInt gi = dec.globalBody(w, w.c.i[k]), gj = dec.globalBody(w, w.c.j[k]);
      const uint64_t key = (uint64_t)std::min(gi, gj) << 32 | (uint64_t)std::max(gi, gj);
      EXPECT_EQ(w.c.key[k], key);
      if (k > 0) {
        EXPECT_LT(w.c.key[k - 1], key) << "contacts in ascending key order";
      }
      EXPECT_LT(dec.localBody(w, std::min(gi, gj)), dec.owned()) << "owned by the lower sphere's rank";
      PetscInt m = 0;
      while (m < ref.size() && !(ref.i[m] == gi && ref.j[m] == gj)) m++;
      if (m == ref.size()) { // no ASSERT before a collective: the other ranks would wait for this one
        ADD_FAILURE() << "unknown contact " << gi << "-" << gj << " at step " << step;
        continue;
      }
      EXPECT_EQ(w.c.r_world.col(k), ref.r_world.col(m)) << "impulse of " << gi << "-" << gj << " at step " << step;
      EXPECT_EQ(w.c.n.col(k), ref.n.col(m));
      EXPECT_EQ(w.c.t1.col(k), ref.t1.col(m));
      EXPECT_EQ(w.c.gap[k], ref.gap[m]);
      EXPECT_EQ(w.c.mu[k], ref.mu[m]);
      mine++;
    }
    MPI_Allreduce(&mine, &all, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
    EXPECT_EQ(all, ref.size()) << "contacts over all ranks at step " << step;
    // The cluster moves one step along y (once round the cell in `steps` steps).
    for (PetscInt g = 0; g < 3; g++) global.s.x(1, g) = Wrap(global.s.x(1, g) + kL / steps);
    for (PetscInt b = 0; b < dec.owned(); b++) w.s.x.col(b) = global.s.x.col(dec.globalId(b));
    ASSERT_EQ(dec.migrate(&w), 0);
  }
  EXPECT_EQ(N, dec.total());
  MPI_Allreduce(owned0.data(), visited.data(), Size(), MPI_INT, MPI_SUM, PETSC_COMM_WORLD);
  for (int r = 0; r < Size(); r++) EXPECT_EQ(visited[r], 1) << "sphere 0 never owned by rank " << r;
}

namespace {

Vec3 ImpulseOf(uint64_t key) { return Vec3((double)(key % 97), (double)(key % 13) - 6, 1.0 + (double)(key >> 32)); }

// Every rank's contacts are those of the one-rank detection of the whole world whose lower
// sphere it owns (same bodies, orientation, frame to rounding, impulse exactly), and together
// the ranks hold each contact once.
void ExpectContactsOfOneRank(const Decomposition &dec, const World &w, const Contacts &ref, const char *when) {
  PetscInt mine = 0, all = 0;
  for (PetscInt k = 0; k < w.c.size(); k++) {
    const PetscInt gi = dec.globalBody(w, w.c.i[k]), gj = dec.globalBody(w, w.c.j[k]);
    const uint64_t key = (uint64_t)std::min(gi, gj) << 32 | (uint64_t)std::max(gi, gj);
    EXPECT_EQ(w.c.key[k], key) << when;
    if (k > 0) {
      EXPECT_LT(w.c.key[k - 1], key) << when << ": contacts in ascending key order";
    }
    EXPECT_LT(dec.localBody(w, std::min(gi, gj)), dec.owned()) << when << ": kept by the lower sphere's owner";
    const auto it = std::lower_bound(ref.key.begin(), ref.key.end(), key);
    if (it == ref.key.end() || *it != key) {
      ADD_FAILURE() << when << ": contact " << gi << "-" << gj << " not found on one rank";
      continue;
    }
    const PetscInt m = (PetscInt)(it - ref.key.begin());
    EXPECT_EQ(ref.i[m], gi) << when;
    EXPECT_EQ(ref.j[m], gj) << when;
    EXPECT_LT((w.c.n.col(k) - ref.n.col(m)).norm(), 1e-14) << when;
    EXPECT_LT((w.c.t1.col(k) - ref.t1.col(m)).norm(), 1e-14) << when;
    EXPECT_NEAR(w.c.gap[k], ref.gap[m], 1e-18) << when;
    EXPECT_EQ(w.c.mu[k], ref.mu[m]) << when;
    EXPECT_EQ(w.c.r_world.col(k), ref.r_world.col(m)) << when << ": impulse of " << gi << "-" << gj;
    mine++;
  }
  MPI_Allreduce(&mine, &all, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_EQ(all, ref.size()) << when << ": contacts over all ranks";
}

} // namespace

// A dense random world with a floor and the piston: detection on the decomposed world against
// the one-rank detection of the whole one, then again after moves across the slab faces and the
// periodic boundary, with last step's impulses carried over by both.
TEST(Decomposition, DetectionEqualsOneRankAndKeepsWarmStart) {
  World global = RandomWorld(400, 3);
  Plane floor;
  floor.name = "floor";
  floor.mu = 0.4;
  global.planes.push_back(floor);
  global.piston.active = true;
  global.piston.z = 9.5e-3;
  global.mu_spheres = 0.2;
  global.numberDofs();
  World w = global;
  Decomposition dec;
  ASSERT_EQ(dec.setUp(PETSC_COMM_WORLD, w.par, kReach), 0);
  ASSERT_EQ(dec.distribute(&w), 0);
  ASSERT_EQ(DetectContacts(&global), 0);
  ASSERT_EQ(DetectContacts(&w, &dec), 0);
  ASSERT_GT(global.c.size(), 500);
  ExpectContactsOfOneRank(dec, w, global.c, "first detection");
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int round = 0; round < 3; round++) {
    for (PetscInt k = 0; k < global.c.size(); k++) global.c.r_world.col(k) = ImpulseOf(global.c.key[k]) * (round + 1);
    for (PetscInt k = 0; k < w.c.size(); k++) w.c.r_world.col(k) = ImpulseOf(w.c.key[k]) * (round + 1);
    for (PetscInt g = 0; g < global.s.size(); g++) {
      global.s.x(1, g) = Wrap(global.s.x(1, g) + 0.5e-3 * u(gen));
      global.s.x(2, g) += 0.1e-3 * u(gen);
    }
    for (PetscInt b = 0; b < dec.owned(); b++) w.s.x.col(b) = global.s.x.col(dec.globalId(b));
    ASSERT_EQ(dec.migrate(&w), 0);
    ASSERT_EQ(DetectContacts(&global), 0);
    ASSERT_EQ(DetectContacts(&w, &dec), 0);
    ExpectContactsOfOneRank(dec, w, global.c, ("after move " + std::to_string(round)).c_str());
  }
}
