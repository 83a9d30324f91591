// Alart–Curnier and SOC Fischer–Burmeister functions with generalized Jacobians (see the header).
#include "solvers/local/fc_ncp_functions.hpp"

#include <algorithm>
#include <cmath>

namespace delassus {

namespace {

inline void Zero9(PetscReal M[9]) {
  if (M) std::fill(M, M + 9, (PetscReal)0);
}

// C = A B for column-major 3x3.
inline void MatMult3(const PetscReal A[9], const PetscReal B[9], PetscReal C[9]) {
  for (int j = 0; j < 3; j++)
    for (int i = 0; i < 3; i++)
      C[3 * j + i] = A[i] * B[3 * j] + A[3 + i] * B[3 * j + 1] + A[6 + i] * B[3 * j + 2];
}

// Arrow matrix L_x of the Jordan product (x∘y = L_x y), symmetric.
inline void Arrow(const PetscReal x[3], PetscReal L[9]) {
  L[0] = x[0], L[3] = x[1], L[6] = x[2];
  L[1] = x[1], L[4] = x[0], L[7] = 0;
  L[2] = x[2], L[5] = 0, L[8] = x[0];
}

// Spectral data of w = x∘x + y∘y: eigenvalues l1 <= l2 and the unit direction of w̄.
struct SOCSpectral {
  PetscReal w0, l1, l2, e[2];
};

inline SOCSpectral Spectral(const PetscReal x[3], const PetscReal y[3]) {
  SOCSpectral s;
  s.w0 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
  const PetscReal wb[2] = {2 * (x[0] * x[1] + y[0] * y[1]), 2 * (x[0] * x[2] + y[0] * y[2])};
  const PetscReal n = std::hypot(wb[0], wb[1]);
  s.l1 = std::max(s.w0 - n, (PetscReal)0);
  s.l2 = s.w0 + n;
  if (n > 0) s.e[0] = wb[0] / n, s.e[1] = wb[1] / n;
  else s.e[0] = 1, s.e[1] = 0; // any unit vector: w̄ = 0
  return s;
}

// dphi/dx = I − L_z^{-1} L_x and dphi/dy = I − L_z^{-1} L_y where z = sqrt(w) ∈ int K, using
// L_z^{-1} = P1/a1 + P2/a2 + P⊥/z0 (a_i = sqrt(l_i) the eigenvalues of z, P_i the spectral
// projectors of the cone, P⊥ the projector on the tangential directions orthogonal to w̄).
void SOCFBJacobianInterior(const PetscReal x[3], const PetscReal y[3], PetscReal Dx[9],
                           PetscReal Dy[9]) {
  const SOCSpectral s = Spectral(x, y);
  const PetscReal a1 = std::sqrt(s.l1), a2 = std::sqrt(s.l2), z0 = 0.5 * (a1 + a2);
  const PetscReal v[3] = {1, s.e[0], s.e[1]}; // (1, ŵ); (1, −ŵ) = S v with S = diag(1,−1,−1)
  PetscReal M[9];
  for (int j = 0; j < 3; j++)
    for (int i = 0; i < 3; i++) {
      const PetscReal sij = (i == 0 ? 1 : -1) * (j == 0 ? 1 : -1);
      const PetscReal p2 = 0.5 * v[i] * v[j], p1 = sij * p2;
      const PetscReal pt = (i > 0 && j > 0) ? (i == j ? 1 : 0) - v[i] * v[j] : 0;
      M[3 * j + i] = p1 / a1 + p2 / a2 + pt / z0;
    }
  PetscReal L[9], ML[9];
  Arrow(x, L);
  MatMult3(M, L, ML);
  for (int k = 0; k < 9; k++) Dx[k] = (k % 4 == 0 ? 1 : 0) - ML[k];
  Arrow(y, L);
  MatMult3(M, L, ML);
  for (int k = 0; k < 9; k++) Dy[k] = (k % 4 == 0 ? 1 : 0) - ML[k];
}

// Below l1 < kDegenerate w0 the formula loses its digits (a1 → 0 while P1 L_x → 0): use the
// limit along (x + t e, y + t e) at t = kPath sqrt(w0), accurate to O(kPath).
constexpr PetscReal kDegenerate = 1e-10, kPath = 1e-5;

} // namespace

void FCSOCFischerBurmeister(const PetscReal x[3], const PetscReal y[3], PetscReal phi[3],
                            PetscReal Dx[9], PetscReal Dy[9]) {
  const SOCSpectral s = Spectral(x, y);
  const PetscReal a1 = std::sqrt(s.l1), a2 = std::sqrt(s.l2);
  const PetscReal z[3] = {0.5 * (a1 + a2), 0.5 * (a2 - a1) * s.e[0], 0.5 * (a2 - a1) * s.e[1]};
  for (int i = 0; i < 3; i++) phi[i] = x[i] + y[i] - z[i];
  if (!Dx || !Dy) return;
  if (s.w0 == 0) { // x = y = 0: the limit along (t e, t e)
    Zero9(Dx), Zero9(Dy);
    for (int i = 0; i < 3; i++) Dx[4 * i] = Dy[4 * i] = 1 - 1 / std::sqrt((PetscReal)2);
    return;
  }
  if (s.l1 > kDegenerate * s.w0) {
    SOCFBJacobianInterior(x, y, Dx, Dy);
  } else {
    const PetscReal t = kPath * std::sqrt(s.w0);
    const PetscReal xp[3] = {x[0] + t, x[1], x[2]}, yp[3] = {y[0] + t, y[1], y[2]};
    SOCFBJacobianInterior(xp, yp, Dx, Dy);
  }
}

void FCFischerBurmeisterFunction(PetscReal mu, PetscReal rho, const PetscReal r[3],
                                 const PetscReal u[3], PetscReal F[3], PetscReal A[9],
                                 PetscReal B[9]) {
  Zero9(A), Zero9(B);
  if (mu == 0) { // frictionless: scalar FB in the normal row, r_T = 0
    const PetscReal a = r[0], b = rho * u[0], n = std::hypot(a, b);
    F[0] = a + b - n, F[1] = r[1], F[2] = r[2];
    if (A && B) {
      const PetscReal da = n > 0 ? 1 - a / n : 1 - 1 / std::sqrt((PetscReal)2);
      const PetscReal db = n > 0 ? 1 - b / n : 1 - 1 / std::sqrt((PetscReal)2);
      B[0] = da, A[0] = db * rho, B[4] = B[8] = 1;
    }
    return;
  }
  const PetscReal nt = std::hypot(u[1], u[2]);
  const PetscReal x[3] = {mu * r[0], r[1], r[2]};
  const PetscReal y[3] = {rho * (u[0] + mu * nt), rho * mu * u[1], rho * mu * u[2]};
  PetscReal Dx[9], Dy[9];
  FCSOCFischerBurmeister(x, y, F, (A && B) ? Dx : nullptr, (A && B) ? Dy : nullptr);
  if (!(A && B)) return;
  // B = Dx diag(mu, 1, 1); A = Dy Y_u with Y_u = rho [[1, mu t̂ᵀ], [0, mu I]], t̂ = u_T/‖u_T‖.
  const PetscReal t1 = nt > 0 ? u[1] / nt : 0, t2 = nt > 0 ? u[2] / nt : 0;
  const PetscReal Yu[9] = {rho, 0, 0, rho * mu * t1, rho * mu, 0, rho * mu * t2, 0, rho * mu};
  for (int k = 0; k < 9; k++) B[k] = Dx[k] * (k < 3 ? mu : 1);
  MatMult3(Dy, Yu, A);
}

void FCAlartCurnierFunction(FCACVariant variant, PetscReal mu, const PetscReal rho[3],
                            const PetscReal r[3], const PetscReal u[3], PetscReal F[3],
                            PetscReal A[9], PetscReal B[9]) {
  const bool jac = A && B;
  Zero9(A), Zero9(B);
  // Normal row: r_N − P_{R+}(r_N − rho_N u_N).
  const PetscReal rvn = r[0] - rho[0] * u[0];
  if (rvn >= 0) {
    F[0] = rho[0] * u[0];
    if (jac) A[0] = rho[0];
  } else {
    F[0] = r[0];
    if (jac) B[0] = 1;
  }
  // Tangential rows: r_T − P_D(R)(r_T − rho_T u_T).
  const PetscReal R = mu * std::max((PetscReal)0, variant == FCACVariant::ac ? rvn : r[0]);
  const PetscReal dR_dr = R > 0 ? mu : 0;                                 // dR/dr_N
  const PetscReal dR_du = (R > 0 && variant == FCACVariant::ac) ? -mu * rho[0] : 0; // dR/du_N
  const PetscReal v[2] = {r[1] - rho[1] * u[1], r[2] - rho[2] * u[2]};
  const PetscReal nv = std::hypot(v[0], v[1]);
  if (nv <= R) { // inside the disk: stick, F_T = rho_T u_T
    F[1] = rho[1] * u[1], F[2] = rho[2] * u[2];
    if (jac) A[4] = rho[1], A[8] = rho[2];
  } else if (R > 0) { // slide: F_T = r_T − R v/‖v‖
    const PetscReal n[2] = {v[0] / nv, v[1] / nv};
    F[1] = r[1] - R * n[0], F[2] = r[2] - R * n[1];
    if (jac) {
      // d(v/‖v‖) = G dv with G = (I − n nᵀ)/‖v‖; dv = dr_T − diag(rho_T) du_T.
      const PetscReal G[2][2] = {{(1 - n[0] * n[0]) / nv, -n[0] * n[1] / nv},
                                 {-n[0] * n[1] / nv, (1 - n[1] * n[1]) / nv}};
      for (int i = 0; i < 2; i++) {
        B[i + 1] = -n[i] * dR_dr;
        A[i + 1] = -n[i] * dR_du;
        for (int j = 0; j < 2; j++) {
          B[3 * (j + 1) + i + 1] = (i == j ? 1 : 0) - R * G[i][j];
          A[3 * (j + 1) + i + 1] = R * G[i][j] * rho[j + 1];
        }
      }
    }
  } else { // zero radius, outside: F_T = r_T
    F[1] = r[1], F[2] = r[2];
    if (jac) B[4] = B[8] = 1;
  }
}

} // namespace delassus
