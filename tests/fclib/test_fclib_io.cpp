// FCLIB round trip: load a shared problem, write it with a solution and a guess, read all back,
// and require W, q, mu, r, u and the guess identical (exactly: the file stores doubles). Runs
// on PETSC_COMM_WORLD, so under mpiexec -n 2 (CMakeLists.txt) the load distributes W by
// contact rows and the write gathers it to rank 0.
#include "solvers/fclib/fclib_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

using namespace delassus;

namespace {

std::string SharedProblem(const char *name) {
  const char *dir = std::getenv("DELASSUS_FCLIB_DIR");
  return std::string(dir ? dir : DELASSUS_FCLIB_DIR_DEFAULT) + "/" + name + ".hdf5";
}

// Deterministic non-trivial values (different per entry and per seed).
PetscErrorCode FillPattern(Vec v, double seed) {
  PetscInt lo, hi;
  PetscScalar *a;
  PetscFunctionBeginUser;
  PetscCall(VecGetOwnershipRange(v, &lo, &hi));
  PetscCall(VecGetArray(v, &a));
  for (PetscInt i = lo; i < hi; i++) a[i - lo] = std::sin(seed * (i + 1)) * (1 + i % 7);
  PetscCall(VecRestoreArray(v, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

struct RoundTrip {
  PetscBool W = PETSC_FALSE, q = PETSC_FALSE, mu = PETSC_FALSE, r = PETSC_FALSE, u = PETSC_FALSE,
            guess = PETSC_FALSE, guess_u = PETSC_FALSE;
  PetscInt nc = -1, nc_back = -1, local_rows = -1;
  std::string name;
};

PetscErrorCode RunRoundTrip(const char *problem, RoundTrip *out) {
  MPI_Comm comm = PETSC_COMM_WORLD;
  PetscMPIInt size;
  FCProblem a, b;
  Vec r, u, g, r2, u2, g2, gu2, gu;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(FCProblemLoadFCLIB(comm, SharedProblem(problem).c_str(), &a));
  out->nc = a.nc;
  out->name = a.name;
  PetscCall(MatGetLocalSize(a.W, &out->local_rows, nullptr));
  PetscCall(MatCreateVecs(a.W, &r, &u));
  PetscCall(VecDuplicate(r, &g));
  PetscCall(FillPattern(r, 0.37));
  PetscCall(FillPattern(g, 1.91));
  PetscCall(MatMultAdd(a.W, r, a.q, u));
  const std::string path = std::string("fclib_roundtrip_") + problem + "_np" + std::to_string(size) + ".hdf5";
  PetscCall(FCProblemWriteFCLIB(a, path.c_str(), r, u, g));

  PetscCall(FCProblemLoadFCLIB(comm, path.c_str(), &b));
  out->nc_back = b.nc;
  PetscCall(MatEqual(a.W, b.W, &out->W));
  PetscCall(VecEqual(a.q, b.q, &out->q));
  PetscCall(VecEqual(a.mu, b.mu, &out->mu));
  PetscCall(VecDuplicate(r, &r2));
  PetscCall(VecDuplicate(r, &u2));
  PetscCall(VecDuplicate(r, &g2));
  PetscCall(VecDuplicate(r, &gu2));
  PetscCall(VecDuplicate(r, &gu));
  PetscCall(FCSolutionLoadFCLIB(b, path.c_str(), FCLIBSolutionKind::solution, r2, u2));
  PetscCall(FCSolutionLoadFCLIB(b, path.c_str(), FCLIBSolutionKind::guess, g2, gu2));
  PetscCall(VecEqual(r, r2, &out->r));
  PetscCall(VecEqual(u, u2, &out->u));
  PetscCall(VecEqual(g, g2, &out->guess));
  PetscCall(MatMultAdd(a.W, g, a.q, gu)); // the guess is stored with its u = W g + q
  PetscCall(VecEqual(gu, gu2, &out->guess_u));
  for (Vec *v : {&r, &u, &g, &r2, &u2, &g2, &gu2, &gu}) PetscCall(VecDestroy(v));
  PetscCall(FCProblemDestroy(&a));
  PetscCall(FCProblemDestroy(&b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

void ExpectRoundTrip(const char *problem, PetscInt contacts) {
  RoundTrip t;
  ASSERT_EQ(RunRoundTrip(problem, &t), PETSC_SUCCESS);
  PetscMPIInt size;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  EXPECT_EQ(t.nc, contacts);
  EXPECT_EQ(t.nc_back, contacts);
  EXPECT_EQ(t.name, problem);
  if (size > 1) {
    EXPECT_LT(t.local_rows, 3 * contacts) << "W is not distributed";
  }
  EXPECT_TRUE(t.W) << "W differs after the round trip";
  EXPECT_TRUE(t.q);
  EXPECT_TRUE(t.mu);
  EXPECT_TRUE(t.r);
  EXPECT_TRUE(t.u);
  EXPECT_TRUE(t.guess);
  EXPECT_TRUE(t.guess_u);
}

} // namespace

// General 3x3 blocks, the largest file.
TEST(FCLIB, RoundTripKaplasTower) { ExpectRoundTrip("KaplasTower-i1061-4", 570); }
// Sphere blocks diag(a, b, b).
TEST(FCLIB, RoundTripGranularFCC) { ExpectRoundTrip("GranularFCC-6x6x6-s1", 463); }
// Few contacts: under 2 ranks one rank may own 2 contacts, the other 3.
TEST(FCLIB, RoundTripRover9770) { ExpectRoundTrip("Rover9770", 5); }

TEST(FCLIB, MissingFileIsAnError) {
  FCProblem p;
  (void)PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  const PetscErrorCode ierr = FCProblemLoadFCLIB(PETSC_COMM_WORLD, "no/such/file.hdf5", &p);
  (void)PetscPopErrorHandler();
  EXPECT_EQ(ierr, PETSC_ERR_FILE_READ);
  EXPECT_EQ(p.W, nullptr);
}
