// A program on RunProgram's frame that fails in a chosen way, for check_fail_fast.py:
//   fail_fast collective   every rank raises the same error on PETSC_COMM_WORLD
//   fail_fast local R      rank R raises an error on PETSC_COMM_SELF, the others wait in a barrier
//   fail_fast ok           no error
#include "app/program.hpp"

#include <cstdlib>
#include <cstring>
#include <string>

namespace {

std::string mode;
int failing_rank = 0;

PetscErrorCode Body() {
  PetscMPIInt rank, size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  if (mode == "collective") SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "collective failure on %d ranks", size);
  if (mode == "local") {
    PetscCheck(rank != failing_rank, PETSC_COMM_SELF, PETSC_ERR_LIB, "local failure on rank %d", rank);
    PetscCallMPI(MPI_Barrier(PETSC_COMM_WORLD)); // never completes: one rank is missing
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

int main(int argc, char **argv) {
  if (argc < 2) return 2;
  mode = argv[1];
  if (mode == "local" && argc > 2) failing_rank = std::atoi(argv[2]);
  return delassus::RunProgram(argc, argv, "fail_fast: tests of one-line errors under mpiexec\n", Body);
}
