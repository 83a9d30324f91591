#include "cases/case_common.hpp"

#include "cases/case.hpp"

namespace delassus {

PetscErrorCode CheckListLength(const char *name, size_t got, size_t one, size_t all) {
  PetscFunctionBeginUser;
  PetscCheck(got == one || got == all, PETSC_COMM_WORLD, PETSC_ERR_ARG_SIZ,
             "option %s has %zu numbers; expected %zu (one for all) or %zu", name, got, one, all);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode GetBoolList(const char *name, PetscInt n, std::vector<PetscBool> *v) {
  PetscFunctionBeginUser;
  v->assign(n, PETSC_FALSE);
  std::vector<PetscBool> buf(std::max<PetscInt>(n, 1) + 1);
  PetscInt m = (PetscInt)buf.size();
  PetscBool flg;
  PetscCall(PetscOptionsGetBoolArray(nullptr, nullptr, name, buf.data(), &m, &flg));
  if (!flg) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(CheckListLength(name, (size_t)m, 1, (size_t)n));
  for (PetscInt b = 0; b < n; b++) (*v)[b] = buf[m == 1 ? 0 : b];
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PlanesFromOptions(World *w) {
  std::vector<PetscReal> pt, nr, vel, mu;
  bool fp, fn, fv, fm;
  PetscFunctionBeginUser;
  PetscCall(OptionsGetRealList("-planes_point", 3, &pt, &fp));
  PetscCall(OptionsGetRealList("-planes_normal", 3, &nr, &fn));
  PetscCall(OptionsGetRealList("-planes_velocity", 3, &vel, &fv));
  PetscCall(OptionsGetRealList("-planes_mu", 0, &mu, &fm));
  PetscCheck(fp == fn && pt.size() == nr.size(), PETSC_COMM_WORLD, PETSC_ERR_ARG_SIZ,
             "-planes_point and -planes_normal must both be given, 3 numbers per plane (%zu and %zu given)",
             pt.size(), nr.size());
  const size_t np = pt.size() / 3;
  if (fv) PetscCall(CheckListLength("-planes_velocity", vel.size(), 3, 3 * np));
  if (fm) PetscCall(CheckListLength("-planes_mu", mu.size(), 1, np));
  for (size_t k = 0; k < np; k++) {
    Plane p;
    p.point = Vec3(pt[3 * k], pt[3 * k + 1], pt[3 * k + 2]);
    const Vec3 n(nr[3 * k], nr[3 * k + 1], nr[3 * k + 2]);
    PetscCheck(n.norm() > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-planes_normal: plane %zu has a zero normal", k);
    p.normal = n.normalized();
    if (fv) {
      const size_t o = vel.size() == 3 ? 0 : 3 * k;
      p.velocity = Vec3(vel[o], vel[o + 1], vel[o + 2]);
    }
    p.mu = fm ? mu[mu.size() == 1 ? 0 : k] : w->mu_spheres;
    PetscCheck(p.mu >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-planes_mu: plane %zu has mu = %g < 0", k, p.mu);
    p.name = std::to_string(k);
    w->planes.push_back(p);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PistonFromOptions(World *w, double z0, double area, double mass0) {
  PetscFunctionBeginUser;
  Piston &p = w->piston;
  PetscBool fz, ff, fp;
  p.z = z0;
  p.mass = mass0;
  PetscReal pressure = 0;
  PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-piston_z", &p.z, &fz));
  p.active = fz || z0 > 0;
  if (!p.active) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-piston_mass", &p.mass, nullptr));
  PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-piston_force", &p.force, &ff));
  PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-piston_pressure", &pressure, &fp));
  PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-piston_vz", &p.vz, nullptr));
  PetscCheck(!(ff && fp), PETSC_COMM_WORLD, PETSC_ERR_ARG_INCOMP, "give -piston_force or -piston_pressure, not both");
  PetscCheck(!fp || area > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONGSTATE,
             "-piston_pressure needs a case with a known piston area; use -piston_force");
  if (fp) p.force = pressure * area;
  PetscCheck(p.mass > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-piston_mass must be positive, got %g", p.mass);
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
