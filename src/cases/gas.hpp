// Random non-overlapping sphere positions in a box (the "gas" start of a preparation).
#pragma once

#include "engine/world.hpp"

#include <random>

namespace delassus {

struct GasSpec {
  PetscInt n = 0;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Ones(); // centres are kept r away from lo/hi in x and z
  double r_min = 0.8e-3, r_max = 1e-3, density = 2400;
  double gap = 0; // minimum clearance between spheres
};

// Adds spec.n mobile spheres to w by random sequential insertion, avoiding overlaps with
// each other and with the spheres already in w (periodic in y when w is). Errors when the
// box is too small for them.
PetscErrorCode GasFill(const GasSpec &spec, std::mt19937_64 &rng, World *w);

} // namespace delassus
