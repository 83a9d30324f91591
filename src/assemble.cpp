#include "assemble.hpp"

#include <algorithm>

namespace delassus {

namespace {
Mat3 cross(const Vec3 &a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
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
  Mat3 F;
  F.row(0) = c.n.col(k).transpose();
  F.row(1) = c.t1.col(k).transpose();
  F.row(2) = c.t2.col(k).transpose();
  const Vec3 n = c.n.col(k);
  const PetscInt i = c.i[k], j = c.j[k];
  // Contact point: x_i + R_i n on body i, x_j - R_j n on sphere j; u = v_point,j - v_point,i.
  // omega x (-R n) = R [n]x omega, so both rotational blocks are +F R [n]x.
  Jj->leftCols<3>() = F;
  Jj->rightCols<3>() = w.s.radius(j) * F * cross(n);
  Ji->leftCols<3>() = -F;
  Ji->rightCols<3>() = i < w.s.size() ? (w.s.radius(i) * F * cross(n)).eval() : Mat3::Zero();
}

PetscErrorCode AssembleProblem(const World &w, const Points &vfree, const Points &wfree,
                               double vzfree, Assembly *a) {
  PetscFunctionBeginUser;
  const Contacts &c = w.c;
  const PetscInt nc = c.size(), nb = w.pistonId() + 1;
  a->Ji.resize(nc);
  a->Jj.resize(nc);
  for (PetscInt k = 0; k < nc; k++) ContactJacobian(w, k, &a->Ji[k], &a->Jj[k]);

  // Contacts of each body with dofs, in CSR (a contact appears under each of its bodies).
  std::vector<PetscInt> start(nb + 1, 0), list(2 * nc);
  for (PetscInt k = 0; k < nc; k++) {
    if (BodyHasDofs(w, c.i[k])) start[c.i[k] + 1]++;
    if (BodyHasDofs(w, c.j[k])) start[c.j[k] + 1]++;
  }
  for (PetscInt b = 0; b < nb; b++) start[b + 1] += start[b];
  {
    std::vector<PetscInt> fill(start.begin(), start.end() - 1);
    for (PetscInt k = 0; k < nc; k++) {
      if (BodyHasDofs(w, c.i[k])) list[fill[c.i[k]]++] = k;
      if (BodyHasDofs(w, c.j[k])) list[fill[c.j[k]]++] = k;
    }
  }
  auto jacOf = [&](PetscInt k, PetscInt b) -> const Jac & { return c.i[k] == b ? a->Ji[k] : a->Jj[k]; };

  // Block-row sparsity: contacts sharing a body with dofs (exact counts for preallocation).
  std::vector<PetscInt> rowptr(nc + 1, 0), cols;
  cols.reserve(8 * nc);
  for (PetscInt k = 0; k < nc; k++) {
    const size_t first = cols.size();
    for (PetscInt b : {c.i[k], c.j[k]})
      if (BodyHasDofs(w, b)) cols.insert(cols.end(), list.begin() + start[b], list.begin() + start[b + 1]);
    std::sort(cols.begin() + first, cols.end());
    cols.erase(std::unique(cols.begin() + first, cols.end()), cols.end());
    if (cols.size() == first) cols.push_back(k); // isolated contact: keep the (zero) diagonal
    rowptr[k + 1] = (PetscInt)cols.size();
  }
  std::vector<PetscInt> nnz(nc);
  for (PetscInt k = 0; k < nc; k++) nnz[k] = rowptr[k + 1] - rowptr[k];
  PetscCall(FCProblemCreate(PETSC_COMM_SELF, nc, nnz.data(), nullptr, &a->fc));
  a->fc.name = "step " + std::to_string(w.step);

  // Values, one block row at a time: W_kl = sum over shared bodies b of J_kb M_b^-1 J_lb^T.
  std::vector<PetscScalar> vals;
  PetscScalar *q, *mu;
  PetscCall(VecGetArray(a->fc.q, &q));
  PetscCall(VecGetArray(a->fc.mu, &mu));
  for (PetscInt k = 0; k < nc; k++) {
    const PetscInt nk = nnz[k], *ck = cols.data() + rowptr[k];
    vals.assign(9 * nk, 0.0);
    Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>, 0, Eigen::OuterStride<>> row(
        vals.data(), 3, 3 * nk, Eigen::OuterStride<>(3 * nk));
    for (PetscInt b : {c.i[k], c.j[k]}) {
      if (!BodyHasDofs(w, b)) continue;
      const Jac JM = jacOf(k, b) * BodyInvMass(w, b).asDiagonal();
      for (PetscInt p = start[b]; p < start[b + 1]; p++) {
        const PetscInt l = list[p];
        const PetscInt pos = (PetscInt)(std::lower_bound(ck, ck + nk, l) - ck);
        row.middleCols<3>(3 * pos) += JM * jacOf(l, b).transpose();
      }
    }
    PetscCall(MatSetValuesBlocked(a->fc.W, 1, &k, nk, ck, vals.data(), INSERT_VALUES));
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
