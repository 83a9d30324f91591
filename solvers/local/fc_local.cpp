// Local (one-contact) solvers: closed form for sphere blocks, projected fixed point, and a
// 3x3 semismooth Newton on the Alart–Curnier function with an Armijo line search.
#include "solvers/local/fc_local.hpp"
#include "solvers/fc_cone.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace delassus {

const char *const FCLocalKindNames[] = {"analytic", "projection", "newton_ac", "hybrid"};

namespace {

inline PetscReal Norm3(const PetscReal v[3]) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

// y = A x + c, A column-major.
inline void MultAdd3(const PetscReal A[9], const PetscReal x[3], const PetscReal c[3],
                     PetscReal y[3]) {
  for (int i = 0; i < 3; i++) y[i] = c[i] + A[i] * x[0] + A[3 + i] * x[1] + A[6 + i] * x[2];
}

// Inverse of a column-major 3x3 matrix by cofactors; false when it is numerically singular.
bool Invert3(const PetscReal A[9], PetscReal B[9]) {
  auto a = [A](int i, int j) { return A[3 * j + i]; };
  const PetscReal c00 = a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1);
  const PetscReal c01 = a(1, 2) * a(2, 0) - a(1, 0) * a(2, 2);
  const PetscReal c02 = a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0);
  const PetscReal det = a(0, 0) * c00 + a(0, 1) * c01 + a(0, 2) * c02;
  PetscReal scale = 0;
  for (int k = 0; k < 9; k++) scale = std::max(scale, std::fabs(A[k]));
  if (!(std::fabs(det) > 1e-14 * scale * scale * scale)) return false;
  const PetscReal id = 1 / det;
  auto b = [B](int i, int j) -> PetscReal & { return B[3 * j + i]; };
  b(0, 0) = c00 * id;
  b(1, 0) = c01 * id;
  b(2, 0) = c02 * id;
  b(0, 1) = (a(0, 2) * a(2, 1) - a(0, 1) * a(2, 2)) * id;
  b(1, 1) = (a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0)) * id;
  b(2, 1) = (a(0, 1) * a(2, 0) - a(0, 0) * a(2, 1)) * id;
  b(0, 2) = (a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1)) * id;
  b(1, 2) = (a(0, 2) * a(1, 0) - a(0, 0) * a(1, 2)) * id;
  b(2, 2) = (a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0)) * id;
  return true;
}

// Step sizes of the Alart–Curnier function: the inverse diagonal entries (normal, mean
// tangential) make phi scale-invariant; 1/‖A‖_F when a diagonal entry is not positive.
void ACStepSizes(const PetscReal A[9], PetscReal *rn, PetscReal *rt) {
  PetscReal fro = 0;
  for (int k = 0; k < 9; k++) fro += A[k] * A[k];
  const PetscReal fallback = fro > 0 ? 1 / std::sqrt(fro) : 1;
  *rn = A[0] > 0 ? 1 / A[0] : fallback;
  *rt = A[4] + A[8] > 0 ? 2 / (A[4] + A[8]) : fallback;
}

} // namespace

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
  FCLocalAnalyticInv(mu, 1 / a, 1 / b, c, r);
}

bool FCLocalProjection(PetscReal mu, const PetscReal A[9], const PetscReal c[3], PetscReal r[3],
                       PetscReal tol, PetscInt max_it) {
  // Step 1/‖A‖ (Frobenius bound of the largest eigenvalue) keeps the map contractive for SPD A.
  PetscReal fro = 0;
  for (int k = 0; k < 9; k++) fro += A[k] * A[k];
  const PetscReal rho = 1 / std::sqrt(fro);
  for (PetscInt it = 0; it < max_it; it++) {
    PetscReal u[3];
    MultAdd3(A, r, c, u);
    const PetscReal s = mu * std::hypot(u[1], u[2]);
    PetscReal z[3] = {r[0] - rho * (u[0] + s), r[1] - rho * u[1], r[2] - rho * u[2]};
    FCProjectCone(mu, z);
    const PetscReal d = std::hypot(z[0] - r[0], std::hypot(z[1] - r[1], z[2] - r[2]));
    const PetscReal n = Norm3(z);
    r[0] = z[0], r[1] = z[1], r[2] = z[2];
    if (d <= tol * std::max(n, (PetscReal)1e-300)) return true;
  }
  return false;
}

