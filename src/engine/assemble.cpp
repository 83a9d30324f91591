#include "engine/assemble.hpp"
#include "engine/assemble_blocks.hpp"

#include <algorithm>
#include <numeric>

namespace delassus {

PetscErrorCode SetPistonLowRank(const World &w, Assembly *a) {
  const PetscInt piston = w.pistonId(), nc = w.c.size();
  Mat U;
  Vec C;
  PetscScalar *ua;
  PetscFunctionBeginUser;
  PetscCall(MatCreateDense(PetscObjectComm((PetscObject)a->fc.W), 3 * nc, PETSC_DECIDE, PETSC_DETERMINE, 1, nullptr, &U));
  PetscCall(MatDenseGetArrayWrite(U, &ua));
  std::fill(ua, ua + 3 * nc, 0.0);
  for (PetscInt k = 0; k < nc; k++)
    if (w.c.i[k] == piston) ua[3 * k] = -w.c.n(2, k), ua[3 * k + 1] = -w.c.t1(2, k), ua[3 * k + 2] = -w.c.t2(2, k);
  PetscCall(MatDenseRestoreArrayWrite(U, &ua));
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, 1, &C));
  PetscCall(VecSet(C, 1 / w.piston.mass));
  PetscCall(FCProblemSetLowRank(&a->fc, U, C));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode AssembleRhs(const World &w, const Points &vfree, const Points &wfree, double vzfree, Assembly *a) {
  const Contacts &c = w.c;
  PetscScalar *q, *mu;
  PetscFunctionBeginUser;
  PetscCall(VecGetArray(a->fc.q, &q));
  PetscCall(VecGetArray(a->fc.mu, &mu));
  for (PetscInt k = 0; k < c.size(); k++) {
    Jac Ji, Jj;
    ContactJacobian(w, k, &Ji, &Jj);
    const Vec3 u = Ji * BodyVelocity(w, c.i[k], vfree, wfree, vzfree) + Jj * BodyVelocity(w, c.j[k], vfree, wfree, vzfree);
    q[3 * k] = u(0) + c.gap[k] / w.par.dt;
    q[3 * k + 1] = u(1);
    q[3 * k + 2] = u(2);
    mu[k] = c.mu[k];
  }
  PetscCall(VecRestoreArray(a->fc.mu, &mu));
  PetscCall(VecRestoreArray(a->fc.q, &q));
  PetscFunctionReturn(PETSC_SUCCESS);
}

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
  // Contact point: x_i + R_i n on body i, x_j - R_j n on sphere j; u = v_point,j - v_point,i.
  // omega x (-R n) = R [n]x omega, so both rotational blocks are +R F [n]x (F: rows n, t1, t2),
  // and for the right-handed orthonormal frame (t2 = n x t1) the rows of F [n]x are 0, -t2, t1.
  const double *n = c.n.col(k).data(), *t1 = c.t1.col(k).data(), *t2 = c.t2.col(k).data();
  const PetscInt i = c.i[k], j = c.j[k];
  const double ri = i < w.s.size() ? w.s.radius(i) : 0, rj = w.s.radius(j);
  for (int d = 0; d < 3; d++) {
    (*Jj)(0, d) = n[d], (*Jj)(1, d) = t1[d], (*Jj)(2, d) = t2[d];
    (*Jj)(0, 3 + d) = 0, (*Jj)(1, 3 + d) = rj * -t2[d], (*Jj)(2, 3 + d) = rj * t1[d];
    (*Ji)(0, d) = -n[d], (*Ji)(1, d) = -t1[d], (*Ji)(2, d) = -t2[d];
    (*Ji)(0, 3 + d) = 0, (*Ji)(1, 3 + d) = ri * -t2[d], (*Ji)(2, 3 + d) = ri * t1[d];
  }
}

