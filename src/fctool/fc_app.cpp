// delassus-fc: load each -fc_file, solve it with the -fc_type solver from r = 0 (or a stored
// guess), report (human line or -fc_json), optionally write the solution and the history.
#include "fctool/fc_app.hpp"

#include "solvers/fc.hpp"
#include "fctool/fc_args.hpp"
#include "fctool/fc_json.hpp"
#include "solvers/fclib/fclib_io.hpp"
#include "app/build_info.hpp"
#include "app/program.hpp"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <vector>

namespace delassus {

namespace {

enum class GuessKind { none, guess, solution };

struct AppOptions {
  std::vector<std::string> files, solutions, histories;
  GuessKind guess = GuessKind::none;
  PetscBool json = PETSC_FALSE, evaluate_only = PETSC_FALSE, list_types = PETSC_FALSE;
};

std::string Stem(const std::string &path) { return std::filesystem::path(path).stem().string(); }

// One output path per input file: a list as long as the files, or one path with "{name}"
// (the file's base name), or a single path for a single file.
PetscErrorCode PerFilePaths(const char *opt, const std::string &value, const std::vector<std::string> &files,
                            std::vector<std::string> *out) {
  PetscFunctionBeginUser;
  out->clear();
  if (value.empty()) PetscFunctionReturn(PETSC_SUCCESS);
  std::vector<std::string> list = SplitList(value);
  if (list.size() == 1 && list[0].find("{name}") != std::string::npos) {
    for (const std::string &f : files) {
      std::string p = list[0];
      for (size_t at; (at = p.find("{name}")) != std::string::npos;) p.replace(at, 6, Stem(f));
      out->push_back(p);
    }
  } else {
    PetscCheck(list.size() == files.size(), PETSC_COMM_WORLD, PETSC_ERR_ARG_SIZ,
               "%s: give one path per -fc_file (%zu files, %zu paths) or one path containing {name}", opt,
               files.size(), list.size());
    *out = list;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode AppOptionsRead(AppOptions *o) {
  static char files[65536], solutions[65536], histories[65536]; // long comma lists of paths
  const char *guesses[] = {"none", "guess", "solution"};
  PetscInt ig = 0;
  PetscFunctionBeginUser;
  files[0] = solutions[0] = histories[0] = 0;
  PetscOptionsBegin(PETSC_COMM_WORLD, "fc_", "delassus-fc: solve FCLIB local problems", "delassus-fc");
  PetscCall(PetscOptionsString("-file", "FCLIB file(s): comma list, or repeat the option", "delassus-fc", files, files,
                               sizeof(files), nullptr));
  PetscCall(PetscOptionsString("-write_solution", "Write problem + /solution {r, u} here (per file: list or {name})",
                               "delassus-fc", solutions, solutions, sizeof(solutions), nullptr));
  PetscCall(PetscOptionsString("-history_file", "Write iteration,residual,seconds CSV here (per file: list or {name})",
                               "delassus-fc", histories, histories, sizeof(histories), nullptr));
  PetscCall(PetscOptionsEList("-guess", "Start from: r = 0, the file's /guesses/1, or its /solution", "delassus-fc",
                              guesses, 3, guesses[0], &ig, nullptr));
  PetscCall(PetscOptionsBool("-json", "Print one JSON object per solve as the last lines", "delassus-fc", o->json,
                             &o->json, nullptr));
  PetscCall(PetscOptionsBool("-evaluate_only", "Do not solve: report the residual of the start r", "delassus-fc",
                             o->evaluate_only, &o->evaluate_only, nullptr));
  PetscCall(PetscOptionsBool("-list_types", "Print the registered solver types and the commit (JSON) and exit", "delassus-fc",
                             o->list_types, &o->list_types, nullptr));
  PetscOptionsEnd();
  o->guess = (GuessKind)ig;
  o->files = SplitList(files);
  PetscBool help;
  PetscCall(PetscOptionsHasHelp(nullptr, &help));
  PetscCheck(!o->files.empty() || o->list_types || help, PETSC_COMM_WORLD, PETSC_ERR_USER_INPUT,
             "no problem given: use -fc_file P.hdf5 [-fc_file Q.hdf5 ...]");
  PetscCheck(!o->evaluate_only || o->guess != GuessKind::none, PETSC_COMM_WORLD, PETSC_ERR_USER_INPUT,
             "-fc_evaluate_only evaluates a stored r: give -fc_guess guess|solution");
  PetscCall(PerFilePaths("-fc_write_solution", solutions, o->files, &o->solutions));
  PetscCall(PerFilePaths("-fc_history_file", histories, o->files, &o->histories));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode WriteHistory(const char *path, const FCResult &res) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0) {
    FILE *f = std::fopen(path, "w");
    PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-fc_history_file: cannot write '%s'", path);
    std::fprintf(f, "iteration,residual,seconds\n");
    for (size_t k = 0; k < res.history.size(); k++)
      std::fprintf(f, "%" PetscInt_FMT ",%.17g,%.9g\n", res.history_iterations[k], (double)res.history[k],
                   (double)res.history_seconds[k]);
    std::fclose(f);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// CPU seconds of this process (rank): on a shared machine the wall time of a solve depends on
// the load, its CPU time much less.
double ProcessCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// Loads, solves (or evaluates) and reports one file; appends its JSON line.
PetscErrorCode SolveOne(const AppOptions &o, size_t k, FCSolver &solver, std::vector<std::string> *json) {
  const std::string &file = o.files[k];
  FCProblem p;
  Vec r, u, r0 = nullptr;
  FCResult res;
  double cpu0, cpu = 0;
  PetscFunctionBeginUser;
  PetscCall(FCProblemLoadFCLIB(PETSC_COMM_WORLD, file.c_str(), &p));
  PetscCall(MatCreateVecs(p.W, &r, &u));
  if (o.guess != GuessKind::none) {
    PetscCall(FCSolutionLoadFCLIB(p, file.c_str(),
                                  o.guess == GuessKind::guess ? FCLIBSolutionKind::guess : FCLIBSolutionKind::solution,
                                  r, nullptr));
    PetscCall(VecDuplicate(r, &r0));
    PetscCall(VecCopy(r, r0));
  }
  if (o.evaluate_only) {
    PetscCall(FCResidual(p, r, u, solver.residualKind(), &res.residual, &res.error));
    res.reason = FCReason::iterating;
  } else {
    PetscCall(solver.setUp(p));
    cpu0 = ProcessCpuSeconds();
    PetscCall(solver.solve(p, r, u, &res));
    cpu = ProcessCpuSeconds() - cpu0;
  }
  PetscReal siconos, e;
  PetscCall(FCResidual(p, r, u, FCResidualKind::siconos, &siconos, &e));
  if (!o.solutions.empty()) PetscCall(FCProblemWriteFCLIB(p, o.solutions[k].c_str(), r, u, r0));
  if (!o.histories.empty()) PetscCall(WriteHistory(o.histories[k].c_str(), res));
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  JsonLine j;
  j.add("file", file).add("name", p.name).add("type", o.evaluate_only ? std::string("evaluate") : solver.type());
  j.add("contacts", (long)p.nc).add("iterations", (long)res.iterations).add("residual", (double)res.residual);
  j.add("residual_siconos", (double)siconos).add("error", (double)e).add("reason", FCReasonName(res.reason));
  j.add("converged", FCReasonConverged(res.reason)).add("seconds", (double)res.seconds).add("cpu_seconds", cpu);
  j.add("ranks", (long)size);
  json->push_back(j.str());
  if (!o.json)
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "delassus-fc: %s (%" PetscInt_FMT " contacts): %s %s after %" PetscInt_FMT
                          " iterations, residual %.3e (siconos %.3e), %.3f s\n",
                          p.name.c_str(), p.nc, o.evaluate_only ? "evaluate" : solver.type().c_str(),
                          FCReasonName(res.reason), res.iterations, (double)res.residual, (double)siconos,
                          (double)res.seconds));
  PetscCall(VecDestroy(&r0));
  PetscCall(VecDestroy(&r));
  PetscCall(VecDestroy(&u));
  PetscCall(FCProblemDestroy(&p));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode RunDelassusFC() {
  AppOptions o;
  PetscFunctionBeginUser;
  PetscCall(FCRegisterAll());
  PetscCall(AppOptionsRead(&o));
  if (o.list_types) {
    std::string list;
    for (const std::string &t : FCRegisteredTypes()) list += (list.empty() ? "" : ", ") + JsonQuote(t);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "{\"types\": [%s], \"commit\": %s, \"build_type\": %s}\n",
                          list.c_str(), JsonQuote(DELASSUS_GIT_COMMIT).c_str(), JsonQuote(DELASSUS_BUILD_TYPE).c_str()));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  std::unique_ptr<FCSolver> solver;
  PetscCall(FCSolverCreateFromOptions(PETSC_COMM_WORLD, "fc_", &solver));
  if (!o.histories.empty()) solver->setRecordHistory(true);
  if (o.guess != GuessKind::none) solver->setWarmStart(true);
  if (o.files.empty()) PetscFunctionReturn(PETSC_SUCCESS); // -help
  PetscCall(CheckOptionsUsed());
  std::vector<std::string> json;
  for (size_t k = 0; k < o.files.size(); k++) PetscCall(SolveOne(o, k, *solver, &json));
  if (o.json)
    for (const std::string &line : json) PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s\n", line.c_str()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
