// Per-contact nonsmooth equations whose zeros are the De Saxcé / Coulomb contact law, with an
// element of their generalized (Clarke / B-) Jacobian, for the semismooth Newton solvers.
//
// For one contact (rows N, T1, T2), given r and u = W r + q, each function returns
//   F(r, u) in R^3,   A = dF/du,   B = dF/dr   (3x3, column-major like BAIJ blocks: (i,j) at 3j+i)
// so that the Jacobian of F(r) = F(r, W r + q) is J = diag(A) W + diag(B) (block row by block
// row: J_ab = A_a W_ab, plus B_a on the diagonal). A and B may be null when only F is wanted.
//
// Alart–Curnier (Alart & Curnier 1991, CMAME 92; Siconos fc3d_AlartCurnier_functions, "STD"):
//   F_N = r_N − max(0, r_N − rho_N u_N)
//   F_T = r_T − P_D(R)(r_T − rho_T u_T),  D(R) the disk of radius R,
//   R = mu max(0, r_N − rho_N u_N)   (ac)   or   R = mu max(0, r_N)   (jm, Jean–Moreau variant).
// On the kinks (r_N − rho_N u_N = 0, ‖r_T − rho_T u_T‖ = R) the returned element is the limit
// from the closed side (contact active / sticking), as in Siconos.
//
// Fischer–Burmeister on the second-order cone (Fukushima, Luo & Tseng 2002; Siconos
// fc3d_FischerBurmeister_functions): with x = (mu r_N, r_T) ∈ K_1 ⇔ r ∈ K_mu and
// y = rho (u_N + mu‖u_T‖, mu u_T) ∈ K_1 ⇔ û ∈ K_mu*, and x·y = rho mu r·û,
//   F = phi(x, y) = x + y − (x∘x + y∘y)^{1/2}    (Jordan product of the Lorentz cone).
// phi is smooth where w = x∘x + y∘y lies in int K_1; on bd K_1 the returned element is the
// limit of the Jacobians along (x + t e, y + t e), t → 0+ (e = (1,0,0)), evaluated at a small
// t; at w = 0 it is (1 − 1/√2) I for both arguments. At u_T = 0 the derivative of ‖u_T‖ is taken
// as 0 (the centre of its subdifferential). mu = 0 decouples: F_N = scalar FB, F_T = r_T.
#pragma once

#include "solvers/petsc_compat.hpp"

namespace delassus {

enum class FCACVariant { ac, jm };

void FCAlartCurnierFunction(FCACVariant variant, PetscReal mu, const PetscReal rho[3],
                            const PetscReal r[3], const PetscReal u[3], PetscReal F[3],
                            PetscReal A[9], PetscReal B[9]);

// rho: one positive scale of the velocity (the SOC reformulation needs the same in all rows).
void FCFischerBurmeisterFunction(PetscReal mu, PetscReal rho, const PetscReal r[3],
                                 const PetscReal u[3], PetscReal F[3], PetscReal A[9],
                                 PetscReal B[9]);

// The SOC Fischer–Burmeister map phi(x, y) in R^3 with dphi/dx and dphi/dy (column-major);
// exposed for the tests.
void FCSOCFischerBurmeister(const PetscReal x[3], const PetscReal y[3], PetscReal phi[3],
                            PetscReal Dx[9], PetscReal Dy[9]);

} // namespace delassus
