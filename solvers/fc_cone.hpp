// Per-contact cone geometry shared by every solver and the residual: 3 numbers per contact
// (N, T1, T2), the Coulomb cone K_mu = {‖r_T‖ ≤ mu r_N} and its polar.
#pragma once

#include "solvers/petsc_compat.hpp"

#include <cmath>

namespace delassus {

// ‖(a, b)‖: sqrt(a² + b²), and std::hypot (~10x the instructions: it was 5% of a shear step's)
// only where the squares would underflow or overflow.
inline PetscReal FCNorm2(PetscReal a, PetscReal b) {
  const PetscReal s = a * a + b * b;
  return s < 1e290 && (s > 1e-290 || (a == 0 && b == 0)) ? std::sqrt(s) : std::hypot(a, b);
}

// Euclidean projection of z onto K_mu, in place.
inline void FCProjectCone(PetscReal mu, PetscReal z[3]) {
  const PetscReal zn = z[0], zt = FCNorm2(z[1], z[2]);
  if (zn >= 0 && zt <= mu * zn) return;              // inside K (zn >= 0 matters when mu = 0)
  if (mu * zt <= -zn || zt == 0) {                   // inside the polar cone (or zt=0, zn<0)
    z[0] = z[1] = z[2] = 0;
    return;
  }
  const PetscReal a = (zn + mu * zt) / (1 + mu * mu); // normal part of the projection
  z[0] = a;
  z[1] *= mu * a / zt;
  z[2] *= mu * a / zt;
}

// Per-contact part of the natural map r − P_K(r − (u + s)), s = [mu‖u_T‖, 0, 0]; returns
// its squared norm.
inline PetscReal FCNaturalMapSq(PetscReal mu, const PetscReal r[3], const PetscReal u[3]) {
  const PetscReal s = mu * FCNorm2(u[1], u[2]);
  PetscReal z[3] = {r[0] - (u[0] + s), r[1] - u[1], r[2] - u[2]};
  FCProjectCone(mu, z);
  const PetscReal d0 = r[0] - z[0], d1 = r[1] - z[1], d2 = r[2] - z[2];
  return d0 * d0 + d1 * d1 + d2 * d2;
}

} // namespace delassus
