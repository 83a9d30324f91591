// One Moreau-Jean contact-dynamics time step (DESIGN.md section 1): free velocity, detection,
// assembly, the frictional-contact solve, update. Each stage is a PetscLogEvent.
#pragma once

#include "assemble.hpp"
#include "detect.hpp"
#include "fc_dump.hpp"
#include "world.hpp"

#include <memory>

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

class Stepper {
public:
  explicit Stepper(World *w) : w_(w) {}
  ~Stepper();
  // Creates the solver from -fc_* options and registers the log events.
  PetscErrorCode setUp();
  PetscErrorCode step(StepRecord *rec);

  FCSolver &solver() { return *solver_; }
  const Assembly &assembly() const { return asm_; }
  Vec impulses() const { return r_; } // r of the last step, 3 per contact (local frames)

  static PetscLogEvent ev_detect, ev_assemble, ev_solve, ev_update, ev_measure, ev_output;
  static PetscErrorCode RegisterEvents();

private:
  PetscErrorCode checkFinite() const;
  World *w_;
  std::unique_ptr<FCSolver> solver_;
  FCDump dump_; // -fc_dump_steps / -fc_dump_every: FCLIB files of chosen steps
  DetectWork detect_; // detection buffers, kept from step to step
  Assembly asm_;
  Vec r_ = nullptr, u_ = nullptr;
  Points vfree_, wfree_;
};

} // namespace delassus
