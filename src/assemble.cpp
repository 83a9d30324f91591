#include "assemble.hpp"

#include <algorithm>

namespace delassus {

namespace {

// What a body contributes to W = H M^-1 H^T: a mobile sphere has inverse mass 1/m on v and 1/I
// on omega, seen at its contact points as c = R^2/I (see ContactJacobian); the piston 1/m_p on
// v_z only; planes and driven spheres nothing (kinematic).
struct BodyMass {
  double m = 0, c = 0;
  bool piston = false;
};

BodyMass MassOf(const World &w, PetscInt b) {
  if (!BodyHasDofs(w, b)) return {};
  if (b < w.s.size()) return {w.s.invm(b), w.s.invI(b) * w.s.radius(b) * w.s.radius(b), false};
  return {1 / w.piston.mass, 0, true};
}

// How block (k, l) couples its contacts, one bit pair per body of k: body i_k is shared (1) and
// is body j of l (2); body j_k is shared (4) and is body j of l (8).
enum : uint8_t { kShareI = 1, kSideI = 2, kShareJ = 4, kSideJ = 8 };

// Block W_kl (column-major, the BAIJ layout). A shared body b with translational signs s_k, s_l
// (+1 as body j, -1 as body i) adds s_k s_l m_b F_k F_l^T + c_b G_k G_l^T for a sphere
// (G = F [n]x, rows 0, -t2, t1) and m_p (F_k e_z)(F_l e_z)^T for the piston. Every entry of
// G_k G_l^T is one of the dot products D = F_k F_l^T.
void DelassusBlock(const double *f, const double *g, const BodyMass &mi, const BodyMass &mj, uint8_t code,
                   double *blk) {
  double a = 0, rot = 0, pis = 0;
  if (code & kShareI) {
    const double s = code & kSideI ? -mi.m : mi.m; // s_k = -1
    if (mi.piston) pis += s;
    else a += s, rot += mi.c;
  }
  if (code & kShareJ) {
    const double s = code & kSideJ ? mj.m : -mj.m; // s_k = +1; j is never the piston
    a += s, rot += mj.c;
  }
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

} // namespace

bool BodyHasDofs(const World &w, PetscInt b) {
  if (b < w.s.size()) return w.s.kind[b] == BodyKind::mobile;
  return b == w.pistonId() && w.piston.active;
}

Vec6 BodyInvMass(const World &w, PetscInt b) {
  Vec6 m = Vec6::Zero();
  if (b < w.s.size()) {
    if (w.s.kind[b] == BodyKind::mobile) m << Vec3::Constant(w.s.invm(b)), Vec3::Constant(w.s.invI(b));
  } else if (b == w.pistonId()) {
    m(2) = 1 / w.piston.mass;
  }
  return m;
}

Vec6 BodyVelocity(const World &w, PetscInt b, const Points &v, const Points &omega, double vz) {
  Vec6 u = Vec6::Zero();
  if (b < w.s.size()) {
    if (w.s.kind[b] == BodyKind::mobile) u << v.col(b), omega.col(b);
    else u.head<3>() = w.s.v_drive.col(b);
  } else if (b == w.pistonId()) {
    u(2) = vz;
  } else {
    u.head<3>() = w.planes[b - w.s.size()].velocity;
  }
  return u;
}

void ContactJacobian(const World &w, PetscInt k, Jac *Ji, Jac *Jj) {
  const Contacts &c = w.c;
  Mat3 F, G;
  F.row(0) = c.n.col(k).transpose();
  F.row(1) = c.t1.col(k).transpose();
  F.row(2) = c.t2.col(k).transpose();
  // Contact point: x_i + R_i n on body i, x_j - R_j n on sphere j; u = v_point,j - v_point,i.
  // omega x (-R n) = R [n]x omega, so both rotational blocks are +R F [n]x, and for the
  // right-handed orthonormal frame (t2 = n x t1) the rows of F [n]x are 0, -t2, t1.
  G.row(0).setZero();
  G.row(1) = -c.t2.col(k).transpose();
  G.row(2) = c.t1.col(k).transpose();
  const PetscInt i = c.i[k], j = c.j[k];
  Jj->leftCols<3>() = F;
  Jj->rightCols<3>() = w.s.radius(j) * G;
  Ji->leftCols<3>() = -F;
  Ji->rightCols<3>() = i < w.s.size() ? (w.s.radius(i) * G).eval() : Mat3::Zero();
}

// W is written straight into PETSc's BAIJ arrays (MatSeqBAIJSetColumnIndices, MatSeqBAIJGetArray)
// instead of one MatSetValuesBlocked per block row as DESIGN.md says: the sorted block columns
// of every row are known here, and the per-block search and copy in MatSetValuesBlocked cost
// more than computing the block. The preallocation (FCProblemCreate) stays exact.
PetscErrorCode AssembleProblem(const World &w, const Points &vfree, const Points &wfree,
                               double vzfree, Assembly *a) {
  PetscFunctionBeginUser;
  const Contacts &c = w.c;
  const PetscInt nc = c.size(), nb = w.pistonId() + 1;
  AssembleWork &wk = a->work;

  // Contacts of each body with dofs, ascending, in CSR (a contact appears under each of its
  // bodies); an entry is 2 l + (1 if the body is j of contact l).
  wk.start.assign(nb + 1, 0);
  for (PetscInt k = 0; k < nc; k++) {
    if (BodyHasDofs(w, c.i[k])) wk.start[c.i[k] + 1]++;
    if (BodyHasDofs(w, c.j[k])) wk.start[c.j[k] + 1]++;
  }
  for (PetscInt b = 0; b < nb; b++) wk.start[b + 1] += wk.start[b];
  wk.list.resize(wk.start[nb]);
  wk.fill.assign(wk.start.begin(), wk.start.end() - 1);
  for (PetscInt k = 0; k < nc; k++) {
    if (BodyHasDofs(w, c.i[k])) wk.list[wk.fill[c.i[k]]++] = 2 * k;
    if (BodyHasDofs(w, c.j[k])) wk.list[wk.fill[c.j[k]]++] = 2 * k + 1;
  }

  // Block-row sparsity: the contacts sharing a body with dofs, the union of two sorted lists.
  size_t bound = nc;
  for (PetscInt k = 0; k < nc; k++) bound += wk.start[c.i[k] + 1] - wk.start[c.i[k]] + wk.start[c.j[k] + 1] - wk.start[c.j[k]];
  wk.cols.resize(bound);
  wk.code.resize(bound);
  wk.rowptr.resize(nc + 1);
  wk.nnz.resize(nc);
  wk.rowptr[0] = 0;
  PetscInt nz = 0;
  for (PetscInt k = 0; k < nc; k++) {
    const PetscInt *p = wk.list.data() + wk.start[c.i[k]], *pe = wk.list.data() + wk.start[c.i[k] + 1];
    const PetscInt *q = wk.list.data() + wk.start[c.j[k]], *qe = wk.list.data() + wk.start[c.j[k] + 1];
    while (p < pe || q < qe) {
      const PetscInt l = std::min(p < pe ? *p >> 1 : PETSC_MAX_INT, q < qe ? *q >> 1 : PETSC_MAX_INT);
      uint8_t code = 0;
      if (p < pe && *p >> 1 == l) code |= kShareI | (*p++ & 1 ? kSideI : 0);
      if (q < qe && *q >> 1 == l) code |= kShareJ | (*q++ & 1 ? kSideJ : 0);
      wk.cols[nz] = l;
      wk.code[nz++] = code;
    }
    if (nz == wk.rowptr[k]) wk.cols[nz] = k, wk.code[nz++] = 0; // no body with dofs: a zero diagonal
    wk.rowptr[k + 1] = nz;
    wk.nnz[k] = nz - wk.rowptr[k];
  }
  PetscCall(FCProblemCreate(PETSC_COMM_SELF, nc, wk.nnz.data(), nullptr, &a->fc));
  a->fc.name = "step " + std::to_string(w.step);

  if (nz > 0) {
    wk.frame.resize(nc);
    for (PetscInt k = 0; k < nc; k++)
      for (int d = 0; d < 3; d++) {
        wk.frame[k][d] = c.n(d, k);
        wk.frame[k][3 + d] = c.t1(d, k);
        wk.frame[k][6 + d] = c.t2(d, k);
      }
    PetscScalar *v;
    PetscCall(MatSeqBAIJSetColumnIndices(a->fc.W, wk.cols.data()));
    PetscCall(MatSeqBAIJGetArray(a->fc.W, &v));
    // Each block from the frames: W comes out exactly symmetric, and reading the frames of
    // the contacts l (72 bytes each) stays in cache better than copying W's transposed blocks.
    for (PetscInt k = 0; k < nc; k++) {
      const BodyMass mi = MassOf(w, c.i[k]), mj = MassOf(w, c.j[k]);
      for (PetscInt e = wk.rowptr[k]; e < wk.rowptr[k + 1]; e++)
        DelassusBlock(wk.frame[k].data(), wk.frame[wk.cols[e]].data(), mi, mj, wk.code[e], v + 9 * e);
    }
    PetscCall(MatSeqBAIJRestoreArray(a->fc.W, &v));
  }

  a->Ji.resize(nc);
  a->Jj.resize(nc);
  PetscScalar *q, *mu;
  PetscCall(VecGetArray(a->fc.q, &q));
  PetscCall(VecGetArray(a->fc.mu, &mu));
  for (PetscInt k = 0; k < nc; k++) {
    ContactJacobian(w, k, &a->Ji[k], &a->Jj[k]);
    const Vec3 u = a->Ji[k] * BodyVelocity(w, c.i[k], vfree, wfree, vzfree) +
                   a->Jj[k] * BodyVelocity(w, c.j[k], vfree, wfree, vzfree);
    q[3 * k] = u(0) + c.gap[k] / w.par.dt;
    q[3 * k + 1] = u(1);
    q[3 * k + 2] = u(2);
    mu[k] = c.mu[k];
  }
  PetscCall(VecRestoreArray(a->fc.mu, &mu));
  PetscCall(VecRestoreArray(a->fc.q, &q));
  PetscCall(MatAssemblyBegin(a->fc.W, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(a->fc.W, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode AssembleH(const World &w, Mat *H, Vec *minv) {
  PetscFunctionBeginUser;
  const Contacts &c = w.c;
  const PetscInt nc = c.size();
  PetscCall(MatCreateSeqAIJ(PETSC_COMM_SELF, 3 * nc, w.ndof, 12, nullptr, H));
  auto dofs = [&](PetscInt b, PetscInt idx[6]) -> int {
    if (b < w.s.size()) {
      if (w.s.kind[b] != BodyKind::mobile) return 0;
      for (int d = 0; d < 6; d++) idx[d] = w.s.dof[b] + d;
      return 6;
    }
    if (b == w.pistonId() && w.piston.active) {
      idx[0] = w.piston.dof;
      return 1;
    }
    return 0;
  };
  for (PetscInt k = 0; k < nc; k++) {
    Jac Ji, Jj;
    ContactJacobian(w, k, &Ji, &Jj);
    const PetscInt rows[3] = {3 * k, 3 * k + 1, 3 * k + 2};
    for (auto [b, J] : {std::pair{c.i[k], &Ji}, std::pair{c.j[k], &Jj}}) {
      PetscInt idx[6];
      const int m = dofs(b, idx);
      if (!m) continue;
      Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> blk =
          m == 6 ? Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>(*J) : J->col(2);
      PetscCall(MatSetValues(*H, 3, rows, m, idx, blk.data(), ADD_VALUES));
    }
  }
  PetscCall(MatAssemblyBegin(*H, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(*H, MAT_FINAL_ASSEMBLY));
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, w.ndof, minv));
  for (PetscInt b = 0; b <= w.pistonId(); b++) {
    PetscInt idx[6];
    const int m = dofs(b, idx);
    const Vec6 im = BodyInvMass(w, b);
    if (m == 6) PetscCall(VecSetValues(*minv, 6, idx, im.data(), INSERT_VALUES));
    if (m == 1) PetscCall(VecSetValue(*minv, idx[0], im(2), INSERT_VALUES));
  }
  PetscCall(VecAssemblyBegin(*minv));
  PetscCall(VecAssemblyEnd(*minv));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
