#include "cases/split_bottom/fields.hpp"

#include "io/h5util.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace delassus {

PetscErrorCode FieldAccumulator::reduce(MPI_Comm comm) {
  PetscFunctionBeginUser;
  for (std::vector<double> *a : {&M_, &P_, &K_, &S_})
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, a->data(), (PetscMPIInt)a->size(), MPI_DOUBLE, MPI_SUM, comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FieldAccumulator::collect(MPI_Comm comm) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  for (std::vector<double> *a : {&M_, &P_, &K_, &S_}) {
    PetscCallMPI(MPI_Reduce(rank == 0 ? MPI_IN_PLACE : a->data(), a->data(), (PetscMPIInt)a->size(), MPI_DOUBLE,
                            MPI_SUM, 0, comm));
    if (rank != 0) std::fill(a->begin(), a->end(), 0.0);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

void FieldAccumulator::setGrid(const FieldGrid &g) {
  g_ = g;
  reset();
}

void FieldAccumulator::reset() {
  const size_t n = (size_t)g_.cells();
  M_.assign(n, 0.0);
  P_.assign(3 * n, 0.0);
  K_.assign(9 * n, 0.0);
  S_.assign(9 * n, 0.0);
  T_ = 0;
  steps_ = 0;
}

// Calls f(cell, fraction) for each piece of the segment A -> B cut by the grid lines; a
// segment that projects to a point goes whole to its cell.
template <class F> void FieldAccumulator::splitSegment(double ax, double az, double bx, double bz, F &&f) {
  auto cellOf = [&](double x, double z) {
    const double fx = std::floor((x - g_.x0) / g_.dx), fz = std::floor((z - g_.z0) / g_.dz);
    if (fx < 0 || fz < 0 || fx >= g_.nx || fz >= g_.nz) return -1;
    return (int)fz * g_.nx + (int)fx;
  };
  cuts_.clear();
  cuts_.push_back(0);
  auto addCuts = [&](double a, double b, double o, double h) {
    if (a == b) return;
    const double lo = std::min(a, b), hi = std::max(a, b);
    for (double k = std::floor((lo - o) / h) + 1; o + k * h < hi; k++) cuts_.push_back((o + k * h - a) / (b - a));
  };
  addCuts(ax, bx, g_.x0, g_.dx);
  addCuts(az, bz, g_.z0, g_.dz);
  cuts_.push_back(1);
  std::sort(cuts_.begin(), cuts_.end());
  for (size_t k = 0; k + 1 < cuts_.size(); k++) {
    const double s0 = cuts_[k], s1 = cuts_[k + 1];
    if (s1 <= s0 && cuts_.size() > 2) continue;
    const double sm = 0.5 * (s0 + s1);
    const int c = cellOf(ax + sm * (bx - ax), az + sm * (bz - az));
    if (c >= 0) f(c, cuts_.size() > 2 ? s1 - s0 : 1.0);
  }
}

void FieldAccumulator::addStep(const World &w, PetscInt grains) {
  const Spheres &s = w.s;
  const PetscInt n = s.size();
  const double dt = w.par.dt;
  T_ += dt;
  steps_++;
  for (PetscInt b = 0; b < (grains < 0 ? n : grains); b++) {
    if (s.kind[b] != BodyKind::mobile) continue;
    const double x = s.x(0, b), z = s.x(2, b);
    const double fx = std::floor((x - g_.x0) / g_.dx), fz = std::floor((z - g_.z0) / g_.dz);
    if (fx < 0 || fz < 0 || fx >= g_.nx || fz >= g_.nz) continue;
    const size_t c = (size_t)fz * g_.nx + (size_t)fx;
    const double m = 1 / s.invm(b);
    const Vec3 v = s.v.col(b);
    M_[c] += m * dt;
    for (int a = 0; a < 3; a++) {
      P_[3 * c + a] += m * v(a) * dt;
      for (int d = 0; d < 3; d++) K_[9 * c + 3 * a + d] += m * v(a) * v(d) * dt;
    }
  }
  const Contacts &ct = w.c;
  for (PetscInt k = 0; k < ct.size(); k++) {
    const Vec3 r = ct.r_world.col(k);
    if (r.squaredNorm() == 0) continue;
    const PetscInt i = ct.i[k], j = ct.j[k];
    const double ri = i < n ? s.radius(i) : 0.0;
    const Vec3 l = (ri + s.radius(j) + ct.gap[k]) * ct.n.col(k);
    const Vec3 xb = s.x.col(j);
    const Mat3 lr = l * r.transpose();
    splitSegment(xb.x() - l.x(), xb.z() - l.z(), xb.x(), xb.z(), [&](int c, double frac) {
      for (int a = 0; a < 3; a++)
        for (int d = 0; d < 3; d++) S_[9 * (size_t)c + 3 * a + d] += frac * lr(a, d);
    });
  }
}

PetscErrorCode FieldAccumulator::writeGrid(hid_t fields) const {
  PetscFunctionBeginUser;
  if (H5Lexists(fields, "x", H5P_DEFAULT) > 0) PetscFunctionReturn(PETSC_SUCCESS);
  std::vector<double> x(g_.nx), z(g_.nz);
  for (int i = 0; i < g_.nx; i++) x[i] = g_.x0 + (i + 0.5) * g_.dx;
  for (int k = 0; k < g_.nz; k++) z[k] = g_.z0 + (k + 0.5) * g_.dz;
  PetscCall(H5WriteDoubles(fields, "x", {(hsize_t)g_.nx}, x.data()));
  PetscCall(H5WriteDoubles(fields, "z", {(hsize_t)g_.nz}, z.data()));
  PetscCall(H5WriteAttrDouble(fields, "dx", g_.dx));
  PetscCall(H5WriteAttrDouble(fields, "dz", g_.dz));
  PetscFunctionReturn(PETSC_SUCCESS);
}

void FieldAccumulator::result(FieldWindow *r) const {
  const size_t n = (size_t)g_.cells();
  const double V = g_.cellVolume(), nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> &mass = r->mass, &v = r->v, &sc = r->sigma_contact, &sk = r->sigma_kinetic, &st = r->sigma;
  mass.resize(n), v.resize(3 * n), sc.resize(9 * n), sk.resize(9 * n), st.resize(9 * n);
  for (size_t c = 0; c < n; c++) {
    mass[c] = M_[c] / T_;
    for (int a = 0; a < 3; a++) v[3 * c + a] = M_[c] > 0 ? P_[3 * c + a] / M_[c] : nan;
    for (int e = 0; e < 9; e++) {
      const int a = e / 3, d = e % 3;
      sc[9 * c + e] = S_[9 * c + e] / (V * T_);
      sk[9 * c + e] = M_[c] > 0 ? (K_[9 * c + e] - P_[3 * c + a] * P_[3 * c + d] / M_[c]) / (V * T_) : 0.0;
      st[9 * c + e] = sc[9 * c + e] + sk[9 * c + e];
    }
  }
}

PetscErrorCode FieldAccumulator::writeWindow(hid_t fields, int k, double lambda_begin, double lambda_end) const {
  PetscFunctionBeginUser;
  PetscCheck(T_ > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "fields: window %d has no steps", k);
  FieldWindow r;
  result(&r);
  const double V = g_.cellVolume();
  hid_t g;
  PetscCall(H5CreateGroup(fields, ("window_" + std::to_string(k)).c_str(), &g));
  const hsize_t nz = (hsize_t)g_.nz, nx = (hsize_t)g_.nx;
  PetscCall(H5WriteDoubles(g, "mass", {nz, nx}, r.mass.data()));
  PetscCall(H5WriteDoubles(g, "v", {nz, nx, 3}, r.v.data()));
  PetscCall(H5WriteDoubles(g, "sigma", {nz, nx, 3, 3}, r.sigma.data()));
  PetscCall(H5WriteDoubles(g, "sigma_contact", {nz, nx, 3, 3}, r.sigma_contact.data()));
  PetscCall(H5WriteDoubles(g, "sigma_kinetic", {nz, nx, 3, 3}, r.sigma_kinetic.data()));
  PetscCall(H5WriteAttrDouble(g, "lambda_begin", lambda_begin));
  PetscCall(H5WriteAttrDouble(g, "lambda_end", lambda_end));
  PetscCall(H5WriteAttrDouble(g, "duration", T_));
  PetscCall(H5WriteAttrInt(g, "steps", steps_));
  PetscCall(H5WriteAttrDouble(g, "cell_volume", V));
  H5Gclose(g);
  PetscFunctionReturn(PETSC_SUCCESS);
}

void FieldAccumulator::save(ByteWriter *o) const {
  o->put(g_);
  o->put(T_);
  o->put<int64_t>(steps_);
  o->putVector(M_);
  o->putVector(P_);
  o->putVector(K_);
  o->putVector(S_);
}

PetscErrorCode FieldAccumulator::load(ByteReader *in) {
  int64_t steps;
  PetscFunctionBeginUser;
  PetscCall(in->get(&g_));
  PetscCall(in->get(&T_));
  PetscCall(in->get(&steps));
  steps_ = (PetscInt)steps;
  PetscCall(in->getVector(&M_));
  PetscCall(in->getVector(&P_));
  PetscCall(in->getVector(&K_));
  PetscCall(in->getVector(&S_));
  const size_t n = (size_t)g_.cells();
  PetscCheck(M_.size() == n && P_.size() == 3 * n && K_.size() == 9 * n && S_.size() == 9 * n, PETSC_COMM_SELF,
             PETSC_ERR_FILE_UNEXPECTED, "checkpoint: field accumulator sizes do not match its grid");
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
