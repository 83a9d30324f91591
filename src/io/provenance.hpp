// How a run file was made, recorded in the file itself: the schema version (root attribute
// schema_version), and for the first run and each restart a record /provenance/run_<k> (k = 0,
// 1, ...: a restart appends one, nothing is replaced) holding as attributes the build (commit,
// build type, PETSc and HDF5 versions) and the options as given, and one sub-record stage_<j>
// per change of stage, dt or solver settings: step (the first one run so), t (at its start),
// stage, dt, fc_type, fc_rtol, fc_atol, fc_max_it and the solver's -fc_view text, defaults
// included. `h5dump -a` shows them all. /options stays the text of the latest run.
#pragma once

#include "solvers/fc.hpp"

#include <hdf5.h>

#include <string>

namespace delassus {

// Version of the run file's layout (README "What is in a run file"); 2 added /provenance.
constexpr long RunFileSchemaVersion = 2;

struct BuildInfo {
  std::string commit, build_type;
};

class Provenance {
public:
  // Appends the record of this run (the next run_<k>) to an open run file.
  PetscErrorCode begin(hid_t file, const BuildInfo &build);
  // Called before every step: a new stage record when anything it holds changed.
  PetscErrorCode observe(PetscInt step, double t, const std::string &stage, double dt, const FCSolver &solver);

private:
  hid_t file_ = -1;
  std::string run_, key_;
  int stages_ = 0;
};

} // namespace delassus
