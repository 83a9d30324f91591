#include "run.hpp"

#include "case.hpp"
#include "output.hpp"
#include "step.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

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
    list += " -" + nm + (values[k] ? std::string(" ") + values[k] : std::string());
  }
  PetscCall(PetscOptionsLeftRestore(nullptr, &n, &names, &values));
  PetscCheck(list.empty(), PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG,
             "unused option(s):%s (misspelled, or not read by -case_type/-fc_type in use; -help lists them)",
             list.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

int RunProgram(int argc, char **argv, const char *help, PetscErrorCode (*body)()) {
  if (PetscInitialize(&argc, &argv, nullptr, help)) return 1;
  PetscBool traceback = PETSC_FALSE;
  (void)PetscOptionsGetBool(nullptr, nullptr, "-delassus_traceback", &traceback, nullptr);
  if (!traceback) (void)PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  const PetscErrorCode ierr = body();
  if (ierr) {
    const char *text = nullptr;
    char *specific = nullptr;
    (void)PetscErrorMessage(ierr, &text, &specific);
    const char *prog = std::strrchr(argv[0], '/') ? std::strrchr(argv[0], '/') + 1 : argv[0];
    std::fprintf(stderr, "%s: error: %s\n", prog, specific && specific[0] ? specific : (text ? text : "unknown error"));
    std::fflush(stderr);
  }
  if (!traceback) (void)PetscPopErrorHandler();
  (void)PetscFinalize();
  return ierr ? 1 : 0;
}

namespace {

struct RunControl {
  PetscInt steps = -1, min_steps = 10;
  PetscReal t_end = -1, rest_velocity = 1e-4, progress_seconds = 5;
  PetscBool until_rest = PETSC_FALSE;
};

PetscErrorCode RunControlFromOptions(RunControl *rc) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, "run_", "Run control", "Run");
  PetscCall(PetscOptionsInt("-steps", "Number of steps (-1: not a limit)", "Run", rc->steps, &rc->steps, nullptr));
  PetscCall(PetscOptionsReal("-t_end", "End time (s) (-1: not a limit)", "Run", rc->t_end, &rc->t_end, nullptr));
  PetscCall(PetscOptionsBool("-until_rest", "Stop once at rest (max grain and piston speed below -run_rest_velocity)",
                             "Run", rc->until_rest, &rc->until_rest, nullptr));
  PetscCall(PetscOptionsReal("-rest_velocity", "Speed below which the packing counts as at rest (m/s)", "Run",
                             rc->rest_velocity, &rc->rest_velocity, nullptr));
  PetscCall(PetscOptionsInt("-min_steps", "Steps before the rest criterion applies", "Run", rc->min_steps,
                            &rc->min_steps, nullptr));
  PetscCall(PetscOptionsReal("-progress_seconds", "Wall seconds between progress lines (0: none)", "Run",
                             rc->progress_seconds, &rc->progress_seconds, nullptr));
  PetscOptionsEnd();
  PetscCheck(rc->steps >= 0 || rc->t_end > 0 || rc->until_rest, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONGSTATE,
             "the run has no end: give -run_steps, -run_t_end or -run_until_rest");
  PetscFunctionReturn(PETSC_SUCCESS);
}

bool AtRest(const World &w, double vmax) {
  for (PetscInt b = 0; b < w.s.size(); b++)
    if (w.s.kind[b] == BodyKind::mobile && w.s.v.col(b).norm() > vmax) return false;
  return !w.piston.active || std::fabs(w.piston.vz) <= vmax;
}

} // namespace

PetscErrorCode RunMain() {
  char type[64] = "spheres";
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-case_type", type, sizeof(type), nullptr));
  std::unique_ptr<Case> cs;
  PetscCall(CaseCreate(type, &cs));
  char cname[256];
  PetscCall(PetscStrncpy(cname, type, sizeof(cname)));
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-case_name", cname, sizeof(cname), nullptr));

  World w;
  PetscCall(WorldSetFromOptions(&w));
  PetscCall(cs->build(&w));
  w.numberDofs();
  PetscCall(WorldValidate(w));

  Stepper st(&w);
  PetscCall(st.setUp());
  Output out;
  PetscCall(out.setFromOptions(cname));
  RunControl rc;
  PetscCall(RunControlFromOptions(&rc));
  PetscCall(CheckOptionsUsed());

  PetscCall(out.open());
  PetscCall(out.snapshot(w, 0, true));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "delassus: case %s, %" PetscInt_FMT " spheres, %zu planes%s, dt %g s, solver %s -> %s\n",
                        cname, w.s.size(), w.planes.size(), w.piston.active ? ", piston" : "", w.par.dt,
                        st.solver().type().c_str(), out.path().c_str()));
  const double wall0 = MPI_Wtime();
  double last_progress = wall0;
  const PetscInt step0 = w.step;
  StepRecord rec;
  for (;;) {
    if (rc.steps >= 0 && w.step - step0 >= rc.steps) break;
    if (rc.t_end > 0 && w.t >= rc.t_end - 0.5 * w.par.dt) break;
    bool stop = false;
    PetscCall(cs->beforeStep(&w, &stop));
    if (stop) break;
    PetscCall(st.step(&rec));
    PetscCall(PetscLogEventBegin(Stepper::ev_measure, 0, 0, 0, 0));
    PetscCall(cs->afterStep(w, st, &rec, &out));
    PetscCall(out.record(rec));
    PetscCall(PetscLogEventEnd(Stepper::ev_measure, 0, 0, 0, 0));
    PetscCall(out.snapshot(w, rec.lambda));
    const double now = MPI_Wtime();
    const bool rest = rc.until_rest && w.step - step0 >= rc.min_steps && AtRest(w, rc.rest_velocity);
    if (rc.progress_seconds > 0 && now - last_progress >= rc.progress_seconds) {
      last_progress = now;
      const double rate = (w.step - step0) / (now - wall0);
      double left = -1;
      if (rc.steps >= 0) left = (rc.steps - (w.step - step0)) / rate;
      else if (rc.t_end > 0) left = (rc.t_end - w.t) / w.par.dt / rate;
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "step %7" PetscInt_FMT " t %.5f s lambda %.3f contacts %6" PetscInt_FMT
                            " fc it %4" PetscInt_FMT " res %.2e | %.1f steps/s%s%s\n",
                            w.step, w.t, rec.lambda, rec.n_contacts, rec.fc_iterations, rec.fc_residual, rate,
                            left >= 0 ? ", left " : "", left >= 0 ? (std::to_string((long)left) + " s").c_str() : ""));
    }
    if (rest) {
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "delassus: at rest after %" PetscInt_FMT " steps (t = %g s)\n",
                            w.step - step0, w.t));
      break;
    }
  }
  PetscCall(out.snapshot(w, rec.lambda, true));
  PetscCall(cs->finish(w, &out));
  PetscCall(out.close());
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "delassus: %" PetscInt_FMT " steps in %.2f s; wrote %s\n", w.step - step0,
                        MPI_Wtime() - wall0, out.path().c_str()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
