#include "test_problems.hpp"

#include <cmath>
#include <random>

namespace fctest {

namespace {

Matrix3d Cross(const Vector3d &d) {
  Matrix3d c;
  c << 0, -d.z(), d.y(), d.z(), 0, -d.x(), -d.y(), d.x(), 0;
  return c;
}

// Rows n, t1, t2 of the contact frame.
Matrix3d Frame(const Vector3d &n) {
  const Vector3d a = std::fabs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d t1 = (a - a.dot(n) * n).normalized(), t2 = n.cross(t1);
  Matrix3d F;
  F.row(0) = n.transpose();
  F.row(1) = t1.transpose();
  F.row(2) = t2.transpose();
  return F;
}

} // namespace

Body Sphere(const Vector3d &x, double R, double m) {
  return Body{x, Vector3d::Zero(), Vector3d::Zero(), 1 / m,
              Matrix3d::Identity() / (0.4 * m * R * R)};
}

Body Box(const Vector3d &x, const Vector3d &h, double m) {
  const Vector3d I(m / 3 * (h.y() * h.y() + h.z() * h.z()), m / 3 * (h.x() * h.x() + h.z() * h.z()),
                   m / 3 * (h.x() * h.x() + h.y() * h.y()));
  return Body{x, Vector3d::Zero(), Vector3d::Zero(), 1 / m, I.cwiseInverse().asDiagonal()};
}

DenseProblem Assemble(const std::vector<Body> &bodies, const std::vector<Contact> &contacts,
                      double dt, const Vector3d &gravity) {
  const int nb = (int)bodies.size(), nc = (int)contacts.size();
  MatrixXd H = MatrixXd::Zero(3 * nc, 6 * nb), Minv = MatrixXd::Zero(6 * nb, 6 * nb);
  VectorXd vfree(6 * nb);
  for (int b = 0; b < nb; b++) {
    Minv.block<3, 3>(6 * b, 6 * b) = bodies[b].inv_mass * Matrix3d::Identity();
    Minv.block<3, 3>(6 * b + 3, 6 * b + 3) = bodies[b].inv_inertia;
    vfree.segment<3>(6 * b) = bodies[b].v + dt * gravity;
    vfree.segment<3>(6 * b + 3) = bodies[b].omega;
  }
  DenseProblem d;
  for (int a = 0; a < nc; a++) {
    const Contact &c = contacts[a];
    const Matrix3d F = Frame(c.n);
    for (int side = 0; side < 2; side++) {
      const int b = side ? c.j : c.i;
      if (b < 0) continue;
      const double s = side ? 1 : -1;
      // velocity of the material point at p: v + ω × (p − x) = v − [p − x]× ω
      H.block<3, 3>(3 * a, 6 * b) = s * F;
      H.block<3, 3>(3 * a, 6 * b + 3) = -s * F * Cross(c.p - bodies[b].x);
    }
    d.mu.push_back(c.mu);
  }
  d.W = H * Minv * H.transpose();
  d.q = H * vfree;
  return d;
}

DenseProblem SphereColumn(int k, double R, double m, double mu, double dt, double g) {
  std::vector<Body> b;
  std::vector<Contact> c;
  for (int s = 0; s < k; s++) {
    b.push_back(Sphere(Vector3d(0, 0, R + 2 * R * s), R, m));
    c.push_back(Contact{s - 1, s, Vector3d(0, 0, 2 * R * s), Vector3d::UnitZ(), mu});
  }
  return Assemble(b, c, dt, Vector3d(0, 0, -g));
}

DenseProblem TwoSpheresOnPlane(double mu, double dt) {
  const double R = 0.01, m = 0.01;
  std::vector<Body> b = {Sphere(Vector3d(0, 0, R), R, m), Sphere(Vector3d(2 * R, 0, R), R, m)};
  b[0].v = Vector3d(0.05, 0.02, 0);
  b[1].v = Vector3d(-0.01, -0.03, 0);
  b[1].omega = Vector3d(0, 0, 3);
  std::vector<Contact> c = {{-1, 0, Vector3d(0, 0, 0), Vector3d::UnitZ(), mu},
                            {-1, 1, Vector3d(2 * R, 0, 0), Vector3d::UnitZ(), mu},
                            {0, 1, Vector3d(R, 0, R), Vector3d::UnitX(), mu}};
  return Assemble(b, c, dt, Vector3d(0, 0, -9.81));
}

DenseProblem SpherePyramid(int n, double mu, double dt, unsigned seed) {
  const double R = 0.01, m = 0.01;
  std::vector<Body> b;
  std::vector<Contact> c;
  auto id = [n](int i, int j) { return i * n + j; };
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) b.push_back(Sphere(Vector3d(2 * R * i, 2 * R * j, R), R, m));
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      const Vector3d x = b[id(i, j)].x;
      c.push_back(Contact{-1, id(i, j), x - Vector3d(0, 0, R), Vector3d::UnitZ(), mu});
      if (i + 1 < n) c.push_back(Contact{id(i, j), id(i + 1, j), x + Vector3d(R, 0, 0), Vector3d::UnitX(), mu});
      if (j + 1 < n) c.push_back(Contact{id(i, j), id(i, j + 1), x + Vector3d(0, R, 0), Vector3d::UnitY(), mu});
    }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-0.05, 0.05);
  const double h = std::sqrt(2.0) * R;
  for (int i = 0; i + 1 < n; i++)
    for (int j = 0; j + 1 < n; j++) {
      const int t = (int)b.size();
      b.push_back(Sphere(Vector3d(2 * R * i + R, 2 * R * j + R, R + h), R, m));
      b[t].v = Vector3d(U(rng), U(rng), 0);
      for (int di = 0; di < 2; di++)
        for (int dj = 0; dj < 2; dj++) {
          const int s = id(i + di, j + dj);
          const Vector3d nrm = (b[t].x - b[s].x).normalized();
          c.push_back(Contact{s, t, b[s].x + R * nrm, nrm, mu});
        }
    }
  return Assemble(b, c, dt, Vector3d(0, 0, -9.81));
}

