// One Moreau-Jean contact-dynamics time step (DESIGN.md section 1): free velocity, detection,
// assembly, the frictional-contact solve, update. Each stage is a PetscLogEvent.
#pragma once

#include "engine/assemble.hpp"
#include "engine/detect.hpp"
#include "engine/world.hpp"

#include <memory>
#include <vector>

namespace delassus {

struct StepRecord {
  PetscInt step = 0;
  double t = 0, lambda = 0, piston_z = 0, piston_vz = 0, kinetic = 0;
  PetscInt n_contacts = 0, n_closed = 0; // candidates, and those carrying an impulse
  PetscInt fc_iterations = 0;
  double fc_residual = 0;
  int fc_reason = 0;
  double seconds_detect = 0, seconds_assemble = 0, seconds_solve = 0, seconds_update = 0,
         seconds_total = 0;
  std::vector<double> plane_force; // 3 per plane: force the grains exert on it (N)
  double piston_force = 0;         // normal force the grains exert on the piston (N)
};

// Sees each step's problem around its solve, for the program's own uses (FCLIB dumps, shadow
// solvers); the engine does not know what they do. step is the number the step will have
// once done (as in /timeseries/step). An observer must leave p and r as it found them.
class StepObserver {
public:
  virtual ~StepObserver() = default;
  virtual PetscErrorCode beforeSolve(PetscInt step, const FCProblem &p, Vec r) = 0;
  virtual PetscErrorCode afterSolve(PetscInt step, const FCProblem &p, Vec r, Vec u, const FCResult &res) = 0;
};

// With a decomposition (engine/decomp.hpp) the step is collective on dec->comm(): w is the
// rank's part (its spheres, then ghosts), W is MATMPIBAIJ over all ranks' contacts, the
// velocity changes of ghosts go back to their owners, and the spheres migrate after moving.
// The record holds sums over all ranks.
class Stepper {
public:
  explicit Stepper(World *w, Decomposition *dec = nullptr) : w_(w), dec_(dec) {}
  ~Stepper();
  // Creates the solver from -fc_* options and registers the log events.
  PetscErrorCode setUp();
  PetscErrorCode step(StepRecord *rec);

  void addObserver(StepObserver *o) { observers_.push_back(o); }
  FCSolver &solver() { return *solver_; }
  const Assembly &assembly() const { return asm_; }
  Vec impulses() const { return r_; } // r of the last step, 3 per contact (local frames)

  static PetscLogEvent ev_detect, ev_assemble, ev_solve, ev_update, ev_measure, ev_output, ev_migrate;
  static PetscErrorCode RegisterEvents();

private:
  void freeVelocities();
  PetscErrorCode assemble();
  PetscErrorCode solve(FCResult *res);
  PetscErrorCode update();
  PetscErrorCode measure(const FCResult &res, StepRecord *rec) const;
  PetscErrorCode checkFinite() const;
  World *w_;
  Decomposition *dec_;
  std::unique_ptr<FCSolver> solver_;
  std::vector<StepObserver *> observers_;
  DetectWork detect_; // detection buffers, kept from step to step
  Assembly asm_;
  Vec r_ = nullptr, u_ = nullptr;
  Points vfree_, wfree_; // free velocities of the step (stage 1)
  double vzfree_ = 0;
};

} // namespace delassus
