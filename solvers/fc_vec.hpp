// Whole-vector forms of the per-contact cone operations (fc_cone.hpp), shared by the solvers
// that work on vectors (apgd, admm). Local loops only: they run on any row distribution.
#pragma once

#include "solvers/fc.hpp"

namespace delassus {

// x := P_K(x), contact by contact.
PetscErrorCode FCProjectConeVec(const FCProblem &p, Vec x);
// qs := q + [mu‖u_T‖, 0, 0] per contact: the De Saxcé shift of u.
PetscErrorCode FCDeSaxceShift(const FCProblem &p, Vec u, Vec qs);

} // namespace delassus
