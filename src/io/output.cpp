#include "io/output.hpp"

#include "io/crash_point.hpp"
#include "io/h5util.hpp"
#include "io/write_error.hpp"

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

namespace delassus {

namespace {

// H5Fclose with objects still open (a group left by an error path) would keep the file open
// until H5_term_library, which then crashes writing to a full disk: closing the file closes all.
hid_t StrongCloseAccess() {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  return fapl;
}

} // namespace

Output::~Output() {
  if (file_ >= 0) (void)abort();
}

PetscErrorCode Output::setFromOptions(const std::string &case_name) {
  char dir[PETSC_MAX_PATH_LEN], name[256] = "run";
  PetscFunctionBeginUser;
  // A file whose last flush failed (a full disk) cannot be closed: HDF5 would try again at exit
  // and crash there (H5_term_library). abort() removes the file; the process ends without that.
  (void)H5dont_atexit();
  PetscCall(PetscSNPrintf(dir, sizeof(dir), "runs/%s", case_name.c_str()));
  PetscOptionsBegin(PETSC_COMM_WORLD, "output_", "Output options", "Output");
  PetscCall(PetscOptionsString("-dir", "Directory of the run's files", "Output", dir, dir, sizeof(dir), nullptr));
  PetscCall(PetscOptionsString("-name", "Base name of the HDF5/XDMF files", "Output", name, name, sizeof(name), nullptr));
  PetscCall(PetscOptionsInt("-snapshot_every", "Steps between particle snapshots (0: first and last only)",
                            "Output", every_, &every_, nullptr));
  PetscOptionsEnd();
  PetscCheck(every_ >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-output_snapshot_every must be >= 0, got %" PetscInt_FMT, every_);
  dir_ = dir;
  name_ = name;
  path_ = dir_ + "/" + name_ + ".h5";
  part_ = path_ + ".part";
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Output::open() {
  PetscFunctionBeginUser;
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  PetscCheck(!ec, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot create output directory %s: %s",
             dir_.c_str(), ec.message().c_str());
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); // every HDF5 call's result is checked here
  errno = 0;
  const H5Handle fapl(StrongCloseAccess());
  file_ = H5Fcreate(part_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  PetscCheck(file_ >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot create %s%s", part_.c_str(),
             errno ? (": " + WriteErrorText(errno)).c_str() : "");
  PetscCall(writeOptions());
  PetscCall(H5WriteAttrInt(file_, "complete", 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Output::writeOptions() {
  char *all;
  PetscFunctionBeginUser;
  if (H5Lexists(file_, "options", H5P_DEFAULT) > 0) H5Ldelete(file_, "options", H5P_DEFAULT);
  PetscCall(PetscOptionsGetAll(nullptr, &all));
  PetscCall(H5WriteString(file_, "options", all));
  PetscCall(PetscFree(all));
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {

// StepRecord member by member (its vector rules out a plain memcpy).
void putRecord(const StepRecord &r, ByteWriter *o) {
  o->put<int64_t>(r.step);
  for (double v : {r.t, r.lambda, r.piston_z, r.piston_vz, r.kinetic}) o->put(v);
  for (PetscInt v : {r.n_contacts, r.n_closed, r.fc_iterations}) o->put<int64_t>(v);
  o->put(r.fc_residual);
  o->put(r.fc_reason);
  for (double v : {r.seconds_detect, r.seconds_assemble, r.seconds_solve, r.seconds_update, r.seconds_total})
    o->put(v);
  o->putVector(r.plane_force);
  o->put(r.piston_force);
}

PetscErrorCode getRecord(ByteReader *in, StepRecord *r) {
  int64_t i64[4];
  PetscFunctionBeginUser;
  PetscCall(in->get(&i64[0]));
  r->step = (PetscInt)i64[0];
  for (double *v : {&r->t, &r->lambda, &r->piston_z, &r->piston_vz, &r->kinetic}) PetscCall(in->get(v));
  for (int k = 1; k < 4; k++) PetscCall(in->get(&i64[k]));
  r->n_contacts = (PetscInt)i64[1], r->n_closed = (PetscInt)i64[2], r->fc_iterations = (PetscInt)i64[3];
  PetscCall(in->get(&r->fc_residual));
  PetscCall(in->get(&r->fc_reason));
  for (double *v : {&r->seconds_detect, &r->seconds_assemble, &r->seconds_solve, &r->seconds_update,
                    &r->seconds_total})
    PetscCall(in->get(v));
  PetscCall(in->getVector(&r->plane_force));
  PetscCall(in->get(&r->piston_force));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode Output::saveState(ByteWriter *o) {
  PetscFunctionBeginUser;
  PetscCheck(file_ >= 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Output::saveState: the output file is not open");
  o->put<uint64_t>(ts_.size());
  for (const StepRecord &r : ts_) putRecord(r, o);
  o->put<uint64_t>(extra_.size());
  for (const auto &[name, v] : extra_) {
    o->putString(name);
    o->putVector(v);
  }
  o->put<uint64_t>(snaps_.size());
  for (const Snap &sn : snaps_) {
    o->put(sn.t);
    o->put<int64_t>(sn.n);
  }
  o->put<int64_t>(last_snapshot_step_);
  o->put<uint64_t>(nplanes_);
  // The partial file as it is on disk after a flush: snapshots and fields written so far.
  PetscCall(H5Flush(file_));
  std::ifstream f(part_, std::ios::binary);
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "cannot read %s for the checkpoint", part_.c_str());
  std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  o->putVector(bytes);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Output::loadState(ByteReader *in) {
  uint64_t n;
  int64_t i64;
  PetscFunctionBeginUser;
  PetscCall(in->get(&n));
  ts_.resize(n);
  for (StepRecord &r : ts_) PetscCall(getRecord(in, &r));
  PetscCall(in->get(&n));
  extra_.clear();
  for (uint64_t k = 0; k < n; k++) {
    std::string name;
    PetscCall(in->getString(&name));
    PetscCall(in->getVector(&extra_[name]));
  }
  PetscCall(in->get(&n));
  snaps_.resize(n);
  for (Snap &sn : snaps_) {
    PetscCall(in->get(&sn.t));
    PetscCall(in->get(&i64));
    sn.n = (PetscInt)i64;
  }
  PetscCall(in->get(&i64));
  last_snapshot_step_ = (PetscInt)i64;
  PetscCall(in->get(&n));
  nplanes_ = n;
  std::vector<char> bytes;
  PetscCall(in->getVector(&bytes));
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  PetscCheck(!ec, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot create output directory %s: %s", dir_.c_str(),
             ec.message().c_str());
  {
    std::ofstream f(part_, std::ios::binary | std::ios::trunc);
    errno = 0;
    f.write(bytes.data(), (std::streamsize)bytes.size());
    f.flush();
    PetscCheck(f.good(), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s: %s", part_.c_str(),
               WriteErrorText(errno ? errno : EIO).c_str());
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const H5Handle fapl(StrongCloseAccess());
  file_ = H5Fopen(part_.c_str(), H5F_ACC_RDWR, fapl);
  PetscCheck(file_ >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot reopen %s restored from the checkpoint",
             part_.c_str());
  PetscCall(writeOptions());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Output::record(const StepRecord &rec) {
  PetscFunctionBeginUser;
  ts_.push_back(rec);
  nplanes_ = rec.plane_force.size() / 3;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Output::snapshot(const World &w, double lambda, bool force) {
  PetscFunctionBeginUser;
  if (!snapshotDue(w.step, force)) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscLogEventBegin(Stepper::ev_output, 0, 0, 0, 0));
  const PetscInt n = w.s.size(), k = (PetscInt)snaps_.size();
  H5Handle g;
  PetscCall(H5RequireGroup(file_, ("snapshots/" + std::to_string(k)).c_str(), g.out()));
  PetscCall(H5WriteAttrDouble(g, "t", w.t));
  PetscCall(H5WriteAttrDouble(g, "lambda", lambda));
  PetscCall(H5WriteAttrInt(g, "step", w.step));
  const hsize_t N = (hsize_t)n;
  // Eigen's 3xN column-major storage is exactly an (N,3) row-major array.
  PetscCall(H5WriteDoubles(g, "x", {N, 3}, w.s.x.data()));
  CrashPoint(CrashAt::output, w.step);
  PetscCall(H5WriteDoubles(g, "v", {N, 3}, w.s.v.data()));
  PetscCall(H5WriteDoubles(g, "omega", {N, 3}, w.s.w.data()));
  PetscCall(H5WriteDoubles(g, "radius", {N}, w.s.radius.data()));
  std::vector<int> kind(n);
  for (PetscInt b = 0; b < n; b++) kind[b] = (int)w.s.kind[b];
  PetscCall(H5WriteInts(g, "kind", {N}, kind.data()));
  // Contacts: body pair, normal, world impulse (on body j), gap.
  const Contacts &c = w.c;
  const hsize_t nc = (hsize_t)c.size();
  std::vector<int> pair(2 * nc);
  for (hsize_t a = 0; a < nc; a++) pair[2 * a] = (int)c.i[a], pair[2 * a + 1] = (int)c.j[a];
  H5Handle gc;
  PetscCall(H5CreateGroup(g, "contacts", gc.out()));
  PetscCall(H5WriteInts(gc, "pair", {nc, 2}, pair.data()));
  PetscCall(H5WriteDoubles(gc, "normal", {nc, 3}, c.n.data()));
  PetscCall(H5WriteDoubles(gc, "impulse", {nc, 3}, c.r_world.data()));
  PetscCall(H5WriteDoubles(gc, "gap", {nc}, c.gap.data()));
  snaps_.push_back({w.t, n});
  last_snapshot_step_ = w.step;
  PetscCall(H5Flush(file_)); // a full disk is found here, not after the whole run
  PetscCall(PetscLogEventEnd(Stepper::ev_output, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

void Output::recordExtra(const std::string &name, double v) {
  std::vector<double> &series = extra_[name];
  if (series.size() < ts_.size()) series.resize(ts_.size(), std::numeric_limits<double>::quiet_NaN());
  series.push_back(v);
}

PetscErrorCode Output::close() {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Stepper::ev_output, 0, 0, 0, 0));
  H5Handle g;
  PetscCall(H5RequireGroup(file_, "timeseries", g.out()));
  const hsize_t m = ts_.size();
  auto series = [&](const char *name, auto get) -> PetscErrorCode {
    std::vector<double> v(m);
    for (hsize_t k = 0; k < m; k++) v[k] = (double)get(ts_[k]);
    return H5WriteDoubles(g, name, {m}, v.data());
  };
  auto int_series = [&](const char *name, auto get) -> PetscErrorCode {
    std::vector<int> v(m);
    for (hsize_t k = 0; k < m; k++) v[k] = (int)get(ts_[k]);
    return H5WriteInts(g, name, {m}, v.data());
  };
  PetscCall(int_series("step", [](const StepRecord &r) { return r.step; }));
  PetscCall(int_series("n_contacts", [](const StepRecord &r) { return r.n_contacts; }));
  PetscCall(int_series("n_closed", [](const StepRecord &r) { return r.n_closed; }));
  PetscCall(int_series("fc_iterations", [](const StepRecord &r) { return r.fc_iterations; }));
  PetscCall(int_series("fc_reason", [](const StepRecord &r) { return r.fc_reason; }));
  PetscCall(series("t", [](const StepRecord &r) { return r.t; }));
  PetscCall(series("lambda", [](const StepRecord &r) { return r.lambda; }));
  PetscCall(series("piston_z", [](const StepRecord &r) { return r.piston_z; }));
  PetscCall(series("piston_vz", [](const StepRecord &r) { return r.piston_vz; }));
  PetscCall(series("piston_force", [](const StepRecord &r) { return r.piston_force; }));
  PetscCall(series("kinetic_energy", [](const StepRecord &r) { return r.kinetic; }));
  PetscCall(series("fc_residual", [](const StepRecord &r) { return r.fc_residual; }));
  PetscCall(series("seconds_detect", [](const StepRecord &r) { return r.seconds_detect; }));
  PetscCall(series("seconds_assemble", [](const StepRecord &r) { return r.seconds_assemble; }));
  PetscCall(series("seconds_solve", [](const StepRecord &r) { return r.seconds_solve; }));
  PetscCall(series("seconds_update", [](const StepRecord &r) { return r.seconds_update; }));
  PetscCall(series("seconds_total", [](const StepRecord &r) { return r.seconds_total; }));
  {
    std::vector<double> pf(m * nplanes_ * 3);
    for (hsize_t k = 0; k < m; k++)
      for (size_t d = 0; d < 3 * nplanes_; d++) pf[k * 3 * nplanes_ + d] = ts_[k].plane_force[d];
    PetscCall(H5WriteDoubles(g, "plane_force", {m, (hsize_t)nplanes_, 3}, pf.data()));
  }
  for (auto &[name, v] : extra_) {
    if (v.size() < m) v.resize(m, std::numeric_limits<double>::quiet_NaN());
    // One group per path component (H5Lexists wants each parent to exist).
    hid_t loc = g;
    size_t at = 0;
    for (size_t slash; (slash = name.find('/', at)) != std::string::npos; at = slash + 1) {
      hid_t sub;
      PetscCall(H5RequireGroup(loc, name.substr(at, slash - at).c_str(), &sub));
      if (loc != g) H5Gclose(loc);
      loc = sub;
    }
    PetscCall(H5WriteDoubles(loc, name.c_str() + at, {v.size()}, v.data()));
    if (loc != g) H5Gclose(loc);
  }
  CrashPoint(CrashAt::close, 0);
  PetscCall(H5WriteAttrInt(file_, "complete", 1));
  PetscCall(H5Flush(file_));
  errno = 0;
  std::error_code ec_ignored;
  const herr_t closed = H5Fclose(file_);
  file_ = -1;
  if (closed < 0) std::filesystem::remove(part_, ec_ignored);
  PetscCheck(closed >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot close %s%s", part_.c_str(),
             errno ? (": " + WriteErrorText(errno)).c_str() : "");
  std::error_code ec;
  std::filesystem::rename(part_, path_, ec);
  PetscCheck(!ec, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s to %s: %s", part_.c_str(),
             path_.c_str(), ec.message().c_str());
  PetscCall(writeXdmf());
  PetscCall(PetscLogEventEnd(Stepper::ev_output, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Output::abort() {
  PetscFunctionBeginUser;
  if (file_ >= 0) H5Fclose(file_);
  file_ = -1;
  std::error_code ec;
  std::filesystem::remove(part_, ec);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Output::writeXdmf() const {
  PetscFunctionBeginUser;
  const std::string xpath = dir_ + "/" + name_ + ".xdmf", tmp = xpath + ".part";
  const std::string h5 = name_ + ".h5";
  {
    std::ofstream f(tmp);
    PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot create %s", tmp.c_str());
    f << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"spheres\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (size_t k = 0; k < snaps_.size(); k++) {
      const std::string g = h5 + ":/snapshots/" + std::to_string(k) + "/";
      const PetscInt n = snaps_[k].n;
      auto item = [&](const char *ds, int comps, const char *type, int prec) {
        f << "     <DataItem Dimensions=\"" << n << (comps > 1 ? " " + std::to_string(comps) : "")
          << "\" NumberType=\"" << type << "\" Precision=\"" << prec << "\" Format=\"HDF\">" << g << ds
          << "</DataItem>\n";
      };
      auto attr = [&](const char *name, const char *ds, int comps, const char *type, int prec) {
        f << "    <Attribute Name=\"" << name << "\" AttributeType=\"" << (comps == 3 ? "Vector" : "Scalar")
          << "\" Center=\"Node\">\n";
        item(ds, comps, type, prec);
        f << "    </Attribute>\n";
      };
      f << "   <Grid Name=\"snapshot_" << k << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << snaps_[k].t << "\"/>\n"
        << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
        << "    <Geometry GeometryType=\"XYZ\">\n";
      item("x", 3, "Float", 8);
      f << "    </Geometry>\n";
      attr("radius", "radius", 1, "Float", 8);
      attr("velocity", "v", 3, "Float", 8);
      attr("omega", "omega", 3, "Float", 8);
      attr("kind", "kind", 1, "Int", 4);
      f << "   </Grid>\n";
    }
    f << "  </Grid>\n </Domain>\n</Xdmf>\n";
    PetscCheck(f.good(), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s", tmp.c_str());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, xpath, ec);
  PetscCheck(!ec, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s: %s", tmp.c_str(), ec.message().c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
