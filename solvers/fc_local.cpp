#include "fc_local.hpp"
#include "fc_cone.hpp"

#include <algorithm>
#include <cmath>

namespace delassus {

bool FCLocalIsSphereBlock(const PetscReal A[9], PetscReal tol, PetscReal *a, PetscReal *b) {
  const PetscReal scale = std::max({std::fabs(A[0]), std::fabs(A[4]), std::fabs(A[8])});
  if (!(scale > 0)) return false;
  for (int j = 0; j < 3; j++)
    for (int i = 0; i < 3; i++)
      if (i != j && std::fabs(A[3 * j + i]) > tol * scale) return false;
  if (std::fabs(A[4] - A[8]) > tol * scale || A[0] <= 0 || A[4] <= 0) return false;
  *a = A[0];
  *b = 0.5 * (A[4] + A[8]);
  return true;
}

void FCLocalAnalytic(PetscReal mu, PetscReal a, PetscReal b, const PetscReal c[3], PetscReal r[3]) {
  if (c[0] >= 0) { // take-off: the contact opens without an impulse
    r[0] = r[1] = r[2] = 0;
    return;
  }
  r[0] = -c[0] / a;
  const PetscReal ct = std::hypot(c[1], c[2]);
  if (ct <= b * mu * r[0]) { // stick: the impulse that stops sliding lies in the cone
    r[1] = -c[1] / b;
    r[2] = -c[2] / b;
  } else { // slide: the tangential impulse is on the cone's boundary, opposite c_T
    r[1] = -mu * r[0] * c[1] / ct;
    r[2] = -mu * r[0] * c[2] / ct;
  }
}

bool FCLocalProjection(PetscReal mu, const PetscReal A[9], const PetscReal c[3], PetscReal r[3],
                       PetscReal tol, PetscInt max_it) {
  // Step 1/‖A‖ (Frobenius bound of the largest eigenvalue) keeps the map contractive for SPD A.
  PetscReal fro = 0;
  for (int k = 0; k < 9; k++) fro += A[k] * A[k];
  const PetscReal rho = 1 / std::sqrt(fro);
  for (PetscInt it = 0; it < max_it; it++) {
    PetscReal u[3];
    for (int i = 0; i < 3; i++) u[i] = c[i] + A[i] * r[0] + A[3 + i] * r[1] + A[6 + i] * r[2];
    const PetscReal s = mu * std::hypot(u[1], u[2]);
    PetscReal z[3] = {r[0] - rho * (u[0] + s), r[1] - rho * u[1], r[2] - rho * u[2]};
    FCProjectCone(mu, z);
    const PetscReal d = std::hypot(z[0] - r[0], std::hypot(z[1] - r[1], z[2] - r[2]));
    const PetscReal n = std::hypot(z[0], std::hypot(z[1], z[2]));
    r[0] = z[0], r[1] = z[1], r[2] = z[2];
    if (d <= tol * std::max(n, (PetscReal)1e-300)) return true;
  }
  return false;
}

bool FCLocalSolve(FCLocalKind kind, PetscReal mu, const PetscReal A[9], bool sphere_block,
                  PetscReal a, PetscReal b, const PetscReal c[3], PetscReal r[3], PetscReal tol,
                  PetscInt max_it) {
  switch (kind) {
  case FCLocalKind::analytic:
    if (!sphere_block) return false;
    FCLocalAnalytic(mu, a, b, c, r);
    return true;
  case FCLocalKind::hybrid:
    if (sphere_block) {
      FCLocalAnalytic(mu, a, b, c, r);
      return true;
    }
    return FCLocalProjection(mu, A, c, r, tol, max_it);
  case FCLocalKind::newton_ac: // the local Newton lives with the solver suite; projection until then
  case FCLocalKind::projection: return FCLocalProjection(mu, A, c, r, tol, max_it);
  }
  return false;
}

} // namespace delassus
