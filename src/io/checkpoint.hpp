// Checkpoint and restart (DESIGN.md section 5). A checkpoint is one binary file per slot,
// <dir>/slot-0.ckpt and <dir>/slot-1.ckpt, used alternately. Each is written to a .tmp file,
// fsynced, renamed over the slot and the directory fsynced, so a kill at any moment leaves the
// other slot intact. Layout (native byte order, x86-64 little endian):
//   magic "DLSSCKPT" | u32 version | u64 sequence | i64 step | f64 t | u64 payload bytes |
//   u64 FNV-1a-64 of the payload | payload
// The payload is a sequence of sections written with ByteWriter (world, run, output, case).
//
// Own binary rather than HDF5: doubles round-trip byte for byte, one checksum covers the whole
// payload (HDF5 has none per file), and the run's open HDF5 output file can be embedded as
// raw bytes without a second HDF5 handle on it.
#pragma once

#include "engine/world.hpp"

#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace delassus {

class ByteWriter {
public:
  template <class T> void put(const T &v) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&v, sizeof(T));
  }
  template <class T> void putVector(const std::vector<T> &v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<uint64_t>(v.size());
    append(v.data(), v.size() * sizeof(T));
  }
  void putVec3(const Vec3 &v) { append(v.data(), 3 * sizeof(double)); }
  void putString(const std::string &s) {
    put<uint64_t>(s.size());
    append(s.data(), s.size());
  }
  // The first cols columns of a 3 x n matrix.
  void putPoints(const Points &m, Eigen::Index cols) {
    put<uint64_t>((uint64_t)cols);
    append(m.data(), sizeof(double) * 3 * (size_t)cols);
  }
  void append(const void *p, size_t n) {
    const char *c = static_cast<const char *>(p);
    buf_.insert(buf_.end(), c, c + n);
  }
  std::vector<char> &bytes() { return buf_; }

private:
  std::vector<char> buf_;
};

// Reads what ByteWriter wrote; every read is bounds-checked (a short payload is an error
// naming the section, never a crash).
class ByteReader {
public:
  ByteReader(const char *data, size_t n, std::string what) : p_(data), n_(n), what_(std::move(what)) {}
  explicit ByteReader(const std::vector<char> &v, std::string what = "checkpoint")
      : ByteReader(v.data(), v.size(), std::move(what)) {}
  template <class T> PetscErrorCode get(T *v) {
    static_assert(std::is_trivially_copyable_v<T>);
    return take(v, sizeof(T));
  }
  template <class T> PetscErrorCode getVector(std::vector<T> *v) {
    uint64_t n;
    PetscFunctionBeginUser;
    PetscCall(get(&n));
    PetscCall(need(n * sizeof(T)));
    v->resize(n);
    PetscCall(take(v->data(), n * sizeof(T)));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscErrorCode getVec3(Vec3 *v) { return take(v->data(), 3 * sizeof(double)); }
  PetscErrorCode getString(std::string *s);
  PetscErrorCode getPoints(Points *m);
  PetscErrorCode take(void *dst, size_t n);
  PetscErrorCode need(size_t n) const;
  // A view of the next n bytes (advances).
  PetscErrorCode view(size_t n, const char **p);
  size_t left() const { return n_ - off_; }

private:
  const char *p_;
  size_t n_, off_ = 0;
  std::string what_;
};

// FNV-1a 64; h continues an earlier hash (default: the offset basis).
uint64_t Fnv1a64(const void *data, size_t n, uint64_t h = 0xcbf29ce484222325ULL);

// Writes payload to the slot (sequence % 2) of dir, atomically (tmp, fsync, rename, fsync dir);
// errors when the file system lacks the room, and leaves no .tmp behind on any error.
PetscErrorCode CheckpointWrite(const std::string &dir, uint64_t sequence, PetscInt step, double t,
                               const std::vector<char> &payload);
// Reads the newest valid slot of dir. When a slot exists but is corrupt (bad magic, size or
// checksum over header and payload) or missing after both were written, it prints a WARNING
// naming the file and the slot used instead; errors when no slot is valid.
PetscErrorCode CheckpointReadNewest(const std::string &dir, std::vector<char> *payload, uint64_t *sequence,
                                    PetscInt *step);
std::string CheckpointSlotPath(const std::string &dir, int slot);

// The world's state (positions, velocities, planes' points, piston z and v_z, contacts with
// their impulses, t, step, gravity). Parameters (radii, masses, dt, forces) come from the
// options and the case's build(); WorldLoad checks that the built bodies match the saved ones.
void WorldSave(const World &w, ByteWriter *out);
PetscErrorCode WorldLoad(World *w, ByteReader *in);

} // namespace delassus