void FCLocalAlartCurnier(PetscReal mu, const PetscReal A[9], const PetscReal c[3],
                         const PetscReal r[3], PetscReal rn, PetscReal rt, PetscReal phi[3],
                         PetscReal J[9]) {
  PetscReal u[3];
  MultAdd3(A, r, c, u);
  const PetscReal sN = r[0] - rn * u[0];
  const bool normal_active = sN > 0;
  const PetscReal xi = normal_active ? mu * sN : 0; // radius of the friction disk
  const PetscReal z1 = r[1] - rt * u[1], z2 = r[2] - rt * u[2];
  const PetscReal nz = std::sqrt(z1 * z1 + z2 * z2);
  const bool stick = nz <= xi;
  phi[0] = normal_active ? rn * u[0] : r[0];
  if (stick) {
    phi[1] = rt * u[1];
    phi[2] = rt * u[2];
  } else {
    phi[1] = r[1] - xi * z1 / nz;
    phi[2] = r[2] - xi * z2 / nz;
  }
  if (!J) return;
  for (int j = 0; j < 3; j++) {
    const PetscReal dj0 = j == 0 ? 1 : 0;
    J[3 * j + 0] = normal_active ? rn * A[3 * j] : dj0;
    if (stick) {
      J[3 * j + 1] = rt * A[3 * j + 1];
      J[3 * j + 2] = rt * A[3 * j + 2];
      continue;
    }
    // phi_T = r_T - xi z/|z|: d phi_T = e_T - (z/|z|) d xi - (xi/|z|)(I - ẑẑᵀ) d z
    const PetscReal dxi = normal_active ? mu * (dj0 - rn * A[3 * j]) : 0;
    const PetscReal dz1 = (j == 1 ? 1 : 0) - rt * A[3 * j + 1];
    const PetscReal dz2 = (j == 2 ? 1 : 0) - rt * A[3 * j + 2];
    const PetscReal h1 = z1 / nz, h2 = z2 / nz, proj = h1 * dz1 + h2 * dz2, k = xi / nz;
    J[3 * j + 1] = (j == 1 ? 1 : 0) - h1 * dxi - k * (dz1 - h1 * proj);
    J[3 * j + 2] = (j == 2 ? 1 : 0) - h2 * dxi - k * (dz2 - h2 * proj);
  }
}

bool FCLocalNewtonAC(PetscReal mu, const PetscReal A[9], const PetscReal c[3], PetscReal r[3],
                     PetscReal tol, PetscInt max_it) {
  PetscReal rn, rt, phi[3], J[9], Jinv[9];
  ACStepSizes(A, &rn, &rt);
  const PetscReal cscale = rn * Norm3(c);
  FCLocalAlartCurnier(mu, A, c, r, rn, rt, phi, J);
  PetscReal f = Norm3(phi);
  for (PetscInt it = 0;; it++) {
    if (!(f > tol * std::max({Norm3(r), cscale, (PetscReal)1e-300}))) return f == f;
    if (it >= max_it || !Invert3(J, Jinv)) return false;
    PetscReal d[3];
    for (int i = 0; i < 3; i++) d[i] = -(Jinv[i] * phi[0] + Jinv[3 + i] * phi[1] + Jinv[6 + i] * phi[2]);
    // Armijo on ½‖phi‖²: the Newton direction d has slope −‖phi‖², so accept when
    // ‖phi(r + t d)‖² ≤ (1 − 2σt)‖phi(r)‖².
    const PetscReal sigma = 1e-4;
    PetscReal t = 1, trial[3], phit[3], Jt[9], ft = 0;
    bool accepted = false;
    for (int ls = 0; ls < 30; ls++, t *= 0.5) {
      for (int i = 0; i < 3; i++) trial[i] = r[i] + t * d[i];
      FCLocalAlartCurnier(mu, A, c, trial, rn, rt, phit, Jt); // J too: the full step is the rule
      ft = Norm3(phit);
      if (ft * ft <= (1 - 2 * sigma * t) * f * f) {
        accepted = true;
        break;
      }
    }
    if (!accepted) return false;
    std::memcpy(r, trial, sizeof(trial));
    std::memcpy(phi, phit, sizeof(phit));
    std::memcpy(J, Jt, sizeof(Jt));
    f = ft;
  }
}

