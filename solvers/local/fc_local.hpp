// Local (one-contact) Coulomb problems: find r in K with u = A r + c satisfying the
// De Saxcé complementarity, A the 3x3 diagonal block of W (column-major as stored in BAIJ).
// The solvers here are shared by nsgs and pjacobi; the per-contact data they need that does
// not change during a solve (A, its inverse, whether A = diag(a,b,b)) is an FCLocalBlock.
#pragma once

#include "solvers/fc.hpp"
#include "solvers/petsc_compat.hpp"

#include <petscmat.h>

#include <cmath>
#include <vector>

namespace delassus {

enum class FCLocalKind { analytic, projection, newton_ac, hybrid };
extern const char *const FCLocalKindNames[]; // "analytic", "projection", "newton_ac", "hybrid"

// True when A = diag(a, b, b) with a, b > 0 to relative tolerance tol; returns a and b.
bool FCLocalIsSphereBlock(const PetscReal A[9], PetscReal tol, PetscReal *a, PetscReal *b);

// Closed form for A = diag(a, b, b): take-off, stick or slide.
void FCLocalAnalytic(PetscReal mu, PetscReal a, PetscReal b, const PetscReal c[3], PetscReal r[3]);

// The same with ia = 1/a, ib = 1/b precomputed; inline because it is the hot path of nsgs.
inline void FCLocalAnalyticInv(PetscReal mu, PetscReal ia, PetscReal ib, const PetscReal c[3],
                               PetscReal r[3]) {
  if (c[0] >= 0) { // take-off: the contact opens without an impulse
    r[0] = r[1] = r[2] = 0;
    return;
  }
  const PetscReal rn = -c[0] * ia, ct2 = c[1] * c[1] + c[2] * c[2], lim = mu * rn;
  r[0] = rn;
  if (ct2 * ib * ib <= lim * lim) { // stick: the impulse that stops sliding lies in the cone
    r[1] = -c[1] * ib;
    r[2] = -c[2] * ib;
  } else { // slide: the tangential impulse is on the cone's boundary, opposite c_T
    const PetscReal f = -lim / std::sqrt(ct2);
    r[1] = f * c[1];
    r[2] = f * c[2];
  }
}

// Projected fixed point r <- P_K(r - rho (A r + c + s)) from the given r; returns false when
// it did not reach tol within max_it.
bool FCLocalProjection(PetscReal mu, const PetscReal A[9], const PetscReal c[3], PetscReal r[3],
                       PetscReal tol, PetscInt max_it);

// Alart–Curnier function of the local problem, phi(r) = [r_N - P_R+(r_N - rn u_N),
// r_T - P_D(mu P_R+(r_N - rn u_N))(r_T - rt u_T)], u = A r + c, and (when J != nullptr) an
// element of its generalized Jacobian d phi / d r (3x3 column-major). Its zeros are the
// solutions of the local Coulomb (De Saxcé) problem.
void FCLocalAlartCurnier(PetscReal mu, const PetscReal A[9], const PetscReal c[3],
                         const PetscReal r[3], PetscReal rn, PetscReal rt, PetscReal phi[3],
                         PetscReal J[9]);

// Semismooth Newton on the Alart–Curnier function with a backtracking (Armijo) line search on
// ½‖phi‖², from the given r; stops when ‖phi‖ ≤ tol·max(‖r‖, rn‖c‖). Returns false when it did
// not converge within max_it or the Jacobian was singular; r is then the best iterate.
bool FCLocalNewtonAC(PetscReal mu, const PetscReal A[9], const PetscReal c[3], PetscReal r[3],
                     PetscReal tol, PetscInt max_it);

// Unscaled local natural-map residual ‖r − P_K(r − (u + [mu‖u_T‖,0,0]))‖, u = A r + c.
PetscReal FCLocalResidual(PetscReal mu, const PetscReal A[9], const PetscReal c[3],
                          const PetscReal r[3]);

// Per-contact constant data of a local solver.
struct FCLocalBlock {
  PetscReal A[9];     // the diagonal block of W, column-major
  PetscReal Ainv[9];  // its inverse (valid when invertible; computed only where `kind` needs it)
  PetscReal ia, ib;   // 1/a, 1/b when sphere
  bool sphere;        // A = diag(a, b, b)
  bool invertible;
};
void FCLocalBlockSetUp(const PetscReal A[9], FCLocalKind kind, FCLocalBlock *blk);

struct FCLocalParams {
  PetscReal tol = 1e-14; // of the iterative local solvers
  PetscInt max_it = 50;  // Newton steps (projection gets 20x as many)
};

// Reads -<prefix><type>_local, <type>_local_tol, <type>_local_max_it (inside an open
// PetscOptionsBegin block of a solver).
PetscErrorCode FCLocalOptions(PetscOptionItems *PetscOptionsObject, const char *type,
                              FCLocalKind *kind, FCLocalParams *prm);

// Solves one local problem with the given kind, from r (warm start). analytic needs a sphere
// block (returns false otherwise); newton_ac first tests the exact take-off (c_N ≥ 0) and
// stick (r = −A⁻¹c in K) solutions, then runs FCLocalNewtonAC and falls back to
// FCLocalProjection when it fails; hybrid is analytic on sphere blocks and newton_ac elsewhere.
// Returns false when the local problem was not solved to tolerance.
bool FCLocalSolve(FCLocalKind kind, PetscReal mu, const FCLocalBlock &blk, const PetscReal c[3],
                  PetscReal r[3], const FCLocalParams &prm);

// Block-CSR view of a SeqBAIJ matrix with block size 3, read in place (no copies): block row
// i has blocks k in [ia[i], ia[i+1]), block column ja[k], entries a + 9k (column-major).
struct FCBlockCSR {
  Mat M = nullptr;
  PetscInt n = 0;
  const PetscInt *ia = nullptr, *ja = nullptr;
  PetscScalar *a = nullptr;
};
PetscErrorCode FCBlockCSRGet(Mat M, const char *name, FCBlockCSR *v);
PetscErrorCode FCBlockCSRRestore(FCBlockCSR *v);
// Index of the diagonal block of every block row (diag[i] = k with ja[k] == i); errors when
// a row has none.
PetscErrorCode FCBlockCSRDiagonal(const FCBlockCSR &v, const char *name, std::vector<PetscInt> *diag);

// The diagonal blocks of the locally owned rows of W (its sparse part, SeqBAIJ or the diagonal
// part of MPIBAIJ, block size 3, plus the low-rank term's), set up for local solves. Errors
// naming the problem when a row has no diagonal block or when `kind` is analytic and a block is
// not diag(a, b, b). nsgs across ranks (solvers/impls/nsgs_ranks.hpp) sweeps on another
// diagonal part (`diag`, same rows) and the low-rank term with C scaled by lowrank_scale.
PetscErrorCode FCLocalBlocksFromProblem(const FCProblem &p, FCLocalKind kind, const char *option,
                                        std::vector<FCLocalBlock> *blocks, Mat diag = nullptr,
                                        PetscReal lowrank_scale = 1);

} // namespace delassus
