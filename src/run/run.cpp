#include "run/run.hpp"
#include "run/shadow.hpp"

#include "app/build_info.hpp"
#include "app/program.hpp"

#include "cases/case.hpp"
#include "io/checkpoint.hpp"
#include "io/crash_point.hpp"
#include "io/fc_dump.hpp"
#include "io/output.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "engine/step.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

namespace delassus {

namespace {

struct RunControl {
  PetscInt steps = -1, min_steps = 10, rest_max_steps = 20000;
  PetscReal t_end = -1, rest_velocity = 1e-4, rest_fraction = 0.95, progress_seconds = 5;
  PetscBool until_rest = PETSC_FALSE;
};

PetscErrorCode RunControlFromOptions(RunControl *rc) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, "run_", "Run control", "Run");
  PetscCall(PetscOptionsInt("-steps", "Number of steps (-1: not a limit)", "Run", rc->steps, &rc->steps, nullptr));
  PetscCall(PetscOptionsReal("-t_end", "End time (s) (-1: not a limit)", "Run", rc->t_end, &rc->t_end, nullptr));
  PetscCall(PetscOptionsBool("-until_rest", "Stop once at rest (piston and -run_rest_fraction of the grains slower than -run_rest_velocity)",
                             "Run", rc->until_rest, &rc->until_rest, nullptr));
  PetscCall(PetscOptionsReal("-rest_velocity", "Speed below which the packing counts as at rest (m/s)", "Run",
                             rc->rest_velocity, &rc->rest_velocity, nullptr));
  PetscCall(PetscOptionsReal("-rest_fraction", "Fraction of grains that must be at rest (rattlers in a cage never stop "
                             "without gravity)", "Run", rc->rest_fraction, &rc->rest_fraction, nullptr));
  PetscCall(PetscOptionsInt("-min_steps", "Steps before the rest criterion applies", "Run", rc->min_steps,
                            &rc->min_steps, nullptr));
  PetscCall(PetscOptionsInt("-rest_max_steps", "Error when -run_until_rest has not found rest within this many steps",
                            "Run", rc->rest_max_steps, &rc->rest_max_steps, nullptr));
  PetscCall(PetscOptionsReal("-progress_seconds", "Wall seconds between progress lines (0: none)", "Run",
                             rc->progress_seconds, &rc->progress_seconds, nullptr));
  PetscOptionsEnd();
  PetscCheck(rc->rest_max_steps > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-run_rest_max_steps must be positive, got %" PetscInt_FMT, rc->rest_max_steps);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RunControlCheckEnd(const RunControl *rc, bool case_ends_run) {
  PetscFunctionBeginUser;
  PetscCheck(case_ends_run || rc->steps >= 0 || rc->t_end > 0 || rc->until_rest, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONGSTATE,
             "the run has no end: give -run_steps, -run_t_end or -run_until_rest");
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Over the spheres of w.s's first nown columns (a rank's own, decomposed), summed over comm.
PetscErrorCode AtRest(const World &w, PetscInt nown, MPI_Comm comm, double vmax, double fraction, bool *rest) {
  PetscInt count[2] = {0, 0}; // mobile, slow
  PetscFunctionBeginUser;
  for (PetscInt b = 0; b < nown; b++)
    if (w.s.kind[b] == BodyKind::mobile) {
      count[0]++;
      count[1] += w.s.v.col(b).norm() <= vmax;
    }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, count, 2, MPIU_INT, MPI_SUM, comm));
  *rest = count[1] >= fraction * count[0] && (!w.piston.active || std::fabs(w.piston.vz) <= vmax);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// -checkpoint_every k (steps; 0: only at the end), -checkpoint_dir (default <output dir>/checkpoint;
// giving it or k > 0 turns checkpointing on), -checkpoint_restart [dir] (continue from the newest
// valid slot of dir, default -checkpoint_dir), -checkpoint_kill_at_step s (tests: the process
// kills itself with SIGKILL after step s, before that step's checkpoint, like a crash).
struct CheckpointControl {
  PetscInt every = 0, kill_at_step = -1;
  bool enabled = false, restart = false;
  std::string dir, restart_dir;
  uint64_t sequence = 0;
  PetscInt step0 = 0; // first step of the run as started (kept across restarts)
};

