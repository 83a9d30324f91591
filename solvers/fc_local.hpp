// Local (one-contact) Coulomb problems: find r in K with u = A r + c satisfying the
// De Saxcé complementarity, A the 3x3 diagonal block of W (column-major as stored in BAIJ).
#pragma once

#include "petsc_compat.hpp"

namespace delassus {

enum class FCLocalKind { analytic, projection, newton_ac, hybrid };

// True when A = diag(a, b, b) with a, b > 0 to relative tolerance tol; returns a and b.
bool FCLocalIsSphereBlock(const PetscReal A[9], PetscReal tol, PetscReal *a, PetscReal *b);

// Closed form for A = diag(a, b, b): take-off, stick or slide.
void FCLocalAnalytic(PetscReal mu, PetscReal a, PetscReal b, const PetscReal c[3], PetscReal r[3]);

// Projected fixed point r <- P_K(r - rho (A r + c + s)) from the given r; returns false when
// it did not reach tol within max_it.
bool FCLocalProjection(PetscReal mu, const PetscReal A[9], const PetscReal c[3], PetscReal r[3],
                       PetscReal tol, PetscInt max_it);

// Dispatch on kind (hybrid: analytic where the block allows, a general solver elsewhere).
bool FCLocalSolve(FCLocalKind kind, PetscReal mu, const PetscReal A[9], bool sphere_block,
                  PetscReal a, PetscReal b, const PetscReal c[3], PetscReal r[3], PetscReal tol,
                  PetscInt max_it);

} // namespace delassus
