// Contact detection: cell list (linear in N, periodic in y) for sphere pairs, a direct pass
// for planes and the piston. Keeps last step's impulses by persistent contact id.
#pragma once

#include "world.hpp"

namespace delassus {

// Rebuilds w->c; impulses of contacts that existed last step are carried over (world frame).
PetscErrorCode DetectContacts(World *w);

// Errors, naming both bodies, when two bodies overlap by more than overlap_tol * R_min.
PetscErrorCode CheckInitialOverlaps(const World &w);

} // namespace delassus
