// Dumps chosen time steps' frictional-contact problems as FCLIB local files
// (-fc_dump_steps 10,20 and/or -fc_dump_every k, into -fc_dump_dir), each with the step's
// solution /solution {r, u} and its warm-start guess /guesses/1, so that any step can be
// re-solved with delassus-fc or Siconos. Step n is the n-th step of the run, as in
// /timeseries/step of the output file.
#pragma once

#include "engine/step.hpp"
#include "solvers/fc.hpp"

#include <string>
#include <vector>

namespace delassus {

class FCDump : public StepObserver {
public:
  FCDump() = default;
  ~FCDump();
  FCDump(const FCDump &) = delete;
  FCDump &operator=(const FCDump &) = delete;

  // Reads -fc_dump_steps, -fc_dump_every, -fc_dump_dir (default: the run's output directory).
  PetscErrorCode setFromOptions(const std::string &output_dir);
  bool wants(PetscInt step) const;
  bool active() const { return every_ > 0 || !steps_.empty(); }
  // Before the solve of step n: keeps a copy of the warm-start r when n is dumped.
  PetscErrorCode beforeSolve(PetscInt step, const FCProblem &p, Vec r) override;
  // After it: writes <dir>/step_<n>.hdf5 with the problem, r, u and the kept guess.
  PetscErrorCode afterSolve(PetscInt step, const FCProblem &p, Vec r, Vec u, const FCResult &res) override;
  const std::string &dir() const { return dir_; }

private:
  std::vector<PetscInt> steps_;
  PetscInt every_ = 0;
  std::string dir_ = ".";
  Vec guess_ = nullptr;
};

} // namespace delassus
