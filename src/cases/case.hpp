// A case builds the world from its options and may steer the run (stages, measurements).
// Cases are registered by name like solvers (a PetscFunctionList) and chosen with -case_type.
#pragma once

#include "io/output.hpp"
#include "engine/decomp.hpp"
#include "engine/step.hpp"
#include "engine/world.hpp"

#include <memory>
#include <string>
#include <vector>

namespace delassus {

class Case {
public:
  virtual ~Case() = default;
  // Reads the case's own options inside options blocks, with no side effect but on the
  // options database (deprecated names replaced): -help runs this and stops. Runs before the
  // -world_ options are read.
  virtual PetscErrorCode setFromOptions() = 0;
  // Checks what setFromOptions read and builds the bodies (after the -world_ options are set).
  virtual PetscErrorCode build(World *w) = 0;
  // Before each step: stage switches; *stop ends the run after this point.
  virtual PetscErrorCode beforeStep(World *w, bool *stop) {
    (void)w;
    *stop = false;
    return PETSC_SUCCESS;
  }
  // After each step: lambda and measurements.
  virtual PetscErrorCode afterStep(const World &w, const Stepper &st, StepRecord *rec, Output *out) {
    (void)w, (void)st, (void)rec, (void)out;
    return PETSC_SUCCESS;
  }
  // At the end of a completed run, before the output file is closed.
  virtual PetscErrorCode finish(const World &w, Output *out) {
    (void)w, (void)out;
    return PETSC_SUCCESS;
  }
  // Checkpoint: the case's own state (stage, counters, accumulators). loadState runs after
  // build() and after the world's state was restored; it re-derives what follows from the
  // stage and the options (gravity, driven velocities, forces).
  virtual PetscErrorCode saveState(std::vector<char> *bytes) const {
    bytes->clear();
    return PETSC_SUCCESS;
  }
  virtual PetscErrorCode loadState(World *w, const std::vector<char> &bytes) {
    (void)w, (void)bytes;
    return PETSC_SUCCESS;
  }
  // A short word for progress lines (the stage), and whether the case ends the run itself
  // (then -run_steps/-run_t_end are optional limits).
  virtual std::string status() const { return {}; }
  // The stage's name alone (the run file records solver settings per stage); empty: one stage.
  virtual std::string stage() const { return {}; }
  // Solver -fc_atol for the coming step when > 0 (a stage that must come to rest may need a
  // tighter one than the rest of the run); 0 keeps -fc_atol.
  virtual PetscReal solverAtol() const { return 0; }
  virtual bool endsRun() const { return false; }
  // The fraction of its run the case has done (a shear: lambda over the lambda it ends at), for
  // the time left in progress lines; negative where it cannot tell (a preparation runs to rest).
  virtual double progress() const { return -1; }
  // Whether it runs on a world decomposed over several ranks (engine/decomp.hpp).
  virtual bool runsDecomposed() const { return false; }
  // A decomposed run gives the case its decomposition after build(): from then on w is the
  // rank's part (its spheres, then ghosts, by global id), the StepRecord holds sums over all
  // ranks, and only rank 0 has the output file open.
  void setDecomposition(const Decomposition *dec) { dec_ = dec; }
  // Before a checkpoint of a decomposed run (collective): per-rank sums summed into rank 0's,
  // whose saveState() the checkpoint holds, and zeroed elsewhere; loadState() on another rank
  // starts them from zero.
  virtual PetscErrorCode collectState() { return PETSC_SUCCESS; }
  std::string name;

protected:
  const Decomposition *dec_ = nullptr;
  // Whether this rank writes the run file (rank 0, or the only one).
  bool writes() const { return !dec_ || dec_->rank() == 0; }
};

using CaseCreateFn = std::unique_ptr<Case> (*)();
extern PetscFunctionList CaseList;
PetscErrorCode CaseRegister(const char *name, CaseCreateFn create);
PetscErrorCode CaseRegisterAll();
// The case named by -case_type (default spheres, read with PetscOptionsFList) and its name
// -case_name (default the type) for the output directory and the run file.
PetscErrorCode CaseCreateFromOptions(std::unique_ptr<Case> *c, std::string *name);

// Options shared by cases: -world_dt, -world_gravity, -world_alert, -world_mu, ...
PetscErrorCode WorldSetFromOptions(World *w);
// Validates a built world: positive radii and masses, mu >= 0, overlaps within tolerance.
PetscErrorCode WorldValidate(const World &w);

} // namespace delassus
