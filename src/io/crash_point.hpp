// Testing: a process that kills itself with SIGKILL at a chosen point of a chosen step, like a
// crash there (-checkpoint_kill_at_step s with -checkpoint_kill_in step|checkpoint|output|close:
// between the solve and the update of step s, half-way through writing the checkpoint of step s,
// half-way through the snapshot of step s, or during the final write of the run file).
#pragma once

#include "engine/step.hpp"

namespace delassus {

enum class CrashAt { none, after_step, step, checkpoint, output, close };

void CrashPointSet(CrashAt where, PetscInt step);
// SIGKILL when where and step are the ones set (step is ignored for close).
void CrashPoint(CrashAt where, PetscInt step);

// The "step" point: after the solve, before the update.
class CrashObserver : public StepObserver {
public:
  PetscErrorCode beforeSolve(PetscInt, const FCProblem &, Vec) override { return PETSC_SUCCESS; }
  PetscErrorCode afterSolve(PetscInt step, const FCProblem &, Vec, Vec, const FCResult &) override {
    CrashPoint(CrashAt::step, step);
    return PETSC_SUCCESS;
  }
};

} // namespace delassus
