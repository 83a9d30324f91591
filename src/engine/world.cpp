#include "engine/world.hpp"

#include <cmath>

namespace delassus {

void Spheres::resize(PetscInt n) {
  x.conservativeResize(3, n);
  v.conservativeResize(3, n);
  w.conservativeResize(3, n);
  v_drive.conservativeResize(3, n);
  radius.conservativeResize(n);
  invm.conservativeResize(n);
  invI.conservativeResize(n);
  kind.resize(n);
  dof.resize(n, -1);
}

PetscInt Spheres::add(const Vec3 &xi, double r, double density, BodyKind k) {
  const PetscInt n = size();
  resize(n + 1);
  x.col(n) = xi;
  v.col(n).setZero();
  w.col(n).setZero();
  v_drive.col(n).setZero();
  radius(n) = r;
  const double m = density * 4.0 / 3.0 * M_PI * r * r * r;
  invm(n) = k == BodyKind::mobile ? 1 / m : 0;
  invI(n) = k == BodyKind::mobile ? 1 / (0.4 * m * r * r) : 0;
  kind[n] = k;
  return n;
}

// Keeps the storage (the columns of n, t1, t2, r_world beyond size() are spare capacity).
void Contacts::clear() {
  i.clear();
  j.clear();
  key.clear();
  gap.clear();
  mu.clear();
}

void Contacts::reserve(PetscInt cap) {
  for (auto *v : {&i, &j}) v->reserve(cap);
  key.reserve(cap);
  gap.reserve(cap);
  mu.reserve(cap);
  if (n.cols() < cap)
    for (Points *p : {&n, &t1, &t2, &r_world}) p->conservativeResize(3, cap);
}

void Contacts::push(PetscInt bi, PetscInt bj, const Vec3 &normal, double g, double m) {
  const PetscInt k = size();
  i.push_back(bi);
  j.push_back(bj);
  const uint64_t lo = (uint64_t)std::min(bi, bj), hi = (uint64_t)std::max(bi, bj);
  key.push_back(lo << 32 | hi);
  gap.push_back(g);
  mu.push_back(m);
  // Tangents: deterministic, from the world axis least aligned with n.
  Eigen::Index axis;
  normal.cwiseAbs().minCoeff(&axis);
  const Vec3 e = Vec3::Unit(axis);
  const Vec3 a = e.cross(normal).normalized();
  if (n.cols() <= k) {
    const Eigen::Index cap = std::max<Eigen::Index>(16, 2 * (k + 1));
    n.conservativeResize(3, cap);
    t1.conservativeResize(3, cap);
    t2.conservativeResize(3, cap);
    r_world.conservativeResize(3, cap);
  }
  n.col(k) = normal;
  t1.col(k) = a;
  t2.col(k) = normal.cross(a);
  r_world.col(k).setZero();
}

void World::numberDofs() {
  ndof = 0;
  for (PetscInt b = 0; b < s.size(); b++) {
    s.dof[b] = s.kind[b] == BodyKind::mobile ? ndof : -1;
    if (s.kind[b] == BodyKind::mobile) ndof += 6;
  }
  piston.dof = piston.active ? ndof++ : -1;
}

Vec3 World::delta(const Vec3 &xa, const Vec3 &xb) const {
  Vec3 d = xb - xa;
  if (par.periodic_y) {
    const double L = ly();
    d.y() -= L * std::round(d.y() / L);
  }
  return d;
}

} // namespace delassus
