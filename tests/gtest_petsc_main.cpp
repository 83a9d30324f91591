// GoogleTest main with PETSc initialised around the tests.
#include <gtest/gtest.h>
#include <petscsys.h>

#include <cstdlib>
#include <filesystem>
#include <string>

int main(int argc, char **argv) {
  // Open MPI refuses root without these (CI runs as root); keep any value already set.
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  // CTest runs each discovered test as its own MPI singleton, in parallel; Open MPI 4 shares one
  // session directory among singletons and a finishing one removes it under another's MPI_Init
  // (open-mpi/ompi#8510). A private base per process avoids that (not under mpiexec, whose
  // ranks must share theirs).
  std::string tmp;
  if (!getenv("OMPI_MCA_orte_tmpdir_base") && !getenv("OMPI_COMM_WORLD_SIZE")) {
    char templ[] = "/tmp/delassus-gtest-XXXXXX";
    if (mkdtemp(templ)) {
      tmp = templ;
      setenv("OMPI_MCA_orte_tmpdir_base", templ, 1);
    }
  }
  ::testing::InitGoogleTest(&argc, argv);
  if (PetscInitialize(&argc, &argv, nullptr, nullptr)) return 1;
  const int rc = RUN_ALL_TESTS();
  if (PetscFinalize()) return 1;
  if (!tmp.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(tmp, ec);
  }
  return rc;
}
