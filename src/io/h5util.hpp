// Small helpers over the HDF5 C API (the parallel build; used from one rank here).
#pragma once

#include <hdf5.h>
#include "solvers/petsc_compat.hpp"

#include <string>
#include <vector>

namespace delassus {

// Closes an HDF5 object (group, dataset, dataspace, type) when it goes out of scope, so that an
// error path leaves no handle open (an open handle crashes H5_term_library at exit).
class H5Handle {
public:
  explicit H5Handle(hid_t id = -1) : id_(id) {}
  H5Handle(const H5Handle &) = delete;
  H5Handle &operator=(const H5Handle &) = delete;
  ~H5Handle();
  hid_t get() const { return id_; }
  hid_t *out() { return &id_; }
  operator hid_t() const { return id_; }

private:
  hid_t id_;
};

// Why the last HDF5 write failed, from errno ("no space left on device", ...) and the file
// loc belongs to: ": <file>: <cause>", or "" when nothing is known. Clear errno before the call.
std::string H5WriteFailure(hid_t loc);

// Writes a dataset of doubles (or ints) with the given dims; errors name the dataset.
PetscErrorCode H5WriteDoubles(hid_t loc, const char *name, const std::vector<hsize_t> &dims,
                              const double *data);
PetscErrorCode H5WriteInts(hid_t loc, const char *name, const std::vector<hsize_t> &dims,
                           const int *data);
PetscErrorCode H5WriteString(hid_t loc, const char *name, const std::string &s);
PetscErrorCode H5WriteAttrDouble(hid_t loc, const char *name, double v);
PetscErrorCode H5WriteAttrInt(hid_t loc, const char *name, long v);
PetscErrorCode H5CreateGroup(hid_t loc, const char *name, hid_t *group);
// Flushes the file of loc; a failure names the file and the cause.
PetscErrorCode H5Flush(hid_t loc);
// Opens (creating when absent) the group path "a/b/c" under loc.
PetscErrorCode H5RequireGroup(hid_t loc, const char *path, hid_t *group);

} // namespace delassus