PetscReal FCLocalResidual(PetscReal mu, const PetscReal A[9], const PetscReal c[3],
                          const PetscReal r[3]) {
  PetscReal u[3];
  MultAdd3(A, r, c, u);
  return std::sqrt(FCNaturalMapSq(mu, r, u));
}

void FCLocalBlockSetUp(const PetscReal A[9], FCLocalKind kind, FCLocalBlock *blk) {
  std::memcpy(blk->A, A, sizeof(blk->A));
  PetscReal a = 0, b = 0;
  blk->sphere = FCLocalIsSphereBlock(A, 1e-10, &a, &b);
  blk->ia = blk->sphere ? 1 / a : 0;
  blk->ib = blk->sphere ? 1 / b : 0;
  // only the local Newton's stick test uses A⁻¹ (and hybrid uses it off sphere blocks only)
  const bool need = kind == FCLocalKind::newton_ac || (kind == FCLocalKind::hybrid && !blk->sphere);
  blk->invertible = need && Invert3(A, blk->Ainv);
  if (!blk->invertible) std::memset(blk->Ainv, 0, sizeof(blk->Ainv));
}

namespace {

// Local Newton with the exact take-off / stick tests first and the projection as fallback.
bool LocalNewton(PetscReal mu, const FCLocalBlock &blk, const PetscReal c[3], PetscReal r[3],
                 const FCLocalParams &prm) {
  if (c[0] >= 0) { // take-off: r = 0 gives û = c + mu‖c_T‖e_N ∈ K*
    r[0] = r[1] = r[2] = 0;
    return true;
  }
  if (blk.invertible) { // stick: u = 0 with r = −A⁻¹c inside K
    PetscReal s[3];
    for (int i = 0; i < 3; i++)
      s[i] = -(blk.Ainv[i] * c[0] + blk.Ainv[3 + i] * c[1] + blk.Ainv[6 + i] * c[2]);
    if (s[0] > 0 && s[1] * s[1] + s[2] * s[2] <= mu * mu * s[0] * s[0]) {
      r[0] = s[0], r[1] = s[1], r[2] = s[2];
      return true;
    }
  }
  PetscReal r0[3] = {r[0], r[1], r[2]};
  if (FCLocalNewtonAC(mu, blk.A, c, r, prm.tol, prm.max_it)) return true;
  // Fallback: the projection from the Newton iterate, or from the start if Newton made it worse.
  if (!(FCLocalResidual(mu, blk.A, c, r) <= FCLocalResidual(mu, blk.A, c, r0)))
    std::memcpy(r, r0, sizeof(r0));
  return FCLocalProjection(mu, blk.A, c, r, prm.tol, 20 * prm.max_it);
}

} // namespace

bool FCLocalSolve(FCLocalKind kind, PetscReal mu, const FCLocalBlock &blk, const PetscReal c[3],
                  PetscReal r[3], const FCLocalParams &prm) {
  switch (kind) {
  case FCLocalKind::analytic:
    if (!blk.sphere) return false;
    FCLocalAnalyticInv(mu, blk.ia, blk.ib, c, r);
    return true;
  case FCLocalKind::hybrid:
    if (blk.sphere) {
      FCLocalAnalyticInv(mu, blk.ia, blk.ib, c, r);
      return true;
    }
    return LocalNewton(mu, blk, c, r, prm);
  case FCLocalKind::newton_ac: return LocalNewton(mu, blk, c, r, prm);
  case FCLocalKind::projection: return FCLocalProjection(mu, blk.A, c, r, prm.tol, 20 * prm.max_it);
  }
  return false;
}

} // namespace delassus
