// The core tests' packing: spheres on a jittered lattice with walls, a piston and driven grains.
#pragma once

#include "engine/world.hpp"

#include <random>

namespace delassus::coretest {

// A perturbed cubic lattice of spheres (radii in [0.8, 1] mm) between a bottom plane, side
// walls and a piston, periodic in y, with some driven spheres: every kind of contact occurs.
inline World MakePacking(int nx, int ny, int nz, unsigned seed) {
  World w;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const double h = 2.05e-3;
  w.par.periodic_y = true;
  w.par.y_lo = 0;
  w.par.y_hi = ny * h;
  w.par.alert = 0.6;
  w.par.dt = 1e-4;
  for (int k = 0; k < nz; k++)
    for (int j = 0; j < ny; j++)
      for (int i = 0; i < nx; i++) {
        const Vec3 x((i + 0.5) * h + 1e-4 * (U(rng) - 0.5), (j + 0.5) * h + 1e-4 * (U(rng) - 0.5),
                     (k + 0.5) * h + 1e-4 * (U(rng) - 0.5));
        const bool driven = k == 0 && i % 3 == 0;
        const PetscInt b = w.s.add(x, 1e-3 * (0.8 + 0.2 * U(rng)), 2400, driven ? BodyKind::driven : BodyKind::mobile);
        if (driven) w.s.v_drive.col(b) = Vec3(0, 0.007, 0);
      }
  Plane bottom;
  bottom.normal = Vec3::UnitZ();
  bottom.mu = 0.3;
  Plane left = bottom, right = bottom;
  left.normal = Vec3::UnitX();
  right.point = Vec3(nx * h, 0, 0);
  right.normal = -Vec3::UnitX();
  w.planes = {bottom, left, right};
  w.piston.active = true;
  w.piston.z = nz * h;
  w.piston.mass = 0.01;
  w.numberDofs();
  return w;
}

} // namespace delassus::coretest
