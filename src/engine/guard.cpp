#include "engine/guard.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace delassus {

double GuardDistance(const World &w, bool mobile) {
  if (w.s.size() == 0) return 0;
  return (mobile ? w.par.guard_mobile_fraction : w.par.guard_fraction) * w.par.alert * w.s.radius.minCoeff();
}

namespace {

// PETSc's own %g prints 10 as "10.".
std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

PetscErrorCode GuardCheck(const World &w, bool mobile, const std::string &body, double speed, double dt,
                          const char *when) {
  PetscFunctionBeginUser;
  PetscCheck(std::isfinite(speed), PETSC_COMM_SELF, PETSC_ERR_FP,
             "%s: %s has a non-finite velocity (step %" PetscInt_FMT ", t = %g s)", when, body.c_str(), w.step, w.t);
  const double d = GuardDistance(w, mobile), f = mobile ? w.par.guard_mobile_fraction : w.par.guard_fraction;
  PetscCheck(d == 0 || speed * dt <= d, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "%s: %s at %s m/s moves dt |v| = %s m in one step of dt = %s s, more than %s x the alert distance "
             "(%s m); the largest safe time step is %s s (or raise -world_alert / -world_guard_%sfraction)",
             when, body.c_str(), Num(speed).c_str(), Num(speed * dt).c_str(), Num(dt).c_str(), Num(f).c_str(),
             Num(d / f).c_str(), Num(d / speed).c_str(), mobile ? "mobile_" : "");
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode GuardStep(const World &w) {
  PetscFunctionBeginUser;
  const double dt = w.par.dt;
  // The fastest sphere of each kind is the one to name; a non-finite speed always wins.
  PetscInt fastest[2] = {-1, -1};
  double vmax[2] = {-1, -1};
  for (PetscInt b = 0; b < w.s.size(); b++) {
    const bool mobile = w.s.kind[b] == BodyKind::mobile;
    const double s = (mobile ? w.s.v.col(b) : w.s.v_drive.col(b)).norm();
    if (!(s <= vmax[mobile])) fastest[mobile] = b, vmax[mobile] = s;
  }
  const std::string when = "step " + std::to_string(w.step + 1);
  for (int mobile : {1, 0})
    if (fastest[mobile] >= 0)
      PetscCall(GuardCheck(w, mobile, (mobile ? "sphere " : "driven sphere ") + std::to_string(fastest[mobile]),
                           vmax[mobile], dt, when.c_str()));
  for (const Plane &p : w.planes)
    PetscCall(GuardCheck(w, false, "plane " + (p.name.empty() ? std::string("?") : p.name), p.velocity.norm(), dt,
                         when.c_str()));
  if (w.piston.active) PetscCall(GuardCheck(w, true, "the piston", std::fabs(w.piston.vz), dt, when.c_str()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode GuardSpeed(const World &w, double speed, double dt, const char *what) {
  PetscFunctionBeginUser;
  PetscCall(GuardCheck(w, false, what, speed, dt, "start-up"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
