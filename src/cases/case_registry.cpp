#include "cases/case.hpp"

#include "engine/detect.hpp"
#include "solvers/function_list.hpp"

#include <cmath>

namespace delassus {

std::unique_ptr<Case> CaseCreate_spheres();
std::unique_ptr<Case> CaseCreate_packing();
std::unique_ptr<Case> CaseCreate_split_bottom();

PetscFunctionList CaseList = nullptr;

PetscErrorCode CaseRegister(const char *name, CaseCreateFn create) {
  PetscFunctionBeginUser;
  PetscCall(PetscFunctionListAdd(&CaseList, name, create));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CaseRegisterAll() {
  static bool done = false;
  PetscFunctionBeginUser;
  if (done) PetscFunctionReturn(PETSC_SUCCESS);
  done = true;
  PetscCall(CaseRegister("spheres", CaseCreate_spheres));
  PetscCall(CaseRegister("packing", CaseCreate_packing));
  PetscCall(CaseRegister("split_bottom", CaseCreate_split_bottom));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CaseCreateFromOptions(std::unique_ptr<Case> *c, std::string *name) {
  char type[64] = "spheres", cname[256] = "";
  PetscBool named;
  CaseCreateFn create = nullptr;
  PetscFunctionBeginUser;
  PetscCall(CaseRegisterAll());
  PetscOptionsBegin(PETSC_COMM_WORLD, "case_", "Case", "Case");
  PetscCall(PetscOptionsFList("-type", "What is simulated", "CaseCreateFromOptions", CaseList, type, type, sizeof(type),
                              nullptr));
  PetscCall(PetscOptionsString("-name", "Name of the run (default: the type): runs/<name> unless -output_dir",
                               "CaseCreateFromOptions", cname, cname, sizeof(cname), &named));
  PetscOptionsEnd();
  PetscCall(PetscFunctionListFind(CaseList, type, &create));
  PetscCheck(create, PETSC_COMM_WORLD, PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown -case_type '%s'; known: %s", type,
             FunctionListText(CaseList).c_str());
  *c = create();
  (*c)->name = type;
  *name = named && cname[0] ? cname : type;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode WorldSetFromOptions(World *w) {
  PetscFunctionBeginUser;
  WorldParams &p = w->par;
  PetscReal g[3] = {p.gravity.x(), p.gravity.y(), p.gravity.z()}, yr[2] = {p.y_lo, p.y_hi};
  PetscInt ng = 3, ny = 2;
  PetscBool per = p.periodic_y ? PETSC_TRUE : PETSC_FALSE, fy, fg;
  PetscOptionsBegin(PETSC_COMM_WORLD, "world_", "World options", "World");
  PetscCall(PetscOptionsReal("-dt", "Time step (s)", "World", p.dt, &p.dt, nullptr));
  PetscCall(PetscOptionsRealArray("-gravity", "Gravity vector (m/s^2)", "World", g, &ng, &fg));
  PetscCall(PetscOptionsReal("-alert", "Alert distance as a fraction of R_min", "World", p.alert, &p.alert, nullptr));
  PetscCall(PetscOptionsReal("-mu", "Sphere-sphere friction coefficient", "World", w->mu_spheres, &w->mu_spheres, nullptr));
  PetscCall(PetscOptionsBool("-periodic_y", "Periodic in y", "World", per, &per, nullptr));
  PetscCall(PetscOptionsRealArray("-y_range", "Periodic y interval y_lo,y_hi (m)", "World", yr, &ny, &fy));
  PetscCall(PetscOptionsReal("-overlap_tol", "Initial overlap allowed, fraction of the smaller radius", "World",
                             p.overlap_tol, &p.overlap_tol, nullptr));
  PetscCall(PetscOptionsReal("-guard_fraction", "Largest displacement of a driven body (spheres, planes) in one step, in "
                             "alert distances (0: no guard)", "World", p.guard_fraction, &p.guard_fraction, nullptr));
  PetscCall(PetscOptionsReal("-guard_mobile_fraction", "Largest displacement of a mobile body (grains, piston) in one "
                             "step, in alert distances (0: no guard)", "World", p.guard_mobile_fraction,
                             &p.guard_mobile_fraction, nullptr));
  PetscOptionsEnd();
  PetscCheck(!fg || ng == 3, PETSC_COMM_WORLD, PETSC_ERR_ARG_SIZ, "-world_gravity needs 3 numbers, got %" PetscInt_FMT, ng);
  PetscCheck(!fy || ny == 2, PETSC_COMM_WORLD, PETSC_ERR_ARG_SIZ, "-world_y_range needs 2 numbers (y_lo,y_hi)");
  PetscCheck(p.dt > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-world_dt must be positive, got %g", p.dt);
  PetscCheck(p.guard_fraction >= 0 && std::isfinite(p.guard_fraction) && p.guard_mobile_fraction >= 0 &&
                 std::isfinite(p.guard_mobile_fraction),
             PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-world_guard_fraction and -world_guard_mobile_fraction must be >= 0, got %g and %g", p.guard_fraction,
             p.guard_mobile_fraction);
  PetscCheck(p.alert >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-world_alert must be >= 0, got %g", p.alert);
  PetscCheck(w->mu_spheres >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-world_mu must be >= 0, got %g",
             w->mu_spheres);
  p.gravity = Vec3(g[0], g[1], g[2]);
  p.periodic_y = per;
  p.y_lo = yr[0];
  p.y_hi = yr[1];
  PetscCheck(!per || p.y_hi > p.y_lo, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-world_y_range: y_hi (%g) must exceed y_lo (%g)", p.y_hi, p.y_lo);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode WorldValidate(const World &w) {
  PetscFunctionBeginUser;
  for (PetscInt b = 0; b < w.s.size(); b++) {
    PetscCheck(w.s.radius(b) > 0 && std::isfinite(w.s.radius(b)), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "sphere %" PetscInt_FMT ": radius must be positive, got %g", b, w.s.radius(b));
    PetscCheck(w.s.x.col(b).allFinite() && w.s.v.col(b).allFinite(), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "sphere %" PetscInt_FMT ": position and velocity must be finite", b);
    PetscCheck(w.s.kind[b] != BodyKind::mobile || (w.s.invm(b) > 0 && std::isfinite(w.s.invm(b))),
               PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "sphere %" PetscInt_FMT ": mass must be positive and finite", b);
  }
  for (const Plane &p : w.planes) {
    PetscCheck(p.mu >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "plane %s: mu must be >= 0, got %g",
               p.name.c_str(), p.mu);
    PetscCheck(std::fabs(p.normal.norm() - 1) < 1e-12, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "plane %s: normal must be a unit vector", p.name.c_str());
  }
  PetscCheck(!w.piston.active || w.piston.mass > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-piston_mass must be positive, got %g", w.piston.mass);
  PetscCall(CheckInitialOverlaps(w));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
