// FCLIBCheckFile: validates an FCLIB file with plain HDF5 calls, its error stack silenced,
// before libfclib reads it: libfclib exit()s on a missing dataset, and it reads as many
// entries as the sizes stored beside an array say (nzmax, n), past a shorter one.
#include "solvers/fclib/fclib_io.hpp"

#include <hdf5.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>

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

// One open file; each method returns false with err set at the first problem, naming the
// dataset.
class Checker {
public:
  explicit Checker(hid_t f) : f_(f) {}
  std::string err;

  // Every group on the way must exist before H5Lexists may be asked about the next one.
  bool has(const std::string &path) const {
    for (size_t at = path.find('/', 1);; at = path.find('/', at + 1)) {
      const std::string head = at == std::string::npos ? path : path.substr(0, at);
      if (H5Lexists(f_, head.c_str(), H5P_DEFAULT) <= 0) return false;
      if (at == std::string::npos) return H5Oexists_by_name(f_, path.c_str(), H5P_DEFAULT) > 0;
    }
  }

  // A one-dimensional dataset (or a scalar, as one entry) read whole, converted to T.
  template <class T> bool read(const std::string &path, std::vector<T> *out) {
    const hid_t d = H5Dopen2(f_, path.c_str(), H5P_DEFAULT);
    if (d < 0) return fail("dataset " + path + " cannot be opened (damaged file?)");
    const hid_t s = H5Dget_space(d);
    const int rank = s < 0 ? -1 : H5Sget_simple_extent_ndims(s);
    hsize_t dims[H5S_MAX_RANK] = {0};
    if (rank > 0) H5Sget_simple_extent_dims(s, dims, nullptr);
    bool ok = rank == 0 || rank == 1;
    if (!ok) {
      std::string shape;
      for (int k = 0; k < rank; k++) shape += (k ? ", " : "") + std::to_string(dims[k]);
      err = "dataset " + path + " has shape (" + shape + "); expected a one-dimensional array";
    } else {
      out->resize(rank == 0 ? 1 : dims[0]);
      const hid_t type = std::is_integral_v<T> ? H5T_NATIVE_LLONG : H5T_NATIVE_DOUBLE;
      ok = out->empty() || H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out->data()) >= 0;
      if (!ok) err = "dataset " + path + " cannot be read (truncated or damaged file)";
    }
    if (s >= 0) H5Sclose(s);
    H5Dclose(d);
    return ok;
  }

  bool scalar(const std::string &path, long long *v) {
    std::vector<long long> a;
    if (!read(path, &a)) return false;
    if (a.size() != 1) return fail("dataset " + path + " holds " + std::to_string(a.size()) + " values; expected one integer");
    *v = a[0];
    return true;
  }

  template <class T> bool length(const std::string &path, const std::vector<T> &a, size_t n, const std::string &what) {
    if (a.size() == n) return true;
    return fail("dataset " + path + " has " + std::to_string(a.size()) + " entries; expected " + what + " = " +
                std::to_string(n));
  }

  bool finite(const std::string &path, const std::vector<double> &a, size_t n, bool nonnegative = false) {
    for (size_t k = 0; k < n; k++) {
      if (!std::isfinite(a[k])) return fail("dataset " + path + " entry " + std::to_string(k) + " is not finite (" + std::to_string(a[k]) + ")");
      if (nonnegative && a[k] < 0)
        return fail("dataset " + path + " entry " + std::to_string(k) + " is " + std::to_string(a[k]) + "; expected >= 0");
    }
    return true;
  }

  // A vector of n finite reals.
  bool vector(const std::string &path, size_t n, const std::string &what, bool nonnegative = false) {
    std::vector<double> a;
    return read(path, &a) && length(path, a, n, what) && finite(path, a, n, nonnegative);
  }

  bool fail(const std::string &why) {
    err = why;
    return false;
  }

private:
  hid_t f_;
};

