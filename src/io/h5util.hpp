// Small helpers over the HDF5 C API (the parallel build; used from one rank here).
#pragma once

#include <hdf5.h>
#include "solvers/petsc_compat.hpp"

#include <string>
#include <vector>

namespace delassus {

// Writes a dataset of doubles (or ints) with the given dims; errors name the dataset.
PetscErrorCode H5WriteDoubles(hid_t loc, const char *name, const std::vector<hsize_t> &dims,
                              const double *data);
PetscErrorCode H5WriteInts(hid_t loc, const char *name, const std::vector<hsize_t> &dims,
                           const int *data);
PetscErrorCode H5WriteString(hid_t loc, const char *name, const std::string &s);
PetscErrorCode H5WriteAttrDouble(hid_t loc, const char *name, double v);
PetscErrorCode H5WriteAttrInt(hid_t loc, const char *name, long v);
PetscErrorCode H5CreateGroup(hid_t loc, const char *name, hid_t *group);
// Opens (creating when absent) the group path "a/b/c" under loc.
PetscErrorCode H5RequireGroup(hid_t loc, const char *path, hid_t *group);

} // namespace delassus
