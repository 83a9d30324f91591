#include "engine/sf_send.hpp"

namespace delassus {

// One root per rank, a leaf per record pointing at its destination's root: the root's degree
// is the number of records it receives, and PetscSFGather puts them side by side.
PetscErrorCode SendRecords(MPI_Comm comm, PetscInt width, const std::vector<double> &send,
                           const std::vector<PetscMPIInt> &dest, std::vector<double> *recv) {
  PetscSF sf;
  MPI_Datatype unit;
  const PetscInt *degree;
  const PetscInt n = (PetscInt)dest.size();
  PetscFunctionBeginUser;
  PetscCheck((PetscInt)send.size() == n * width, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "SendRecords: %zu doubles for %" PetscInt_FMT " records of %" PetscInt_FMT, send.size(), n, width);
  std::vector<PetscSFNode> remote(n);
  for (PetscInt k = 0; k < n; k++) remote[k] = {dest[k], 0};
  PetscCall(PetscSFCreate(comm, &sf));
  PetscCall(PetscSFSetGraph(sf, 1, n, nullptr, PETSC_COPY_VALUES, remote.data(), PETSC_COPY_VALUES));
  PetscCall(PetscSFSetUp(sf));
  PetscCall(PetscSFComputeDegreeBegin(sf, &degree));
  PetscCall(PetscSFComputeDegreeEnd(sf, &degree));
  recv->assign((size_t)degree[0] * width, 0.0);
  PetscCallMPI(MPI_Type_contiguous((PetscMPIInt)width, MPI_DOUBLE, &unit));
  PetscCallMPI(MPI_Type_commit(&unit));
  PetscCall(PetscSFGatherBegin(sf, unit, send.data(), recv->data()));
  PetscCall(PetscSFGatherEnd(sf, unit, send.data(), recv->data()));
  PetscCallMPI(MPI_Type_free(&unit));
  PetscCall(PetscSFDestroy(&sf));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
