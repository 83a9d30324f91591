// GoogleTest main with PETSc initialised around the tests.
#include <gtest/gtest.h>
#include <petscsys.h>

#include <cstdlib>

int main(int argc, char **argv) {
  // Open MPI refuses root without these (CI runs as root); keep any value already set.
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  ::testing::InitGoogleTest(&argc, argv);
  if (PetscInitialize(&argc, &argv, nullptr, nullptr)) return 1;
  const int rc = RUN_ALL_TESTS();
  if (PetscFinalize()) return 1;
  return rc;
}
