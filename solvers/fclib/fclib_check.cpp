// FCLIBCheckFile: validates an FCLIB file through PETSc's HDF5 viewer before libfclib reads
// it, because libfclib calls exit() on a missing dataset or a size it does not expect.
#include "solvers/fclib/fclib_io.hpp"

#include <petscis.h>
#include <petscvec.h>
#include <petscviewerhdf5.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace delassus {

namespace {

// The HDF5 superblock signature sits at offset 0, 512, 1024, 2048, ...
bool IsHDF5(const char *path) {
  static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  std::ifstream f(path, std::ios::binary);
  for (std::streamoff at = 0; f; at = at ? 2 * at : 512) {
    unsigned char buf[8];
    f.seekg(at);
    if (!f.read((char *)buf, 8)) return false;
    if (std::memcmp(buf, sig, 8) == 0) return true;
    if (at > (1 << 20)) return false;
  }
  return false;
}

PetscErrorCode LoadInts(PetscViewer v, const char *group, const char *name, std::vector<PetscInt> *out) {
  IS is;
  PetscInt n;
  const PetscInt *idx;
  PetscFunctionBeginUser;
  PetscCall(ISCreate(PETSC_COMM_SELF, &is));
  PetscCall(PetscObjectSetName((PetscObject)is, name));
  PetscCall(PetscViewerHDF5PushGroup(v, group));
  PetscCall(ISLoad(is, v));
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(ISGetLocalSize(is, &n));
  PetscCall(ISGetIndices(is, &idx));
  out->assign(idx, idx + n);
  PetscCall(ISRestoreIndices(is, &idx));
  PetscCall(ISDestroy(&is));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DatasetSize(PetscViewer v, const char *group, const char *name, PetscInt *n) {
  Vec x;
  PetscFunctionBeginUser;
  PetscCall(VecCreate(PETSC_COMM_SELF, &x));
  PetscCall(PetscObjectSetName((PetscObject)x, name));
  PetscCall(PetscViewerHDF5PushGroup(v, group));
  PetscCall(VecLoad(x, v));
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(VecGetSize(x, n));
  PetscCall(VecDestroy(&x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The checks proper; returns with *err set at the first problem found.
PetscErrorCode CheckOpen(PetscViewer v, bool need_solution, bool need_guess, PetscInt *rows, std::string *err) {
  PetscBool has;
  PetscFunctionBeginUser;
  PetscCall(PetscViewerHDF5HasGroup(v, "/fclib_local", &has));
  if (!has) {
    PetscCall(PetscViewerHDF5HasGroup(v, "/fclib_global", &has));
    *err = has ? "it holds a global problem (/fclib_global); only local problems (W, q, mu) are read"
               : "no /fclib_local group: not an FCLIB local problem";
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  std::vector<std::string> need = {"/fclib_local/spacedim", "/fclib_local/W/m",    "/fclib_local/W/n",
                                   "/fclib_local/W/nz",     "/fclib_local/W/nzmax", "/fclib_local/W/p",
                                   "/fclib_local/W/i",      "/fclib_local/W/x",    "/fclib_local/vectors/q",
                                   "/fclib_local/vectors/mu"};
  if (need_solution) need.insert(need.end(), {"/solution/r", "/solution/u"});
  if (need_guess) need.insert(need.end(), {"/guesses/number_of_guesses", "/guesses/1/r", "/guesses/1/u"});
  for (const std::string &d : need) {
    PetscCall(PetscViewerHDF5HasDataset(v, d.c_str(), &has));
    if (!has) {
      *err = "dataset " + d + " is missing";
      PetscFunctionReturn(PETSC_SUCCESS);
    }
  }
  std::vector<PetscInt> dim, m, n, nz, nzmax, ptr;
  PetscCall(LoadInts(v, "/fclib_local", "spacedim", &dim));
  PetscCall(LoadInts(v, "/fclib_local/W", "m", &m));
  PetscCall(LoadInts(v, "/fclib_local/W", "n", &n));
  PetscCall(LoadInts(v, "/fclib_local/W", "nz", &nz));
  PetscCall(LoadInts(v, "/fclib_local/W", "nzmax", &nzmax));
  if (dim.size() != 1 || m.size() != 1 || n.size() != 1 || nz.size() != 1 || nzmax.size() != 1) {
    *err = "spacedim, W/m, W/n, W/nz, W/nzmax must each hold one integer";
  } else if (dim[0] != 3) {
    *err = "spacedim is " + std::to_string(dim[0]) + ": not a 3D problem (only 3D is supported)";
  } else if (m[0] != n[0]) {
    *err = "W is " + std::to_string(m[0]) + " x " + std::to_string(n[0]) + ", not square";
  } else if (m[0] <= 0 || m[0] % 3) {
    *err = "W has " + std::to_string(m[0]) + " rows: not a positive multiple of 3 (3 per contact)";
  } else if (nz[0] != -2 && nz[0] != -1) {
    *err = "W/nz is " + std::to_string(nz[0]) + ": only compressed rows (-2) or columns (-1) are read";
  }
  if (!err->empty()) PetscFunctionReturn(PETSC_SUCCESS);
  *rows = m[0];
  PetscCall(LoadInts(v, "/fclib_local/W", "p", &ptr));
  if ((PetscInt)ptr.size() != m[0] + 1 || ptr[0] != 0 || ptr.back() > nzmax[0]) {
    *err = "W/p is not a compressed pointer array of " + std::to_string(m[0] + 1) + " entries within nzmax";
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  for (size_t k = 1; k < ptr.size(); k++)
    if (ptr[k] < ptr[k - 1]) {
      *err = "W/p decreases";
      PetscFunctionReturn(PETSC_SUCCESS);
    }
  PetscCall(PetscViewerHDF5HasGroup(v, "/fclib_local/V", &has));
  if (has) {
    *err = "it has V and R (equality constraints): not supported";
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscInt nq, nmu;
  PetscCall(DatasetSize(v, "/fclib_local/vectors", "q", &nq));
  PetscCall(DatasetSize(v, "/fclib_local/vectors", "mu", &nmu));
  if (nq != m[0] || nmu != m[0] / 3)
    *err = "q has " + std::to_string(nq) + " entries and mu " + std::to_string(nmu) + ", expected " +
           std::to_string(m[0]) + " and " + std::to_string(m[0] / 3);
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode FCLIBCheckFile(const char *path, bool need_solution, bool need_guess, PetscInt *rows,
                              std::string *err) {
  PetscInt m = -1;
  PetscFunctionBeginUser;
  err->clear();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    *err = "is a directory, not a file";
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) {
      *err = std::string("cannot open: ") + std::strerror(errno);
      PetscFunctionReturn(PETSC_SUCCESS);
    }
  }
  if (!IsHDF5(path)) {
    *err = "not an HDF5 file";
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscViewer v;
  PetscCall(PetscViewerHDF5Open(PETSC_COMM_SELF, path, FILE_MODE_READ, &v));
  PetscCall(CheckOpen(v, need_solution, need_guess, &m, err));
  if (rows) *rows = m;
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
