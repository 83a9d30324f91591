// The run's HDF5 file (DESIGN.md section 5) and its XDMF companion for ParaView. The file is
// written as <name>.h5.part and renamed to <name>.h5 only when the run completes, with the
// root attribute complete = 1; a failed run removes the .part file.
#pragma once

#include "io/checkpoint.hpp"
#include "engine/step.hpp"
#include "engine/world.hpp"

#include <hdf5.h>

#include <map>
#include <string>
#include <vector>

namespace delassus {

class Output {
public:
  ~Output();
  // -output_dir (default runs/<case>), -output_name (default "run"), -output_snapshot_every.
  PetscErrorCode setFromOptions(const std::string &case_name);
  PetscErrorCode open();
  PetscErrorCode record(const StepRecord &rec);
  // Extra per-step series (for example packing fraction), written under /timeseries; name may
  // be a path ("shadow/apgd/residual": groups are created). The value of the step about to be
  // record()ed; steps without one (before the series began, as in a restarted run, or after it
  // stopped) hold NaN, so that every series lines up with /timeseries/step.
  void recordExtra(const std::string &name, double v);
  PetscErrorCode snapshot(const World &w, double lambda, bool force = false);
  // Whether snapshot() of step would write (false while no file is open).
  bool snapshotDue(PetscInt step, bool force) const {
    return file_ >= 0 && step != last_snapshot_step_ && (force || (every_ > 0 && step % every_ == 0));
  }
  // Checkpoint: the series so far, the snapshot list and the bytes of the partial file
  // (flushed first). loadState replaces open() on restart: it rewrites the file from the saved
  // bytes, reopens it and replaces /options with this run's options.
  PetscErrorCode saveState(ByteWriter *o);
  PetscErrorCode loadState(ByteReader *in);
  PetscErrorCode close();  // complete: timeseries, attribute, rename, XDMF
  PetscErrorCode abort();  // failed run: remove the partial file
  hid_t file() const { return file_; }
  const std::string &path() const { return path_; }
  const std::string &dir() const { return dir_; }
  PetscInt snapshotEvery() const { return every_; }

private:
  PetscErrorCode writeXdmf() const;
  PetscErrorCode writeOptions();
  std::string dir_, name_, path_, part_;
  PetscInt every_ = 100;
  hid_t file_ = -1;
  std::vector<StepRecord> ts_;
  std::map<std::string, std::vector<double>> extra_;
  struct Snap {
    double t;
    PetscInt n;
  };
  std::vector<Snap> snaps_;
  PetscInt last_snapshot_step_ = -1;
  size_t nplanes_ = 0;
};

} // namespace delassus