PetscErrorCode CheckpointControlFromOptions(const std::string &output_dir, CheckpointControl *cc) {
  char dir[PETSC_MAX_PATH_LEN] = "", rdir[PETSC_MAX_PATH_LEN] = "";
  PetscBool fdir, frestart;
  const char *points[] = {"after_step", "step", "checkpoint", "output", "close"};
  PetscInt point = 0;
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, "checkpoint_", "Checkpoint and restart", "Run");
  PetscCall(PetscOptionsInt("-every", "Steps between checkpoints (0: only at the end of the run)", "Run", cc->every,
                            &cc->every, nullptr));
  PetscCall(PetscOptionsString("-dir", "Directory of the two checkpoint slots", "Run", dir, dir, sizeof(dir), &fdir));
  PetscCall(PetscOptionsString("-restart", "Restart from the newest valid slot of this directory (default: "
                               "-checkpoint_dir)", "Run", rdir, rdir, sizeof(rdir), &frestart));
  PetscCall(PetscOptionsInt("-kill_at_step", "Testing: SIGKILL this process after this step", "Run", cc->kill_at_step,
                            &cc->kill_at_step, nullptr));
  PetscCall(PetscOptionsEList("-kill_in", "Testing: where -checkpoint_kill_at_step kills (io/crash_point.hpp)", "Run",
                              points, 5, points[0], &point, nullptr));
  PetscOptionsEnd();
  if (cc->kill_at_step >= 0) CrashPointSet((CrashAt)(point + 1), cc->kill_at_step);
  PetscCheck(cc->every >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-checkpoint_every must be >= 0");
  cc->enabled = fdir || cc->every > 0;
  cc->dir = fdir ? dir : output_dir + "/checkpoint";
  cc->restart = frestart;
  const std::string r = rdir;
  cc->restart_dir = (r.empty() || r == "1" || r == "true" || r == "yes") ? cc->dir : r;
  // The restart request is not part of the run's description: keep it out of /options so a
  // restarted run's file equals the uninterrupted one's.
  if (frestart) PetscCall(PetscOptionsClearValue(nullptr, "-checkpoint_restart"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Payload sections, each tagged so a mismatch names what is wrong.
constexpr uint32_t kTagWorld = 0x444c5257, kTagRun = 0x204e5552, kTagOutput = 0x2054554f, kTagCase = 0x45534143;

PetscErrorCode ExpectTag(ByteReader *in, uint32_t tag, const char *what) {
  uint32_t t;
  PetscFunctionBeginUser;
  PetscCall(in->get(&t));
  PetscCheck(t == tag, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "checkpoint: expected the %s section", what);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CheckpointSave(CheckpointControl *cc, const World &w, Output *out, const Case &cs) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Stepper::ev_output, 0, 0, 0, 0));
  ByteWriter o;
  o.put(kTagWorld);
  WorldSave(w, &o);
  o.put(kTagRun);
  o.put<int64_t>(cc->step0);
  o.put(kTagOutput);
  PetscCall(out->saveState(&o));
  std::vector<char> cbytes;
  PetscCall(cs.saveState(&cbytes));
  o.put(kTagCase);
  o.putVector(cbytes);
  PetscCall(CheckpointWrite(cc->dir, cc->sequence++, w.step, w.t, o.bytes()));
  PetscCall(PetscLogEventEnd(Stepper::ev_output, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CheckpointLoad(CheckpointControl *cc, World *w, Output *out, Case *cs) {
  std::vector<char> payload, cbytes;
  PetscInt step;
  int64_t step0;
  PetscFunctionBeginUser;
  PetscCall(CheckpointReadNewest(cc->restart_dir, &payload, &cc->sequence, &step));
  cc->sequence++;
  ByteReader in(payload, "checkpoint " + cc->restart_dir);
  PetscCall(ExpectTag(&in, kTagWorld, "world"));
  PetscCall(WorldLoad(w, &in));
  PetscCall(ExpectTag(&in, kTagRun, "run"));
  PetscCall(in.get(&step0));
  cc->step0 = (PetscInt)step0;
  PetscCall(ExpectTag(&in, kTagOutput, "output"));
  PetscCall(out->loadState(&in));
  PetscCall(ExpectTag(&in, kTagCase, "case"));
  PetscCall(in.getVector(&cbytes));
  PetscCall(cs->loadState(w, cbytes));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "delassus: restarted from %s at step %" PetscInt_FMT " (t = %g s)\n",
                        cc->restart_dir.c_str(), step, w->t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Rank 0's restored world, case state and first step to every rank (which built the same bodies).
PetscErrorCode BroadcastState(World *w, CheckpointControl *cc, Case *cs) {
  PetscMPIInt rank;
  std::vector<char> cbytes;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  ByteWriter o;
  if (rank == 0) {
    WorldSave(*w, &o);
    o.put<int64_t>(cc->step0);
    PetscCall(cs->saveState(&cbytes));
    o.putVector(cbytes);
  }
  std::vector<char> bytes = o.bytes();
  int64_t n = (int64_t)bytes.size();
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_INT64_T, 0, PETSC_COMM_WORLD));
  bytes.resize((size_t)n);
  PetscCallMPI(MPI_Bcast(bytes.data(), (PetscMPIInt)n, MPI_CHAR, 0, PETSC_COMM_WORLD));
  if (rank == 0) PetscFunctionReturn(PETSC_SUCCESS);
  ByteReader in(bytes, "the restored world");
  int64_t step0;
  PetscCall(WorldLoad(w, &in));
  PetscCall(in.get(&step0));
  cc->step0 = (PetscInt)step0;
  PetscCall(in.getVector(&cbytes));
  PetscCall(cs->loadState(w, cbytes));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// On several ranks the particles are decomposed (engine/decomp.hpp); what is not decomposed
// yet refuses with one line rather than run N copies or give wrong numbers.
PetscErrorCode RequireDecomposable(const Case &cs, const std::string &type, const FCDump &dump,
                                   const ShadowSolvers &shadows, PetscMPIInt size) {
  PetscFunctionBeginUser;
  const std::string what = !cs.runsDecomposed() ? "-case_type " + type + " is"
                           : dump.active()      ? "FCLIB dumps (-fc_dump_*) are"
                           : shadows.active()   ? "shadow solvers (-fc_shadow_types) are"
                                                : "";
  PetscCheck(what.empty(), PETSC_COMM_WORLD, PETSC_ERR_SUP, "on %d ranks: %s not decomposed over ranks yet; run without mpiexec",
             size, what.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode RunMain() {
  PetscFunctionBeginUser;
  // Past a file-size limit (ulimit -f) a write must fail with EFBIG, to be reported, rather
  // than kill the run with SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  // Every object reads its options first, with no side effect, so that -help lists them all
  // (the case's for the case given) and stops before any work.
  std::unique_ptr<Case> cs;
  std::string cname;
  PetscCall(CaseCreateFromOptions(&cs, &cname));
  PetscCall(cs->setFromOptions()); // before the world's: it may replace deprecated names by -world_ ones
  PetscMPIInt size, rank;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  const bool many = size > 1, io = rank == 0; // decomposed; the rank that writes the run file
  World w;
  PetscCall(WorldSetFromOptions(&w));
  Decomposition dec; // several ranks: each steps its slab's spheres (every rank builds them all alike)
  if (many) dec.setComm(PETSC_COMM_WORLD);
  Stepper st(&w, many ? &dec : nullptr);
  PetscCall(st.setUp());
  Output out;
  PetscCall(out.setFromOptions(cname));
  FCDump dump; // -fc_dump_steps / -fc_dump_every: FCLIB files of chosen steps
  PetscCall(dump.setFromOptions(out.dir()));
  ShadowSolvers shadows; // -fc_shadow_types: other solvers on every step's problem, not fed back
  PetscCall(shadows.setFromOptions(st.solver(), &out));
  RunControl rc;
  PetscCall(RunControlFromOptions(&rc));
  CheckpointControl cc;
  PetscCall(CheckpointControlFromOptions(out.dir(), &cc));
  bool overwrite;
  PetscCall(OutputOverwriteFromOptions(&overwrite));
  PetscBool help;
  PetscCall(PetscOptionsHasHelp(nullptr, &help));
  if (help) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(CheckOptionsUsed());
  PetscCall(RunControlCheckEnd(&rc, cs->endsRun()));
  if (many) PetscCall(RequireDecomposable(*cs, cs->name, dump, shadows, size));

  PetscCall(cs->build(&w));
  w.numberDofs();
  PetscCall(WorldValidate(w));
  const PetscInt nspheres = w.s.size();
  if (many) {
    const double rmin = nspheres ? w.s.radius.minCoeff() : 1, rmax = nspheres ? w.s.radius.maxCoeff() : 1;
    PetscCall(dec.setUp(PETSC_COMM_WORLD, w.par, 2 * rmax + w.par.alert * rmin));
    cs->setDecomposition(&dec);
  }
  st.addObserver(&dump);
  CrashObserver crash;
  st.addObserver(&crash);
  st.addObserver(&shadows);

  // Decomposed, rank 0 writes the whole world gathered by global id (rank 0 decides when).
  auto snapshot = [&](double lambda, bool force) -> PetscErrorCode {
    PetscFunctionBeginUser;
    if (!many) PetscCall(out.snapshot(w, lambda, force));
    else {
      int due = io && out.snapshotDue(w.step, force);
      PetscCallMPI(MPI_Bcast(&due, 1, MPI_INT, 0, PETSC_COMM_WORLD));
      World whole;
      if (due) PetscCall(dec.gather(w, &whole));
      if (due && io) PetscCall(out.snapshot(whole, lambda, force));
    }
    PetscFunctionReturn(PETSC_SUCCESS);
  };

  // Until distributed, every rank holds the whole world: rank 0 restores it, or writes its
  // first snapshot, alone.
  cc.step0 = w.step;
  if (cc.restart) {
    if (io) PetscCall(CheckpointLoad(&cc, &w, &out, cs.get()));
    if (many) PetscCall(BroadcastState(&w, &cc, cs.get()));
  } else {
    if (io) PetscCall(OutputDirClaim(out, cc.dir, overwrite));
    if (io) PetscCall(out.open());
    if (io) PetscCall(out.snapshot(w, 0, true));
  }
  if (many) PetscCall(dec.distribute(&w));
  // Decomposed, a checkpoint is the gathered world, written by rank 0 as one rank writes it:
  // a restart on any number of ranks distributes it again.
  auto checkpoint = [&]() -> PetscErrorCode {
    PetscFunctionBeginUser;
    if (!many) PetscCall(CheckpointSave(&cc, w, &out, *cs));
    else {
      World whole;
      PetscCall(dec.gather(w, &whole));
      PetscCall(cs->collectState());
      if (io) PetscCall(CheckpointSave(&cc, whole, &out, *cs));
    }
    PetscFunctionReturn(PETSC_SUCCESS);
  };
  Provenance prov; // this run's record in the file, appended after those of the runs it continues
  if (io) PetscCall(prov.begin(out.file(), {DELASSUS_GIT_COMMIT, DELASSUS_BUILD_TYPE}));
  // A first checkpoint, so that a run killed before its first -checkpoint_every can restart
  // too (and a branch restarted from another directory is restartable from its own).
  if (cc.enabled && (!cc.restart || cc.restart_dir != cc.dir)) PetscCall(checkpoint());
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "delassus: case %s, %" PetscInt_FMT " spheres, %zu planes%s, dt %g s, solver %s -> %s\n",
                        cname.c_str(), nspheres, w.planes.size(), w.piston.active ? ", piston" : "", w.par.dt,
                        st.solver().type().c_str(), out.path().c_str()));
  const double wall0 = MPI_Wtime();
  double last_progress = wall0;
  double progress0 = -1, progress_wall0 = 0; // the case's progress at its first report, for the time left
  const PetscInt step0 = cc.step0, wall_step0 = w.step;
  StepRecord rec;
  const PetscReal fc_atol = st.solver().atol();
  for (;;) {
    if (rc.steps >= 0 && w.step - step0 >= rc.steps) break;
    if (rc.t_end > 0 && w.t >= rc.t_end - 0.5 * w.par.dt) break;
    bool stop = false;
    PetscCall(cs->beforeStep(&w, &stop));
    if (stop) break;
    const PetscReal case_atol = cs->solverAtol(), atol = case_atol > 0 ? case_atol : fc_atol;
    if (atol != st.solver().atol()) st.solver().setAtol(atol);
    PetscCall(prov.observe(w.step + 1, w.t, cs->stage(), w.par.dt, st.solver()));
    PetscCall(st.step(&rec));
    PetscCall(PetscLogEventBegin(Stepper::ev_measure, 0, 0, 0, 0));
    PetscCall(cs->afterStep(w, st, &rec, &out));
    if (io) PetscCall(out.record(rec));
    PetscCall(PetscLogEventEnd(Stepper::ev_measure, 0, 0, 0, 0));
    PetscCall(snapshot(rec.lambda, false));
    CrashPoint(CrashAt::after_step, w.step);
    if (cc.enabled && cc.every > 0 && w.step % cc.every == 0) PetscCall(checkpoint());
    const double now = MPI_Wtime();
    bool rest = false;
    if (rc.until_rest && w.step - step0 >= rc.min_steps)
      PetscCall(AtRest(w, many ? dec.owned() : w.s.size(), many ? dec.comm() : PETSC_COMM_SELF, rc.rest_velocity,
                       rc.rest_fraction, &rest));
    if (rc.progress_seconds > 0 && now - last_progress >= rc.progress_seconds) {
      last_progress = now;
      const double rate = (w.step - wall_step0) / (now - wall0);
      double left = -1;
      if (rc.steps >= 0) left = (rc.steps - (w.step - step0)) / rate;
      else if (rc.t_end > 0) left = (rc.t_end - w.t) / w.par.dt / rate;
      else if (const double f = cs->progress(); f < 0) progress0 = -1;
      else if (progress0 < 0) progress0 = f, progress_wall0 = now;
      else if (f > progress0) left = (1 - f) * (now - progress_wall0) / (f - progress0);
      const std::string stage = cs->status().empty() ? "" : " [" + cs->status() + "]";
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "step %7" PetscInt_FMT "%s t %.5f s lambda %.3f contacts %6" PetscInt_FMT
                            " fc it %4" PetscInt_FMT " res %.2e | %.1f steps/s%s%s\n",
                            w.step, stage.c_str(), w.t, rec.lambda, rec.n_contacts, rec.fc_iterations, rec.fc_residual, rate,
                            left >= 0 ? ", left " : "", left >= 0 ? (std::to_string((long)left) + " s").c_str() : ""));
    }
    // A rest that never comes (a solver that cannot converge, rattlers) must not run for hours.
    PetscCheck(!rc.until_rest || rest || w.step - step0 < rc.rest_max_steps, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED,
               "-run_until_rest: not at rest after %" PetscInt_FMT " steps (-run_rest_max_steps; -run_rest_velocity %g, "
               "-run_rest_fraction %g)", rc.rest_max_steps, rc.rest_velocity, rc.rest_fraction);
    if (rest) {
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "delassus: at rest after %" PetscInt_FMT " steps (t = %g s)\n",
                            w.step - step0, w.t));
      break;
    }
  }
  PetscCall(snapshot(rec.lambda, true));
  if (cc.enabled) PetscCall(checkpoint());
  PetscCall(cs->finish(w, &out));
  if (io) PetscCall(out.close());
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "delassus: %" PetscInt_FMT " steps in %.2f s; wrote %s\n", w.step - wall_step0,
                        MPI_Wtime() - wall0, out.path().c_str()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
