#include "io/checkpoint.hpp"

#include "io/crash_point.hpp"
#include "io/write_error.hpp"

#include <cerrno>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>

namespace delassus {

namespace {

constexpr char kMagic[8] = {'D', 'L', 'S', 'S', 'C', 'K', 'P', 'T'};
constexpr uint32_t kVersion = 3; // 2: FNV-1a offset basis corrected; 3: the header inside the checksum

struct Header {
  char magic[8];
  uint32_t version;
  uint32_t pad;
  uint64_t sequence;
  int64_t step;
  double t;
  uint64_t payload_bytes;
  uint64_t checksum;
};
static_assert(sizeof(Header) == 56);

// Over the header (its checksum field zero) and the payload: a flipped bit in the sequence
// number must not make the older slot look newer.
uint64_t SlotChecksum(Header h, const std::vector<char> &payload) {
  h.checksum = 0;
  return Fnv1a64(payload.data(), payload.size(), Fnv1a64(&h, sizeof h));
}

// The slot's temporary file until it is renamed into place: removed on every error path.
struct TmpFile {
  std::string path;
  int fd = -1;
  bool keep = false;
  ~TmpFile() {
    if (fd >= 0) ::close(fd);
    if (!keep) ::unlink(path.c_str());
  }
};

PetscErrorCode writeAll(int fd, const void *p, size_t n, const std::string &path) {
  PetscFunctionBeginUser;
  const char *c = static_cast<const char *>(p);
  while (n > 0) {
    const ssize_t k = ::write(fd, c, n);
    if (k < 0 && errno == EINTR) continue;
    PetscCheck(k > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "checkpoint: cannot write %s: %s", path.c_str(),
               WriteErrorText(k < 0 ? errno : ENOSPC).c_str());
    c += k;
    n -= (size_t)k;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Reads a slot file; returns false with a reason when it is missing or corrupt.
bool readSlot(const std::string &path, Header *h, std::vector<char> *payload, std::string *why) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    *why = "missing";
    return false;
  }
  FILE *f = std::fopen(path.c_str(), "rb");
  if (!f) {
    *why = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  const auto size = std::filesystem::file_size(path, ec);
  bool ok = !ec && size >= sizeof(Header) && std::fread(h, sizeof(Header), 1, f) == 1;
  if (!ok) *why = "shorter than its header";
  if (ok && (std::memcmp(h->magic, kMagic, 8) || h->version != kVersion)) {
    ok = false;
    *why = "bad magic or version";
  }
  if (ok && h->payload_bytes != size - sizeof(Header)) {
    ok = false;
    *why = "payload size " + std::to_string(size - sizeof(Header)) + " bytes, header says " +
           std::to_string(h->payload_bytes);
  }
  if (ok) {
    payload->resize(h->payload_bytes);
    ok = std::fread(payload->data(), 1, payload->size(), f) == payload->size();
    if (!ok) *why = "short read";
  }
  std::fclose(f);
  if (ok && SlotChecksum(*h, *payload) != h->checksum) {
    ok = false;
    *why = "checksum mismatch";
  }
  return ok;
}

} // namespace

PetscErrorCode ByteReader::need(size_t n) const {
  PetscFunctionBeginUser;
  PetscCheck(n <= n_ - off_, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: truncated (needs %zu more bytes at offset %zu of %zu)", what_.c_str(), n, off_, n_);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ByteReader::take(void *dst, size_t n) {
  PetscFunctionBeginUser;
  PetscCall(need(n));
  if (n) std::memcpy(dst, p_ + off_, n);
  off_ += n;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ByteReader::view(size_t n, const char **p) {
  PetscFunctionBeginUser;
  PetscCall(need(n));
  *p = p_ + off_;
  off_ += n;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ByteReader::getString(std::string *s) {
  uint64_t n = 0;
  const char *p = nullptr;
  PetscFunctionBeginUser;
  PetscCall(get(&n));
  PetscCall(view(n, &p));
  s->assign(p, n);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ByteReader::getPoints(Points *m) {
  uint64_t cols;
  PetscFunctionBeginUser;
  PetscCall(get(&cols));
  PetscCall(need(cols * 3 * sizeof(double)));
  m->resize(3, (Eigen::Index)cols);
  PetscCall(take(m->data(), cols * 3 * sizeof(double)));
  PetscFunctionReturn(PETSC_SUCCESS);
}

uint64_t Fnv1a64(const void *data, size_t n, uint64_t h) {
  const unsigned char *p = static_cast<const unsigned char *>(data);
  for (size_t k = 0; k < n; k++) {
    h ^= p[k];
    h *= 0x100000001b3ULL; // FNV prime
  }
  return h;
}

std::string CheckpointSlotPath(const std::string &dir, int slot) {
  return dir + "/slot-" + std::to_string(slot) + ".ckpt";
}

PetscErrorCode CheckpointWrite(const std::string &dir, uint64_t sequence, PetscInt step, double t,
                               const std::vector<char> &payload) {
  PetscFunctionBeginUser;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  PetscCheck(!ec, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "checkpoint: cannot create directory %s (-checkpoint_dir): %s",
             dir.c_str(), ec.message().c_str());
  const std::string path = CheckpointSlotPath(dir, (int)(sequence % 2)), tmp = path + ".tmp";
  Header h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kVersion;
  h.sequence = sequence;
  h.step = step;
  h.t = t;
  h.payload_bytes = payload.size();
  h.checksum = SlotChecksum(h, payload);
  // The slot being replaced is freed only by the rename: the new one needs room beside it.
  const long long need = (long long)(sizeof h + payload.size()), avail = FreeBytes(dir);
  PetscCheck(avail < 0 || avail >= need, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
             "checkpoint: no space left on device in %s (-checkpoint_dir): a slot needs %lld bytes, %lld are free",
             dir.c_str(), need, avail);
  TmpFile f{tmp};
  f.fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  PetscCheck(f.fd >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "checkpoint: cannot create %s: %s", tmp.c_str(),
             WriteErrorText(errno).c_str());
  PetscCall(writeAll(f.fd, &h, sizeof h, tmp));
  const size_t half = payload.size() / 2;
  PetscCall(writeAll(f.fd, payload.data(), half, tmp));
  CrashPoint(CrashAt::checkpoint, step);
  PetscCall(writeAll(f.fd, payload.data() + half, payload.size() - half, tmp));
  const int fd = f.fd;
  f.fd = -1;
  PetscCheck(::fsync(fd) == 0 && ::close(fd) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
             "checkpoint: cannot fsync/close %s: %s", tmp.c_str(), WriteErrorText(errno).c_str());
  PetscCheck(std::rename(tmp.c_str(), path.c_str()) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
             "checkpoint: cannot rename %s to %s: %s", tmp.c_str(), path.c_str(), std::strerror(errno));
  f.keep = true;
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    (void)::fsync(dfd); // makes the rename durable
    ::close(dfd);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CheckpointReadNewest(const std::string &dir, std::vector<char> *payload, uint64_t *sequence,
                                    PetscInt *step) {
  PetscFunctionBeginUser;
  Header h[2];
  std::vector<char> p[2];
  std::string why[2];
  bool ok[2];
  for (int s = 0; s < 2; s++) ok[s] = readSlot(CheckpointSlotPath(dir, s), &h[s], &p[s], &why[s]);
  PetscCheck(ok[0] || ok[1], PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN,
             "checkpoint: no valid slot in %s (-checkpoint_restart): %s: %s; %s: %s", dir.c_str(),
             CheckpointSlotPath(dir, 0).c_str(), why[0].c_str(), CheckpointSlotPath(dir, 1).c_str(),
             why[1].c_str());
  const int use = ok[0] && ok[1] ? (h[1].sequence > h[0].sequence ? 1 : 0) : (ok[0] ? 0 : 1);
  const int other = 1 - use;
  // Sequence s goes to slot s % 2, so from sequence 1 on both slots have been written: the
  // other one missing means it was removed, and it may have been the newer.
  if (!ok[other] && why[other] == "missing" && h[use].sequence >= 1)
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "WARNING checkpoint: %s is missing though the run wrote both slots; restarting from %s "
                          "(step %" PetscInt_FMT ", sequence %llu), which may not be the newest state\n",
                          CheckpointSlotPath(dir, other).c_str(), CheckpointSlotPath(dir, use).c_str(),
                          (PetscInt)h[use].step, (unsigned long long)h[use].sequence));
  if (!ok[other] && why[other] != "missing")
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "WARNING checkpoint: %s is corrupt (%s); falling back to %s (step %" PetscInt_FMT
                          ", sequence %llu)\n",
                          CheckpointSlotPath(dir, other).c_str(), why[other].c_str(),
                          CheckpointSlotPath(dir, use).c_str(), (PetscInt)h[use].step,
                          (unsigned long long)h[use].sequence));
  *payload = std::move(p[use]);
  *sequence = h[use].sequence;
  *step = (PetscInt)h[use].step;
  PetscFunctionReturn(PETSC_SUCCESS);
}

void WorldSave(const World &w, ByteWriter *o) {
  const Spheres &s = w.s;
  const PetscInt n = s.size();
  o->put<int64_t>(n);
  o->putPoints(s.x, n);
  o->putPoints(s.v, n);
  o->putPoints(s.w, n);
  o->putPoints(s.v_drive, n);
  o->putVector(std::vector<double>(s.radius.data(), s.radius.data() + n));
  o->putVector(s.kind);
  o->put<uint64_t>(w.planes.size());
  for (const Plane &p : w.planes) o->putVec3(p.point);
  o->put<int>(w.piston.active);
  o->put(w.piston.z);
  o->put(w.piston.vz);
  o->put(w.t);
  o->put<int64_t>(w.step);
  o->putVec3(w.par.gravity);
  const Contacts &c = w.c;
  const PetscInt nc = c.size();
  o->putVector(c.i);
  o->putVector(c.j);
  o->putVector(c.key);
  o->putPoints(c.n, nc);
  o->putPoints(c.t1, nc);
  o->putPoints(c.t2, nc);
  o->putVector(c.gap);
  o->putVector(c.mu);
  o->putPoints(c.r_world, nc);
}

PetscErrorCode WorldLoad(World *w, ByteReader *in) {
  int64_t n, step;
  uint64_t np;
  int active;
  std::vector<double> radius;
  std::vector<BodyKind> kind;
  Points x, v, om, vd;
  PetscFunctionBeginUser;
  Spheres &s = w->s;
  PetscCall(in->get(&n));
  PetscCheck(n == s.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP,
             "checkpoint has %lld spheres but this run built %" PetscInt_FMT
             "; restart with the options of the run that wrote it",
             (long long)n, s.size());
  PetscCall(in->getPoints(&x));
  PetscCall(in->getPoints(&v));
  PetscCall(in->getPoints(&om));
  PetscCall(in->getPoints(&vd));
  PetscCall(in->getVector(&radius));
  PetscCall(in->getVector(&kind));
  for (PetscInt b = 0; b < n; b++)
    PetscCheck(radius[b] == s.radius(b) && kind[b] == s.kind[b], PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP,
               "checkpoint: sphere %" PetscInt_FMT " has radius %.17g kind %d there but %.17g kind %d in this "
               "run (different seed or cell options?)",
               b, radius[b], (int)kind[b], s.radius(b), (int)s.kind[b]);
  s.x.leftCols(n) = x;
  s.v.leftCols(n) = v;
  s.w.leftCols(n) = om;
  s.v_drive.leftCols(n) = vd;
  PetscCall(in->get(&np));
  PetscCheck(np == w->planes.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP,
             "checkpoint has %llu planes but this run built %zu", (unsigned long long)np, w->planes.size());
  for (Plane &p : w->planes) PetscCall(in->getVec3(&p.point));
  PetscCall(in->get(&active));
  PetscCheck((bool)active == w->piston.active, PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP,
             "checkpoint and this run disagree on whether there is a piston");
  PetscCall(in->get(&w->piston.z));
  PetscCall(in->get(&w->piston.vz));
  PetscCall(in->get(&w->t));
  PetscCall(in->get(&step));
  w->step = (PetscInt)step;
  PetscCall(in->getVec3(&w->par.gravity));
  Contacts &c = w->c;
  PetscCall(in->getVector(&c.i));
  PetscCall(in->getVector(&c.j));
  PetscCall(in->getVector(&c.key));
  PetscCall(in->getPoints(&c.n));
  PetscCall(in->getPoints(&c.t1));
  PetscCall(in->getPoints(&c.t2));
  PetscCall(in->getVector(&c.gap));
  PetscCall(in->getVector(&c.mu));
  PetscCall(in->getPoints(&c.r_world));
  const size_t nc = c.i.size();
  PetscCheck(c.j.size() == nc && c.key.size() == nc && (size_t)c.n.cols() == nc && c.gap.size() == nc &&
                 c.mu.size() == nc && (size_t)c.r_world.cols() == nc,
             PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "checkpoint: inconsistent contact arrays");
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
