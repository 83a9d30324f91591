// bench_fc: the measurements behind tools/bench-fc (a benchmark, not a test).
//
//   bench_fc -mode sweep -file F.hdf5 [-local analytic|hybrid] [-k1 20] [-k2 220] [-reps 15]
//     one nsgs sweep against one MatMult with W, alternating, repeated: a sweep's time is
//     (T(k2 sweeps) − T(k1 sweeps)) / (k2 − k1), which cancels the solver's setup and its final
//     residual; prints the median ratio over the repetitions as JSON.
//   bench_fc -mode solve -file F.hdf5 [-min_seconds 0.3] -fc_type T -fc_rtol ... (any
//     solver options under -fc_): the median wall time of a whole solve from r = 0, as JSON.
//   bench_fc -mode types: the registered solver types, one per line.
//   bench_fc -mode count -file F.hdf5 [-local ...] [-k1 ...] [-k2 ...]
//     under valgrind --tool=callgrind --instr-atstart=no: dumps the instruction counts of k1 and
//     k2 sweeps and of k1 and k2 MatMults (dumps 1..4, in that order).
#include "solvers/fc.hpp"
#include "solvers/fclib/fclib_io.hpp"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_ZERO_STATS
#define CALLGRIND_DUMP_STATS_AT(x)
#endif

#include <algorithm>
#include <string>
#include <vector>

using namespace delassus;

