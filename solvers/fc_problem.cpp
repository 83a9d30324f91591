// FCProblem creation: W as BAIJ bs 3 with exact preallocation, q and mu matching its rows; the
// low-rank form W = Ws + U diag(C) U^T and W assembled back into one BAIJ.
#include "solvers/fc.hpp"
#include "solvers/fc_lowrank.hpp"

#include <algorithm>
#include <vector>

namespace delassus {

PetscErrorCode FCProblemCreate(MPI_Comm comm, PetscInt nc_local, const PetscInt *d_nnz,
                               const PetscInt *o_nnz, FCProblem *p) {
  PetscFunctionBeginUser;
  PetscCall(FCProblemDestroy(p));
  PetscCall(MatCreate(comm, &p->W));
  PetscCall(MatSetSizes(p->W, 3 * nc_local, 3 * nc_local, PETSC_DETERMINE, PETSC_DETERMINE));
  PetscCall(MatSetType(p->W, MATBAIJ));
  PetscCall(MatSetBlockSize(p->W, 3));
  PetscCall(MatSeqBAIJSetPreallocation(p->W, 3, 0, d_nnz));
  PetscCall(MatMPIBAIJSetPreallocation(p->W, 3, 0, d_nnz, 0, o_nnz));
  PetscCall(MatSetOption(p->W, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(MatCreateVecs(p->W, nullptr, &p->q));
  PetscCall(VecCreateMPI(comm, nc_local, PETSC_DETERMINE, &p->mu));
  PetscCall(VecGetSize(p->mu, &p->nc));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCProblemDestroy(FCProblem *p) {
  PetscFunctionBeginUser;
  PetscCall(MatDestroy(&p->W));
  PetscCall(MatDestroy(&p->Ws));
  PetscCall(MatDestroy(&p->Esplit));
  PetscCall(MatDestroy(&p->U));
  PetscCall(VecDestroy(&p->C));
  PetscCall(VecDestroy(&p->q));
  PetscCall(VecDestroy(&p->mu));
  p->colours = 1;
  p->colour.clear();
  p->order.clear();
  p->nc = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {

// y = z + (Ws + U diag(C) U^T) x: PETSc 3.18's MATLRC has MatMult but no MatMultAdd, which the
// residual, the FCLIB writer and Newton call on W. w (k entries, U's column layout) is composed
// with the matrix so that a solve allocates nothing per product.
PetscErrorCode LRCMultAdd(Mat N, Vec x, Vec z, Vec y) {
  Mat A, U;
  Vec c, w;
  PetscInt lo, hi;
  const PetscScalar *ca;
  PetscScalar *wa;
  PetscFunctionBeginUser;
  PetscCall(MatLRCGetMats(N, &A, &U, &c, nullptr));
  PetscCall(PetscObjectQuery((PetscObject)N, "delassus_lrc_work", (PetscObject *)&w));
  PetscCall(MatMultTranspose(U, x, w));
  PetscCall(VecGetOwnershipRange(w, &lo, &hi));
  PetscCall(VecGetArrayRead(c, &ca));
  PetscCall(VecGetArray(w, &wa));
  for (PetscInt j = lo; j < hi; j++) wa[j - lo] *= ca[j];
  PetscCall(VecRestoreArray(w, &wa));
  PetscCall(VecRestoreArrayRead(c, &ca));
  PetscCall(MatMultAdd(A, x, z, y));
  PetscCall(MatMultAdd(U, w, y, y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode FCProblemSetLowRank(FCProblem *p, Mat U, Vec C) {
  Vec w;
  PetscFunctionBeginUser;
  PetscCheck(!p->U, PetscObjectComm((PetscObject)p->W), PETSC_ERR_ARG_WRONGSTATE,
             "%s: the problem already has a low-rank term", p->name.c_str());
  p->Ws = p->W;
  p->U = U;
  p->C = C;
  PetscCall(MatCreateLRC(p->Ws, U, C, nullptr, &p->W));
  PetscCall(MatSetOperation(p->W, MATOP_MULT_ADD, (void (*)(void))LRCMultAdd));
  PetscCall(MatCreateVecs(U, &w, nullptr));
  PetscCall(PetscObjectCompose((PetscObject)p->W, "delassus_lrc_work", (PetscObject)w));
  PetscCall(VecDestroy(&w));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The contacts where U is nonzero (few: those of the low-rank body) couple densely: their rows
// are gathered on every rank with U's values, and each local one gets the whole set as columns.
PetscErrorCode FCProblemAssembled(const FCProblem &p, Mat *full) {
  PetscFunctionBeginUser;
  if (!p.U) {
    PetscCall(PetscObjectReference((PetscObject)p.W));
    *full = p.W;
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  MPI_Comm comm = PetscObjectComm((PetscObject)p.W);
  PetscInt m, rstart, rend;
  FCLowRankRows lr;
  PetscCall(FCLowRankRowsGet(p, &lr));
  PetscCall(MatGetLocalSize(p.Ws, &m, nullptr));
  PetscCall(MatGetOwnershipRange(p.Ws, &rstart, &rend));
  const PetscInt k = lr.k, cstart = rstart / 3, cend = rend / 3, nb = m / 3;
  std::vector<PetscInt> mine(lr.contact);
  for (PetscInt &i : mine) i += cstart;
  PetscMPIInt size, nmine = (PetscMPIInt)mine.size();
  PetscCallMPI(MPI_Comm_size(comm, &size));
  std::vector<PetscMPIInt> counts(size), displs(size + 1, 0), vcounts(size), vdispls(size, 0);
  PetscCallMPI(MPI_Allgather(&nmine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm));
  for (PetscMPIInt r = 0; r < size; r++) {
    displs[r + 1] = displs[r] + counts[r];
    vcounts[r] = counts[r] * 3 * (PetscMPIInt)k;
    vdispls[r] = displs[r] * 3 * (PetscMPIInt)k;
  }
  FCLowRankRows all; // every rank's low-rank rows, `contact` in global numbering
  all.k = k;
  all.c = lr.c;
  all.contact.resize(displs[size]);
  all.u.resize(3 * k * all.contact.size());
  PetscCallMPI(MPI_Allgatherv(mine.data(), nmine, MPIU_INT, all.contact.data(), counts.data(), displs.data(), MPIU_INT, comm));
  PetscCallMPI(MPI_Allgatherv(lr.u.data(), nmine * 3 * (PetscMPIInt)k, MPIU_SCALAR, all.u.data(), vcounts.data(),
                              vdispls.data(), MPIU_SCALAR, comm));

  // Preallocation: the union of Ws's block columns and, on low-rank rows, all low-rank rows.
  std::vector<PetscInt> dnnz(nb), onnz(nb), cols;
  for (PetscInt b = 0; b < nb; b++) {
    PetscInt ncols;
    const PetscInt *c;
    PetscCall(MatGetRow(p.Ws, 3 * (cstart + b), &ncols, &c, nullptr));
    cols.clear();
    for (PetscInt e = 0; e < ncols; e++) cols.push_back(c[e] / 3);
    PetscCall(MatRestoreRow(p.Ws, 3 * (cstart + b), &ncols, &c, nullptr));
    if (lr.slot[b] >= 0) cols.insert(cols.end(), all.contact.begin(), all.contact.end());
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    for (PetscInt l : cols) (l >= cstart && l < cend ? dnnz : onnz)[b]++;
  }
  PetscCall(MatCreate(comm, full));
  PetscCall(MatSetSizes(*full, m, m, PETSC_DETERMINE, PETSC_DETERMINE));
  PetscCall(MatSetType(*full, MATBAIJ));
  PetscCall(MatSetBlockSize(*full, 3));
  PetscCall(MatXAIJSetPreallocation(*full, 3, dnnz.data(), onnz.data(), nullptr, nullptr));
  PetscCall(MatSetOption(*full, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  for (PetscInt row = rstart; row < rend; row++) {
    PetscInt ncols;
    const PetscInt *c;
    const PetscScalar *v;
    PetscCall(MatGetRow(p.Ws, row, &ncols, &c, &v));
    PetscCall(MatSetValues(*full, 1, &row, ncols, c, v, ADD_VALUES));
    PetscCall(MatRestoreRow(p.Ws, row, &ncols, &c, &v));
  }
  PetscCall(MatSetOption(*full, MAT_ROW_ORIENTED, PETSC_FALSE)); // blocks column-major
  for (PetscInt e = 0; e < (PetscInt)all.contact.size(); e++) {
    if (all.contact[e] < cstart || all.contact[e] >= cend) continue;
    for (PetscInt f = 0; f < (PetscInt)all.contact.size(); f++) {
      PetscScalar blk[9] = {0};
      FCLowRankAddBlock(all, e, f, blk);
      PetscCall(MatSetValuesBlocked(*full, 1, &all.contact[e], 1, &all.contact[f], blk, ADD_VALUES));
    }
  }
  PetscCall(MatAssemblyBegin(*full, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(*full, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
