// The blocks of W = H M^-1 H^T shared by the one-rank assembly (assemble.cpp) and the
// decomposed one (assemble_decomposed.cpp): the same arithmetic, so both give the same blocks.
#pragma once

#include "engine/assemble.hpp"

#include <algorithm>

namespace delassus {

// What the two bodies of contact k contribute to its blocks of W = H M^-1 H^T: a mobile sphere
// has inverse mass 1/m on v and 1/I on omega, seen at its contact points as R^2/I (see
// ContactJacobian); the piston (always body i) 1/m_p on v_z only; planes and driven spheres
// nothing (kinematic).
struct RowMass {
  double ti = 0, pi = 0, ci = 0; // body i: translational (sphere), piston, rotational
  double tj = 0, cj = 0;         // body j, always a sphere
};

inline RowMass RowMassOf(const World &w, PetscInt k, bool lowrank_piston) {
  const Spheres &s = w.s;
  const PetscInt i = w.c.i[k], j = w.c.j[k];
  RowMass m;
  if (BodyHasDofs(w, i)) {
    if (i < s.size()) m.ti = s.invm(i), m.ci = s.invI(i) * s.radius(i) * s.radius(i);
    else if (!lowrank_piston) m.pi = 1 / w.piston.mass;
  }
  if (BodyHasDofs(w, j)) m.tj = s.invm(j), m.cj = s.invI(j) * s.radius(j) * s.radius(j);
  return m;
}

// How block (k, l) couples its contacts, one bit pair per body of k: body i_k is shared (1) and
// is body j of l (2); body j_k is shared (4) and is body j of l (8).
enum : uint8_t { kShareI = 1, kSideI = 2, kShareJ = 4, kSideJ = 8 };

// Block W_kl (column-major, the BAIJ layout). A shared body b with translational signs s_k, s_l
// (+1 as body j, -1 as body i) adds s_k s_l m_b F_k F_l^T + c_b G_k G_l^T for a sphere
// (G = F [n]x, rows 0, -t2, t1) and m_p (F_k e_z)(F_l e_z)^T for the piston. Every entry of
// G_k G_l^T is one of the dot products D = F_k F_l^T.
inline void DelassusBlock(const double *f, const double *g, const RowMass &m, uint8_t code, double *blk) {
  // The code bits select the terms by arithmetic: the shared body changes irregularly along a row.
  const double shi = code & kShareI, si = 1.0 - (code & kSideI);                  // s_k = -1
  const double shj = (code & kShareJ) >> 2, sj = double((code & kSideJ) >> 2) - 1; // s_k = +1
  const double a = shi * si * m.ti + shj * sj * m.tj, rot = shi * m.ci + shj * m.cj, pis = shi * si * m.pi;
  const double d00 = f[0] * g[0] + f[1] * g[1] + f[2] * g[2], d01 = f[0] * g[3] + f[1] * g[4] + f[2] * g[5],
               d02 = f[0] * g[6] + f[1] * g[7] + f[2] * g[8], d10 = f[3] * g[0] + f[4] * g[1] + f[5] * g[2],
               d11 = f[3] * g[3] + f[4] * g[4] + f[5] * g[5], d12 = f[3] * g[6] + f[4] * g[7] + f[5] * g[8],
               d20 = f[6] * g[0] + f[7] * g[1] + f[8] * g[2], d21 = f[6] * g[3] + f[7] * g[4] + f[8] * g[5],
               d22 = f[6] * g[6] + f[7] * g[7] + f[8] * g[8];
  blk[0] = a * d00, blk[1] = a * d10, blk[2] = a * d20;
  blk[3] = a * d01, blk[4] = a * d11 + rot * d22, blk[5] = a * d21 - rot * d12;
  blk[6] = a * d02, blk[7] = a * d12 - rot * d21, blk[8] = a * d22 + rot * d11;
  if (pis != 0)
    for (int q = 0; q < 3; q++)
      for (int r = 0; r < 3; r++) blk[3 * q + r] += pis * f[3 * r + 2] * g[3 * q + 2];
}

// Calls f(l, code) for every contact l sharing a body with dofs with contact k, ascending l:
// the union of the sorted lists [p, pe) and [q, qe) of k's bodies i and j (entries 2 l + 1
// when the body is body j of l).
template <class F>
inline void ForEachCoupled(const PetscInt *p, const PetscInt *pe, const PetscInt *q, const PetscInt *qe, F f) {
  while (p < pe || q < qe) {
    const PetscInt l = std::min(p < pe ? *p >> 1 : PETSC_MAX_INT, q < qe ? *q >> 1 : PETSC_MAX_INT);
    uint8_t code = 0;
    if (p < pe && *p >> 1 == l) code |= kShareI | (*p++ & 1 ? kSideI : 0);
    if (q < qe && *q >> 1 == l) code |= kShareJ | (*q++ & 1 ? kSideJ : 0);
    f(l, code);
  }
}

// FCProblem::Esplit of a decomposed assembly (engine/assemble_split.cpp), from the work's
// contact lists (remote contact nc + m owned by rank grank[m], of colour gcolour[m]) and
// a->fc's colours.
PetscErrorCode AssembleMassSplit(const World &w, const Decomposition &dec, const std::vector<PetscMPIInt> &grank,
                                 const std::vector<PetscInt> &gcolour, Assembly *a);

// q = H v_free + [g/dt, 0, 0] and mu of every contact of w (rows as W's, local numbering).
PetscErrorCode AssembleRhs(const World &w, const Points &vfree, const Points &wfree, double vzfree, Assembly *a);
// U's one column, the piston's v_z seen at its contacts (u_k = -F_k e_z v_z: it is body i), and
// C = 1/m_p: W becomes Ws + U C U^T (U on W's communicator, rows as W's).
PetscErrorCode SetPistonLowRank(const World &w, Assembly *a);

} // namespace delassus