namespace {

PetscReal Median(std::vector<PetscReal> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// An nsgs that runs exactly k sweeps (no convergence test before the last one).
PetscErrorCode MakeSweeper(MPI_Comm comm, const char *local, std::unique_ptr<FCSolver> *s) {
  PetscFunctionBeginUser;
  PetscCall(FCSolverCreate(comm, "nsgs", s));
  PetscCall(PetscOptionsSetValue(nullptr, "-bench_nsgs_local", local));
  PetscCall(PetscOptionsSetValue(nullptr, "-bench_nsgs_check_every", "1000000000"));
  PetscCall(PetscOptionsSetValue(nullptr, "-bench_on_failure", "continue"));
  PetscCall(PetscOptionsSetValue(nullptr, "-bench_warm_start", "0"));
  PetscCall((*s)->setFromOptions("bench_"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TimeSweeps(FCSolver &s, const FCProblem &p, Vec r, Vec u, PetscInt k, PetscReal *t) {
  FCResult res;
  PetscFunctionBeginUser;
  s.setTolerances(0, 0, k);
  const PetscReal t0 = MPI_Wtime();
  PetscCall(s.solve(p, r, u, &res));
  *t = MPI_Wtime() - t0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TimeMatMults(const FCProblem &p, Vec x, Vec y, PetscInt k, PetscReal *t) {
  PetscFunctionBeginUser;
  const PetscReal t0 = MPI_Wtime();
  for (PetscInt i = 0; i < k; i++) PetscCall(MatMult(p.W, x, y));
  *t = MPI_Wtime() - t0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ModeSweep(const FCProblem &p, const char *local, PetscInt k1, PetscInt k2,
                         PetscInt reps, bool count) {
  std::unique_ptr<FCSolver> s;
  Vec r, u, y;
  PetscFunctionBeginUser;
  PetscCall(MakeSweeper(PetscObjectComm((PetscObject)p.W), local, &s));
  PetscCall(MatCreateVecs(p.W, &r, &u));
  PetscCall(VecDuplicate(u, &y));
  PetscReal t;
  PetscCall(TimeSweeps(*s, p, r, u, k2, &t)); // warm-up; r is now a representative iterate
  if (count) {
    CALLGRIND_START_INSTRUMENTATION;
    for (PetscInt k : {k1, k2}) {
      CALLGRIND_ZERO_STATS;
      PetscCall(TimeSweeps(*s, p, r, u, k, &t));
      CALLGRIND_DUMP_STATS_AT("sweeps");
    }
    for (PetscInt k : {k1, k2}) {
      CALLGRIND_ZERO_STATS;
      PetscCall(TimeMatMults(p, r, y, k, &t));
      CALLGRIND_DUMP_STATS_AT("matmults");
    }
  } else {
    std::vector<PetscReal> sweep, mult, ratio;
    for (PetscInt i = 0; i < reps; i++) {
      PetscReal s1, s2, m;
      PetscCall(TimeSweeps(*s, p, r, u, k1, &s1));
      PetscCall(TimeMatMults(p, r, y, k2 - k1, &m));
      PetscCall(TimeSweeps(*s, p, r, u, k2, &s2));
      sweep.push_back((s2 - s1) / (k2 - k1));
      mult.push_back(m / (k2 - k1));
      ratio.push_back(sweep.back() / mult.back());
    }
    MatInfo info;
    PetscCall(MatGetInfo(p.W, MAT_GLOBAL_SUM, &info));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "{\"file\": \"%s\", \"local\": \"%s\", \"contacts\": %" PetscInt_FMT
                          ", \"blocks\": %.0f, \"sweep_us\": %.3f, \"matmult_us\": %.3f, "
                          "\"ratio\": %.3f, \"ratio_min\": %.3f, \"ratio_max\": %.3f, \"repetitions\": %" PetscInt_FMT "}\n",
                          p.name.c_str(), local, p.nc, info.nz_used / 9, 1e6 * Median(sweep),
                          1e6 * Median(mult), Median(ratio),
                          *std::min_element(ratio.begin(), ratio.end()),
                          *std::max_element(ratio.begin(), ratio.end()), reps));
  }
  PetscCall(VecDestroy(&r));
  PetscCall(VecDestroy(&u));
  PetscCall(VecDestroy(&y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ModeSolve(const FCProblem &p, PetscReal min_seconds) {
  std::unique_ptr<FCSolver> s;
  Vec r, u;
  FCResult res;
  std::vector<PetscReal> times;
  PetscFunctionBeginUser;
  PetscCall(FCSolverCreateFromOptions(PETSC_COMM_WORLD, "fc_", &s));
  s->setWarmStart(false);
  s->setOnFailure(FCOnFailure::cont);
  PetscCall(MatCreateVecs(p.W, &r, &u));
  const PetscReal t_all = MPI_Wtime();
  do {
    const PetscReal t0 = MPI_Wtime();
    PetscCall(s->solve(p, r, u, &res));
    times.push_back(MPI_Wtime() - t0);
  } while (MPI_Wtime() - t_all < min_seconds && times.size() < 10000);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "{\"file\": \"%s\", \"type\": \"%s\", \"contacts\": %" PetscInt_FMT
                        ", \"iterations\": %" PetscInt_FMT ", \"residual\": %.6e, \"reason\": \"%s\", "
                        "\"converged\": %s, \"seconds\": %.6e, \"repetitions\": %zu}\n",
                        p.name.c_str(), s->type().c_str(), p.nc, res.iterations,
                        (double)res.residual, FCReasonName(res.reason),
                        FCReasonConverged(res.reason) ? "true" : "false", Median(times),
                        times.size()));
  PetscCall(VecDestroy(&r));
  PetscCall(VecDestroy(&u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

int main(int argc, char **argv) {
  char file[PETSC_MAX_PATH_LEN] = "", mode[32] = "sweep", local[32] = "analytic";
  PetscInt k1 = 20, k2 = 220, reps = 15;
  PetscReal min_seconds = 0.3;
  FCProblem p;
  PetscFunctionBeginUser;
  PetscCall(PetscInitialize(&argc, &argv, nullptr,
                            "bench_fc -mode sweep|solve|count -file F.hdf5 (see bench_fc.cpp)"));
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-file", file, sizeof(file), nullptr));
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-mode", mode, sizeof(mode), nullptr));
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-local", local, sizeof(local), nullptr));
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-k1", &k1, nullptr));
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-k2", &k2, nullptr));
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-reps", &reps, nullptr));
  PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-min_seconds", &min_seconds, nullptr));
  if (std::string(mode) == "types") {
    PetscCall(FCRegisterAll());
    for (const std::string &t : FCRegisteredTypes()) PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s\n", t.c_str()));
    PetscCall(PetscFinalize());
    return 0;
  }
  PetscCheck(file[0], PETSC_COMM_WORLD, PETSC_ERR_USER_INPUT, "bench_fc: give -file F.hdf5");
  PetscCheck(k2 > k1 && k1 > 0 && reps > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "bench_fc: need 0 < -k1 < -k2 and -reps > 0");
  PetscCall(FCProblemLoadFCLIB(PETSC_COMM_WORLD, file, &p));
  const std::string m = mode;
  if (m == "sweep" || m == "count") PetscCall(ModeSweep(p, local, k1, k2, reps, m == "count"));
  else if (m == "solve") PetscCall(ModeSolve(p, min_seconds));
  else SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_UNKNOWN_TYPE, "bench_fc: unknown -mode %s", mode);
  PetscCall(FCProblemDestroy(&p));
  PetscCall(PetscFinalize());
  return 0;
}