// W is written straight into PETSc's BAIJ arrays (MatSeqBAIJSetColumnIndices, MatSeqBAIJGetArray)
// instead of one MatSetValuesBlocked per block row as DESIGN.md says: the sorted block columns
// of every row are known here, and the per-block search and copy in MatSetValuesBlocked cost
// more than computing the block. The preallocation (FCProblemCreate) stays exact.
void ContactSweepOrder(const World &w, Assembly *a) {
  std::vector<PetscInt> &order = a->fc.order;
  order.clear();
  if (a->sweep_order == Assembly::SweepOrder::rows) return;
  const Contacts &c = w.c;
  const PetscInt nc = c.size();
  std::vector<double> z(nc); // body j is always a sphere: x_j - R_j n is the contact point
  for (PetscInt k = 0; k < nc; k++) z[k] = w.s.x(2, c.j[k]) - w.s.radius(c.j[k]) * c.n(2, k);
  order.resize(nc);
  std::iota(order.begin(), order.end(), 0);
  const bool down = a->sweep_order == Assembly::SweepOrder::top_down;
  std::stable_sort(order.begin(), order.end(), [&](PetscInt x, PetscInt y) { return down ? z[x] > z[y] : z[x] < z[y]; });
}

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
  const PetscInt piston = w.pistonId();
  const bool lowrank = BodyHasDofs(w, piston) && a->lowrank_min_contacts >= 0 &&
                       wk.start[piston + 1] - wk.start[piston] >= a->lowrank_min_contacts;
  // The low-rank piston couples no blocks of Ws: its contact list is empty for the sparsity.
  auto first = [&](PetscInt b) { return wk.start[b]; };
  auto last = [&](PetscInt b) { return lowrank && b == piston ? wk.start[b] : wk.start[b + 1]; };
  wk.list.resize(wk.start[nb]);
  wk.fill.assign(wk.start.begin(), wk.start.end() - 1);
  for (PetscInt k = 0; k < nc; k++) {
    if (BodyHasDofs(w, c.i[k])) wk.list[wk.fill[c.i[k]]++] = 2 * k;
    if (BodyHasDofs(w, c.j[k])) wk.list[wk.fill[c.j[k]]++] = 2 * k + 1;
  }

  // Block-row sparsity: the contacts sharing a body with dofs, the union of two sorted lists.
  size_t bound = nc;
  for (PetscInt k = 0; k < nc; k++) bound += last(c.i[k]) - first(c.i[k]) + last(c.j[k]) - first(c.j[k]);
  wk.cols.resize(bound);
  wk.code.resize(bound);
  wk.rowptr.resize(nc + 1);
  wk.nnz.resize(nc);
  wk.rowptr[0] = 0;
  PetscInt nz = 0;
  for (PetscInt k = 0; k < nc; k++) {
    const PetscInt *p = wk.list.data() + first(c.i[k]), *pe = wk.list.data() + last(c.i[k]);
    const PetscInt *q = wk.list.data() + first(c.j[k]), *qe = wk.list.data() + last(c.j[k]);
    ForEachCoupled(p, pe, q, qe, [&](PetscInt l, uint8_t code) {
      wk.cols[nz] = l;
      wk.code[nz++] = code;
    });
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
    // W is symmetric (bit for bit: DelassusBlock(l, k) is the transpose of DelassusBlock(k, l)),
    // so a block left of the diagonal is copied from its transpose, computed in an earlier row:
    // the blocks right of row l's diagonal are met in order, as the rows k > l ask for (l, k),
    // and next[l] points at the one asked for next.
    wk.next.resize(nc);
    for (PetscInt k = 0; k < nc; k++) {
      const RowMass m = RowMassOf(w, k, lowrank);
      for (PetscInt e = wk.rowptr[k]; e < wk.rowptr[k + 1]; e++) {
        const PetscInt l = wk.cols[e];
        double *blk = v + 9 * e;
        if (l < k) {
          const double *b = v + 9 * wk.next[l]++;
          blk[0] = b[0], blk[1] = b[3], blk[2] = b[6], blk[3] = b[1], blk[4] = b[4];
          blk[5] = b[7], blk[6] = b[2], blk[7] = b[5], blk[8] = b[8];
          continue;
        }
        DelassusBlock(wk.frame[k].data(), wk.frame[l].data(), m, wk.code[e], blk);
        if (l == k) wk.next[k] = e + 1;
      }
    }
    PetscCall(MatSeqBAIJRestoreArray(a->fc.W, &v));
  }

  PetscCall(AssembleRhs(w, vfree, wfree, vzfree, a));
  ContactSweepOrder(w, a);
  PetscCall(MatAssemblyBegin(a->fc.W, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(a->fc.W, MAT_FINAL_ASSEMBLY));
  if (lowrank) PetscCall(SetPistonLowRank(w, a));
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
