// The time-step guard (DESIGN.md section 1): a contact enters the problem only once its gap is
// below the alert distance, so a step that moves a body farther than that can close a contact
// that no problem ever saw (or open one faster than detection follows). Two bodies closing on
// each other each at the limit approach by twice the limit. Driven bodies (spheres, planes) move
// as prescribed: -world_guard_fraction 1 bounds an unseen overlap by the alert distance. Mobile
// bodies (grains, the piston) are looser, -world_guard_mobile_fraction 4: the fastest grains of
// cases/default.yaml move 1.1 alert distances in a step of its shear (dt = 2e-3 s), so 1 would
// stop a case whose results stand; 4 still stops a dt that is nonsense (a run blowing up).
#pragma once

#include "engine/world.hpp"

namespace delassus {

// Largest displacement a body may make in one step (m): -world_guard[_mobile]_fraction x alert
// x R_min; 0 when the guard is off (fraction 0, or no alert distance).
double GuardDistance(const World &w, bool mobile);

// Before a step of length w.par.dt, on the velocities the bodies have (prescribed ones for
// driven spheres and planes). Not the free velocities: the piston's holds its whole load
// impulse dt F/m, which the contacts take back. An error names the fastest offending body,
// the step and the largest safe dt.
PetscErrorCode GuardStep(const World &w);

// At start-up: a speed the case will drive a body at (what names it and its option) with the
// time step dt it will use (held to -world_guard_fraction).
PetscErrorCode GuardSpeed(const World &w, double speed, double dt, const char *what);

} // namespace delassus
