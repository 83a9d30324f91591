#include "cases/case_common.hpp"

#include "cases/case.hpp"

#include <algorithm>

namespace delassus {

PetscErrorCode CheckListLength(const char *name, size_t got, size_t one, size_t all) {
  PetscFunctionBeginUser;
  PetscCheck(got == one || got == all, PETSC_COMM_WORLD, PETSC_ERR_ARG_SIZ,
             "option %s has %zu numbers; expected %zu (one for all) or %zu", name, got, one, all);
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {

std::string FullName(PetscOptionItems *PetscOptionsObject, const char *opt) {
  return "-" + std::string(PetscOptionsObject->prefix ? PetscOptionsObject->prefix : "") + (opt + 1);
}

} // namespace

PetscErrorCode OptionsRealList(PetscOptionItems *PetscOptionsObject, const char *opt, const char *text,
                               PetscInt multiple, std::vector<PetscReal> *v, bool *found) {
  PetscFunctionBeginUser;
  const std::string name = FullName(PetscOptionsObject, opt);
  // PetscOptionsRealArray needs the capacity up front: count the commas of the raw value.
  const char *raw = nullptr;
  PetscBool has;
  PetscCall(PetscOptionsFindPair(PetscOptionsObject->options, PetscOptionsObject->prefix, opt, &raw, &has));
  PetscInt n = 1;
  if (has && raw)
    for (const char *p = raw; *p; p++) n += *p == ',';
  v->assign(n, 0);
  PetscBool flg;
  PetscCall(PetscOptionsRealArray(opt, text, "Case", v->data(), &n, &flg));
  *found = flg;
  v->resize(flg ? n : 0);
  PetscCheck(!flg || n > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "option %s needs a comma-separated list of numbers",
             name.c_str());
  PetscCheck(!flg || multiple <= 1 || n % multiple == 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_SIZ,
             "option %s has %" PetscInt_FMT " numbers; expected a multiple of %" PetscInt_FMT, name.c_str(), n,
             multiple);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptionsBoolList(PetscOptionItems *PetscOptionsObject, const char *opt, const char *text, PetscInt n,
                               std::vector<PetscBool> *v) {
  PetscFunctionBeginUser;
  v->assign(n, PETSC_FALSE);
  std::vector<PetscBool> buf(std::max<PetscInt>(n, 1) + 1, PETSC_FALSE);
  PetscInt m = (PetscInt)buf.size();
  PetscBool flg;
  PetscCall(PetscOptionsBoolArray(opt, text, "Case", buf.data(), &m, &flg));
  if (!flg) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(CheckListLength(FullName(PetscOptionsObject, opt).c_str(), (size_t)m, 1, (size_t)n));
  for (PetscInt b = 0; b < n; b++) (*v)[b] = buf[m == 1 ? 0 : b];
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PlanesSetFromOptions(PlanesOptions *o) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, "planes_", "Planes (3 numbers per plane)", "Case");
  PetscCall(OptionsRealList(PetscOptionsObject, "-point", "A point of each plane (m)", 3, &o->point, &o->point_set));
  PetscCall(OptionsRealList(PetscOptionsObject, "-normal", "Each plane's normal, towards the grains", 3, &o->normal,
                            &o->normal_set));
  PetscCall(OptionsRealList(PetscOptionsObject, "-velocity", "Velocity of each plane, or one for all (m/s)", 3,
                            &o->velocity, &o->velocity_set));
  PetscCall(OptionsRealList(PetscOptionsObject, "-mu", "Friction of each plane, or one for all (default: -world_mu)", 0,
                            &o->mu, &o->mu_set));
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PlanesBuild(const PlanesOptions &o, World *w) {
  PetscFunctionBeginUser;
  PetscCheck(o.point_set == o.normal_set && o.point.size() == o.normal.size(), PETSC_COMM_WORLD, PETSC_ERR_ARG_SIZ,
             "-planes_point and -planes_normal must both be given, 3 numbers per plane (%zu and %zu given)",
             o.point.size(), o.normal.size());
  const size_t np = o.point.size() / 3;
  if (o.velocity_set) PetscCall(CheckListLength("-planes_velocity", o.velocity.size(), 3, 3 * np));
  if (o.mu_set) PetscCall(CheckListLength("-planes_mu", o.mu.size(), 1, np));
  for (size_t k = 0; k < np; k++) {
    Plane p;
    p.point = Vec3(o.point[3 * k], o.point[3 * k + 1], o.point[3 * k + 2]);
    const Vec3 n(o.normal[3 * k], o.normal[3 * k + 1], o.normal[3 * k + 2]);
    PetscCheck(n.norm() > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-planes_normal: plane %zu has a zero normal", k);
    p.normal = n.normalized();
    if (o.velocity_set) {
      const size_t at = o.velocity.size() == 3 ? 0 : 3 * k;
      p.velocity = Vec3(o.velocity[at], o.velocity[at + 1], o.velocity[at + 2]);
    }
    p.mu = o.mu_set ? o.mu[o.mu.size() == 1 ? 0 : k] : w->mu_spheres;
    PetscCheck(p.mu >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-planes_mu: plane %zu has mu = %g < 0", k, p.mu);
    p.name = std::to_string(k);
    w->planes.push_back(p);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PistonSetFromOptions(PistonOptions *o) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, "piston_", "Piston (a horizontal plane that moves along z)", "Case");
  PetscCall(PetscOptionsReal("-z", "Initial height (m); gives a case without one a piston", "Case", o->z, &o->z,
                             &o->z_set));
  PetscCall(PetscOptionsReal("-mass", "Mass (kg; default: the case's)", "Case", o->mass, &o->mass, &o->mass_set));
  PetscCall(PetscOptionsReal("-force", "Downward force (N; default: the case's)", "Case", o->force, &o->force,
                             &o->force_set));
  PetscCall(PetscOptionsReal("-pressure", "Downward force per area of a case that knows its area (Pa)", "Case",
                             o->pressure, &o->pressure, &o->pressure_set));
  PetscCall(PetscOptionsReal("-vz", "Initial velocity (m/s)", "Case", o->vz, &o->vz, &o->vz_set));
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PistonBuild(const PistonOptions &o, World *w, double z0, double area, double mass0) {
  PetscFunctionBeginUser;
  Piston &p = w->piston;
  p.active = o.z_set || z0 > 0;
  if (!p.active) PetscFunctionReturn(PETSC_SUCCESS);
  p.z = o.z_set ? o.z : z0;
  p.mass = o.mass_set ? o.mass : mass0;
  p.vz = o.vz;
  PetscCheck(!(o.force_set && o.pressure_set), PETSC_COMM_WORLD, PETSC_ERR_ARG_INCOMP,
             "give -piston_force or -piston_pressure, not both");
  PetscCheck(!o.pressure_set || area > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONGSTATE,
             "-piston_pressure needs a case with a known piston area; use -piston_force");
  if (o.force_set) p.force = o.force;
  if (o.pressure_set) p.force = o.pressure * area;
  PetscCheck(p.mass > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-piston_mass must be positive, got %g", p.mass);
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