// The checks proper; *rows is the number of rows of W once they pass.
bool CheckLocal(Checker &c, bool need_solution, bool need_guess, long long *rows) {
  if (!c.has("/fclib_local"))
    return c.fail(c.has("/fclib_global") ? "it holds a global problem (/fclib_global); only local problems (W, q, mu) are read"
                                         : "no /fclib_local group: not an FCLIB local problem");
  std::vector<std::string> need = {"/fclib_local/spacedim", "/fclib_local/W/m",    "/fclib_local/W/n",
                                   "/fclib_local/W/nz",     "/fclib_local/W/nzmax", "/fclib_local/W/p",
                                   "/fclib_local/W/i",      "/fclib_local/W/x",    "/fclib_local/vectors/q",
                                   "/fclib_local/vectors/mu"};
  if (need_solution) need.insert(need.end(), {"/solution/r", "/solution/u"});
  if (need_guess) need.insert(need.end(), {"/guesses/number_of_guesses", "/guesses/1/r", "/guesses/1/u"});
  for (const std::string &d : need)
    if (!c.has(d)) return c.fail("dataset " + d + " is missing");
  if (c.has("/fclib_local/V")) return c.fail("it has V and R (equality constraints): not supported");
  long long dim, m, n, nz, nzmax;
  if (!c.scalar("/fclib_local/spacedim", &dim) || !c.scalar("/fclib_local/W/m", &m) ||
      !c.scalar("/fclib_local/W/n", &n) || !c.scalar("/fclib_local/W/nz", &nz) ||
      !c.scalar("/fclib_local/W/nzmax", &nzmax))
    return false;
  if (dim != 3) return c.fail("spacedim is " + std::to_string(dim) + ": not a 3D problem (only 3D is supported)");
  if (m != n) return c.fail("W is " + std::to_string(m) + " x " + std::to_string(n) + ", not square");
  if (m <= 0 || m % 3)
    return c.fail("W has " + std::to_string(m) + " rows (/fclib_local/W/m): not a positive multiple of 3 (3 per contact)");
  if (nz != -2 && nz != -1)
    return c.fail("/fclib_local/W/nz is " + std::to_string(nz) + ": only compressed rows (-2) or columns (-1) are read");
  if (nzmax < 0) return c.fail("/fclib_local/W/nzmax is " + std::to_string(nzmax) + "; expected >= 0");
  std::vector<long long> p, idx;
  std::vector<double> x;
  if (!c.read("/fclib_local/W/p", &p) || !c.length("/fclib_local/W/p", p, m + 1, "W/m + 1")) return false;
  if (p[0] != 0) return c.fail("dataset /fclib_local/W/p starts at " + std::to_string(p[0]) + "; expected 0");
  for (size_t k = 1; k < p.size(); k++)
    if (p[k] < p[k - 1]) return c.fail("dataset /fclib_local/W/p decreases at entry " + std::to_string(k));
  if (p[m] > nzmax)
    return c.fail("dataset /fclib_local/W/p ends at " + std::to_string(p[m]) + ", beyond nzmax = " + std::to_string(nzmax));
  if (!c.read("/fclib_local/W/i", &idx) || !c.length("/fclib_local/W/i", idx, nzmax, "W/nzmax") ||
      !c.read("/fclib_local/W/x", &x) || !c.length("/fclib_local/W/x", x, nzmax, "W/nzmax"))
    return false;
  for (long long k = 0; k < p[m]; k++)
    if (idx[k] < 0 || idx[k] >= m)
      return c.fail("dataset /fclib_local/W/i entry " + std::to_string(k) + " is " + std::to_string(idx[k]) +
                    "; expected an index in [0, " + std::to_string(m) + ")");
  if (!c.finite("/fclib_local/W/x", x, p[m])) return false;
  if (!c.vector("/fclib_local/vectors/q", m, "W/m") ||
      !c.vector("/fclib_local/vectors/mu", m / 3, "W/m / 3 contacts", true))
    return false;
  if (need_solution && (!c.vector("/solution/r", m, "W/m") || !c.vector("/solution/u", m, "W/m"))) return false;
  if (need_guess) {
    long long ng;
    if (!c.scalar("/guesses/number_of_guesses", &ng)) return false;
    if (ng < 1) return c.fail("/guesses/number_of_guesses is " + std::to_string(ng) + "; expected >= 1");
    if (!c.vector("/guesses/1/r", m, "W/m") || !c.vector("/guesses/1/u", m, "W/m")) return false;
  }
  *rows = m;
  return true;
}

} // namespace

PetscErrorCode FCLIBCheckFile(const char *path, bool need_solution, bool need_guess, PetscInt *rows,
                              std::string *err) {
  PetscFunctionBeginUser;
  err->clear();
  if (rows) *rows = -1;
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
  // HDF5's own stack would print a page per failed call: each failure becomes *err instead.
  H5E_auto2_t old_func;
  void *old_data;
  H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) {
    *err = "HDF5 cannot open it (truncated or damaged file)";
  } else {
    Checker c(f);
    long long m = -1;
    if (!CheckLocal(c, need_solution, need_guess, &m)) *err = c.err;
    else if (rows) *rows = (PetscInt)m;
    H5Fclose(f);
  }
  H5Eset_auto2(H5E_DEFAULT, old_func, old_data);
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
