#include "app/program.hpp"

#include "app/case_file.hpp"
#include "app/option_errors.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

namespace delassus {

PetscErrorCode CheckOptionsUsed() {
  PetscInt n;
  char **names, **values;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(nullptr, &n, &names, &values));
  std::string list;
  for (PetscInt k = 0; k < n; k++) {
    const std::string nm = names[k];
    // Read by PETSc itself at finalize or by the options-file machinery.
    if (nm == "options_left" || nm == "log_view" || nm.rfind("options_file", 0) == 0 || nm == "malloc_dump" ||
        nm == "malloc_debug")
      continue;
    const std::string where = CaseFileWhere(nm);
    list += " -" + nm + (values[k] ? std::string(" ") + values[k] : std::string()) +
            (where.empty() ? std::string() : " (" + where + ")");
  }
  PetscCall(PetscOptionsLeftRestore(nullptr, &n, &names, &values));
  PetscCheck(list.empty(), PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG,
             "unused option(s):%s (misspelled, or not read by -case_type/-fc_type in use; -help lists them)",
             list.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {

// Size of the communicator of the latest error raised in body(): an error raised on a
// communicator of several ranks is raised by all of them; one on PETSC_COMM_SELF perhaps by one.
PetscErrorCode RecordErrorComm(MPI_Comm comm, int, const char *, const char *, PetscErrorCode n, PetscErrorType p,
                               const char *, void *ctx) {
  if (p == PETSC_ERROR_INITIAL) (void)MPI_Comm_size(comm, (PetscMPIInt *)ctx);
  return n;
}

// Whether every rank of comm has failed, waiting at most `seconds`: a rank that failed alone
// must not wait for the others, which may sit in a collective it will never join.
bool AllFailed(MPI_Comm comm, double seconds) {
  MPI_Request req;
  if (MPI_Ibarrier(comm, &req)) return false;
  int done = 0;
  for (const double t0 = MPI_Wtime(); !done && MPI_Wtime() - t0 < seconds;) {
    (void)MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (!done) (void)usleep(1000);
  }
  return done;
}

// Rank 0 prints each distinct message of the ranks once, in rank order.
void PrintOnce(MPI_Comm comm, const char *prog, const std::string &msg) {
  PetscMPIInt rank, size;
  (void)MPI_Comm_rank(comm, &rank);
  (void)MPI_Comm_size(comm, &size);
  const int len = (int)msg.size();
  std::vector<int> lens(size), offs(size + 1, 0);
  (void)MPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, comm);
  for (int r = 0; r < size; r++) offs[r + 1] = offs[r] + lens[r];
  std::string all(rank ? 0 : offs[size], '\0');
  (void)MPI_Gatherv(msg.data(), len, MPI_CHAR, all.data(), lens.data(), offs.data(), MPI_CHAR, 0, comm);
  if (rank) return;
  std::set<std::string> seen;
  for (int r = 0; r < size; r++)
    if (const std::string m = all.substr(offs[r], lens[r]); seen.insert(m).second)
      std::fprintf(stderr, "%s: error: %s\n", prog, m.c_str());
  std::fflush(stderr);
}

PetscErrorCode ReadProgramOptions(PetscBool *traceback) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, "delassus_", "Program frame", "RunProgram");
  PetscCall(PetscOptionsBool("-traceback", "Errors as PETSc tracebacks instead of one line", "RunProgram", *traceback,
                             traceback, nullptr));
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Under mpiexec every rank checks the same case file; rank 0 speaks for them.
bool FirstRank() {
  for (const char *var : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"})
    if (const char *r = std::getenv(var)) return std::atoi(r) == 0;
  return true;
}

} // namespace

int RunProgram(int argc, char **argv, const char *help, PetscErrorCode (*body)()) {
  const char *prog = std::strrchr(argv[0], '/') ? std::strrchr(argv[0], '/') + 1 : argv[0];
  // PETSc's YAML loader says neither where nor why a case file is wrong: check it first.
  for (int k = 1; k + 1 < argc; k++)
    if (!std::strcmp(argv[k], "-options_file_yaml")) {
      CaseFileInfo info;
      if (const std::string e = CaseFileCheck(argv[k + 1], &info); !e.empty()) {
        // mpiexec aborts the job at the first nonzero exit, which can drop rank 0's message
        // still in flight: rank 0 alone speaks and carries the exit status.
        if (!FirstRank()) return 0;
        std::fprintf(stderr, "%s: error: %s\n", prog, e.c_str());
        return 1;
      }
    }
  if (PetscInitialize(&argc, &argv, nullptr, help)) return 1;
  // A communicator of its own, so that the ranks' agreement on a failure can match nothing else.
  MPI_Comm agree;
  if (MPI_Comm_dup(PETSC_COMM_WORLD, &agree)) return 1;
  PetscBool traceback = PETSC_FALSE;
  if (ReadProgramOptions(&traceback)) return 1;
  PetscMPIInt error_comm_size = 1;
  if (!traceback) (void)PetscPushErrorHandler(RecordErrorComm, &error_comm_size);
  const PetscErrorCode ierr = body();
  if (ierr) {
    const char *text = nullptr;
    char *specific = nullptr;
    (void)PetscErrorMessage(ierr, &text, &specific);
    const std::string msg = ExplainOptionError(specific && specific[0] ? specific : (text ? text : "unknown error"));
    // An error all ranks raise ends the job normally, printed once. One raised by a single rank
    // ends it at once with that rank's message (MPI_Abort): the others would wait forever.
    // Ranks raising a collective error arrive within a moment of each other; allow for load.
    if (AllFailed(agree, error_comm_size > 1 ? 30.0 : 5.0)) {
      PrintOnce(agree, prog, msg);
    } else {
      std::fprintf(stderr, "%s: error: %s\n", prog, msg.c_str());
      std::fflush(stderr);
      MPI_Abort(PETSC_COMM_WORLD, 1);
    }
  }
  if (!traceback) (void)PetscPopErrorHandler();
  (void)MPI_Comm_free(&agree);
  (void)PetscFinalize();
  return ierr ? 1 : 0;
}

} // namespace delassus
