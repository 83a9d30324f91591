#include "io/h5util.hpp"

#include "io/write_error.hpp"

#include <cerrno>

namespace delassus {

H5Handle::~H5Handle() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
  case H5I_GROUP: H5Gclose(id_); break;
  case H5I_DATASET: H5Dclose(id_); break;
  case H5I_DATASPACE: H5Sclose(id_); break;
  case H5I_DATATYPE: H5Tclose(id_); break;
  case H5I_ATTR: H5Aclose(id_); break;
  default: break;
  }
}

std::string H5WriteFailure(hid_t loc) {
  const int err = errno;
  char name[4096] = "";
  if (H5Fget_name(loc, name, sizeof name) < 0) name[0] = 0;
  std::string s = name[0] ? std::string(": ") + name : std::string();
  if (err) s += ": " + WriteErrorText(err);
  return s;
}

PetscErrorCode H5Flush(hid_t loc) {
  PetscFunctionBeginUser;
  errno = 0;
  PetscCheck(H5Fflush(loc, H5F_SCOPE_GLOBAL) >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5: cannot flush%s",
             H5WriteFailure(loc).c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode writeTyped(hid_t loc, const char *name, const std::vector<hsize_t> &dims,
                                 hid_t type, const void *data) {
  PetscFunctionBeginUser;
  std::vector<hsize_t> d = dims;
  if (d.empty()) d.push_back(1);
  errno = 0;
  const H5Handle space(H5Screate_simple((int)d.size(), d.data(), nullptr));
  PetscCheck(space >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5: cannot create dataspace for %s", name);
  const H5Handle ds(H5Dcreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  PetscCheck(ds >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5: cannot create dataset %s%s", name,
             H5WriteFailure(loc).c_str());
  hsize_t total = 1;
  for (hsize_t x : d) total *= x;
  if (total > 0)
    PetscCheck(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0, PETSC_COMM_SELF,
               PETSC_ERR_FILE_WRITE, "HDF5: cannot write dataset %s%s", name, H5WriteFailure(loc).c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode H5WriteDoubles(hid_t loc, const char *name, const std::vector<hsize_t> &dims,
                              const double *data) {
  return writeTyped(loc, name, dims, H5T_NATIVE_DOUBLE, data);
}

PetscErrorCode H5WriteInts(hid_t loc, const char *name, const std::vector<hsize_t> &dims,
                           const int *data) {
  return writeTyped(loc, name, dims, H5T_NATIVE_INT, data);
}

PetscErrorCode H5WriteString(hid_t loc, const char *name, const std::string &s) {
  PetscFunctionBeginUser;
  errno = 0;
  const H5Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type, std::max<size_t>(1, s.size()));
  const H5Handle space(H5Screate(H5S_SCALAR));
  const H5Handle ds(H5Dcreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  PetscCheck(ds >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5: cannot create dataset %s%s", name,
             H5WriteFailure(loc).c_str());
  PetscCheck(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.empty() ? "" : s.c_str()) >= 0,
             PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5: cannot write dataset %s%s", name, H5WriteFailure(loc).c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode writeAttr(hid_t loc, const char *name, hid_t type, const void *v) {
  PetscFunctionBeginUser;
  errno = 0;
  const H5Handle space(H5Screate(H5S_SCALAR));
  if (H5Aexists(loc, name) > 0) H5Adelete(loc, name);
  const H5Handle a(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT));
  PetscCheck(a >= 0 && H5Awrite(a, type, v) >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
             "HDF5: cannot write attribute %s%s", name, H5WriteFailure(loc).c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode H5WriteAttrDouble(hid_t loc, const char *name, double v) {
  return writeAttr(loc, name, H5T_NATIVE_DOUBLE, &v);
}

PetscErrorCode H5WriteAttrInt(hid_t loc, const char *name, long v) {
  return writeAttr(loc, name, H5T_NATIVE_LONG, &v);
}

PetscErrorCode H5CreateGroup(hid_t loc, const char *name, hid_t *group) {
  PetscFunctionBeginUser;
  errno = 0;
  *group = H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  PetscCheck(*group >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5: cannot create group %s%s", name,
             H5WriteFailure(loc).c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode H5RequireGroup(hid_t loc, const char *path, hid_t *group) {
  PetscFunctionBeginUser;
  *group = H5Lexists(loc, path, H5P_DEFAULT) > 0 ? H5Gopen2(loc, path, H5P_DEFAULT) : -1;
  if (*group < 0) {
    const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    *group = H5Gcreate2(loc, path, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    H5Pclose(lcpl);
  }
  PetscCheck(*group >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5: cannot open group %s%s", path,
             H5WriteFailure(loc).c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
