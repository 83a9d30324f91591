// An output directory belongs to one run: a new run refuses a directory that holds another
// run's files (its run file, partial file, XDMF or checkpoint slots), unless -output_overwrite,
// which removes them first (an old checkpoint slot left beside the new run's would be taken
// for the newer one at restart). A restart (-checkpoint_restart) continues its own run there.
#pragma once

#include "io/output.hpp"

#include <string>

namespace delassus {

// -output_overwrite (read with the other options, before anything is removed).
PetscErrorCode OutputOverwriteFromOptions(bool *overwrite);
// For a new run: checkpoint_dir is where its slots go (checked even when checkpoints are off:
// slots of an earlier run there are still that run's).
PetscErrorCode OutputDirClaim(const Output &out, const std::string &checkpoint_dir, bool overwrite);

} // namespace delassus