DenseProblem BoxesOnPlane(bool stack, double vx, double mu, double dt) {
  const Vector3d h(0.02, 0.015, 0.01);
  const double m = 0.05;
  std::vector<Body> b = {Box(Vector3d(0, 0, h.z()), h, m)};
  b[0].v = Vector3d(vx, 0, 0);
  std::vector<Contact> c;
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2)
      c.push_back(Contact{-1, 0, Vector3d(sx * h.x(), sy * h.y(), 0), Vector3d::UnitZ(), mu});
  if (stack) {
    b.push_back(Box(Vector3d(0.005, 0, 3 * h.z()), h, m));
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        c.push_back(Contact{0, 1, Vector3d(0.005 + sx * h.x() * (sx < 0 ? 1 : 0.75), sy * h.y(), 2 * h.z()),
                            Vector3d::UnitZ(), mu});
  }
  return Assemble(b, c, dt, Vector3d(0, 0, -9.81));
}

PetscErrorCode MakeFCProblem(MPI_Comm comm, const DenseProblem &d, const char *name,
                             delassus::FCProblem *p) {
  const PetscInt nc = d.nc();
  PetscInt ncl = PETSC_DECIDE, nct = nc, lo;
  PetscFunctionBeginUser;
  PetscCall(PetscSplitOwnership(comm, &ncl, &nct));
  PetscCallMPI(MPI_Scan(&ncl, &lo, 1, MPIU_INT, MPI_SUM, comm));
  lo -= ncl;
  auto nonzero = [&](PetscInt a, PetscInt b) { return d.W.block<3, 3>(3 * a, 3 * b).norm() > 0; };
  std::vector<PetscInt> dnz(ncl, 0), onz(ncl, 0);
  for (PetscInt a = lo; a < lo + ncl; a++)
    for (PetscInt b = 0; b < nc; b++)
      if (nonzero(a, b) || a == b) (b >= lo && b < lo + ncl ? dnz : onz)[a - lo]++;
  PetscCall(delassus::FCProblemCreate(comm, ncl, dnz.data(), onz.data(), p));
  for (PetscInt a = lo; a < lo + ncl; a++) {
    for (PetscInt b = 0; b < nc; b++) {
      if (!nonzero(a, b) && a != b) continue;
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> blk = d.W.block<3, 3>(3 * a, 3 * b);
      PetscCall(MatSetValuesBlocked(p->W, 1, &a, 1, &b, blk.data(), INSERT_VALUES));
    }
    for (int k = 0; k < 3; k++) PetscCall(VecSetValue(p->q, 3 * a + k, d.q(3 * a + k), INSERT_VALUES));
    PetscCall(VecSetValue(p->mu, a, d.mu[a], INSERT_VALUES));
  }
  PetscCall(MatAssemblyBegin(p->W, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(p->W, MAT_FINAL_ASSEMBLY));
  PetscCall(VecAssemblyBegin(p->q));
  PetscCall(VecAssemblyEnd(p->q));
  PetscCall(VecAssemblyBegin(p->mu));
  PetscCall(VecAssemblyEnd(p->mu));
  p->name = name;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SolveDense(MPI_Comm comm, const DenseProblem &d, const std::string &type,
                          const std::string &prefix, const OptionList &options, SolveResult *out) {
  return SolveDenseFrom(comm, d, type, prefix, options, nullptr, out);
}

PetscErrorCode SolveDenseFrom(MPI_Comm comm, const DenseProblem &d, const std::string &type,
                              const std::string &prefix, const OptionList &options, const VectorXd *r0,
                              SolveResult *out) {
  delassus::FCProblem p;
  std::unique_ptr<delassus::FCSolver> s;
  Vec r, u;
  PetscFunctionBeginUser;
  PetscCall(MakeFCProblem(comm, d, type.c_str(), &p));
  PetscCall(delassus::FCSolverCreate(comm, type.c_str(), &s));
  for (auto &kv : options)
    PetscCall(PetscOptionsSetValue(nullptr, ("-" + prefix + kv.first).c_str(), kv.second.c_str()));
  PetscCall(s->setFromOptions(prefix.c_str()));
  for (auto &kv : options) PetscCall(PetscOptionsClearValue(nullptr, ("-" + prefix + kv.first).c_str()));
  PetscCall(MatCreateVecs(p.W, &r, &u));
  if (r0) {
    PetscInt lo, hi;
    PetscScalar *a;
    PetscCall(VecGetOwnershipRange(r, &lo, &hi));
    PetscCall(VecGetArray(r, &a));
    for (PetscInt i = lo; i < hi; i++) a[i - lo] = (*r0)(i);
    PetscCall(VecRestoreArray(r, &a));
  }
  PetscCall(s->solve(p, r, u, &out->res));
  out->r = Gather(r);
  PetscCall(VecDestroy(&r));
  PetscCall(VecDestroy(&u));
  PetscCall(delassus::FCProblemDestroy(&p));
  PetscFunctionReturn(PETSC_SUCCESS);
}

VectorXd Gather(Vec v) {
  Vec all;
  VecScatter sc;
  PetscInt n;
  const PetscScalar *a;
  (void)VecScatterCreateToAll(v, &sc, &all);
  (void)VecScatterBegin(sc, v, all, INSERT_VALUES, SCATTER_FORWARD);
  (void)VecScatterEnd(sc, v, all, INSERT_VALUES, SCATTER_FORWARD);
  (void)VecGetSize(all, &n);
  (void)VecGetArrayRead(all, &a);
  VectorXd out = Eigen::Map<const VectorXd>(a, n);
  (void)VecRestoreArrayRead(all, &a);
  (void)VecScatterDestroy(&sc);
  (void)VecDestroy(&all);
  return out;
}

Vector3d ProjectCone(double mu, const Vector3d &z) {
  const double zn = z(0), zt = z.tail<2>().norm();
  if (zt <= mu * zn) return z;              // in K
  if (zn <= -mu * zt) return Vector3d::Zero(); // in the polar cone −K*
  // onto the boundary ray through the direction of z_T: minimise over t ≥ 0 the distance to
  // t (1, mu ê): t = (zn + mu zt) / (1 + mu²)
  const double t = (zn + mu * zt) / (1 + mu * mu);
  Vector3d p;
  p(0) = t;
  p.tail<2>() = zt > 0 ? Eigen::Vector2d(mu * t * z.tail<2>() / zt) : Eigen::Vector2d::Zero();
  return p;
}

double NaturalMapResidual(const DenseProblem &d, const VectorXd &r) {
  const VectorXd u = d.W * r + d.q;
  double sum = 0;
  for (int a = 0; a < d.nc(); a++) {
    const Vector3d ra = r.segment<3>(3 * a), ua = u.segment<3>(3 * a);
    const Vector3d uhat = ua + Vector3d(d.mu[a] * ua.tail<2>().norm(), 0, 0);
    sum += (ra - ProjectCone(d.mu[a], ra - uhat)).squaredNorm();
  }
  return std::sqrt(sum);
}

} // namespace fctest
