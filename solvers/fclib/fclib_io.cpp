// FCLIB in and out for FCProblem: PETSc side (distribution, BAIJ conversion, gathering).
// The file itself is read and written by libfclib in fclib_raw.cpp, on rank 0 only.
#include "solvers/fclib/fclib_io.hpp"

#include "solvers/fclib/fclib_raw.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

namespace delassus {

namespace {

template <class T> MPI_Datatype MPIType();
template <> MPI_Datatype MPIType<int>() { return MPI_INT; }
template <> MPI_Datatype MPIType<double>() { return MPI_DOUBLE; }
template <> MPI_Datatype MPIType<char>() { return MPI_CHAR; }

template <class T> PetscErrorCode Bcast(MPI_Comm comm, std::vector<T> *v) {
  PetscFunctionBeginUser;
  long n = (long)v->size();
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_LONG, 0, comm));
  v->resize(n);
  if (n) PetscCallMPI(MPI_Bcast(v->data(), (int)n, MPIType<T>(), 0, comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Bcast(MPI_Comm comm, std::string *s) {
  std::vector<char> c(s->begin(), s->end());
  PetscFunctionBeginUser;
  PetscCall(Bcast(comm, &c));
  s->assign(c.begin(), c.end());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The whole of v on rank 0 (empty elsewhere).
PetscErrorCode GatherToZero(Vec v, std::vector<double> *out) {
  VecScatter sc;
  Vec v0;
  PetscInt n;
  const PetscScalar *a;
  PetscFunctionBeginUser;
  PetscCall(VecScatterCreateToZero(v, &sc, &v0));
  PetscCall(VecScatterBegin(sc, v, v0, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(sc, v, v0, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecGetLocalSize(v0, &n));
  PetscCall(VecGetArrayRead(v0, &a));
  out->assign(a, a + n);
  PetscCall(VecRestoreArrayRead(v0, &a));
  PetscCall(VecScatterDestroy(&sc));
  PetscCall(VecDestroy(&v0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The point rows of W (all of them on rank 0, none elsewhere) as compressed rows.
PetscErrorCode GatherRowsToZero(Mat W, fclib_raw::Local *L) {
  MPI_Comm comm = PetscObjectComm((PetscObject)W);
  PetscMPIInt size, rank;
  PetscInt N;
  Mat *sub = nullptr, A = W;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(MatGetSize(W, &N, nullptr));
  if (size > 1) {
    IS is;
    PetscCall(ISCreateStride(PETSC_COMM_SELF, rank == 0 ? N : 0, 0, 1, &is));
    PetscCall(MatCreateSubMatrices(W, 1, &is, &is, MAT_INITIAL_MATRIX, &sub));
    PetscCall(ISDestroy(&is));
    A = sub[0];
  }
  if (rank == 0) {
    L->n = (int)N;
    L->rowptr.assign(1, 0);
    L->col.clear();
    L->val.clear();
    for (PetscInt i = 0; i < N; i++) {
      PetscInt nc;
      const PetscInt *cols;
      const PetscScalar *vals;
      PetscCall(MatGetRow(A, i, &nc, &cols, &vals));
      L->col.insert(L->col.end(), cols, cols + nc);
      L->val.insert(L->val.end(), vals, vals + nc);
      PetscCall(MatRestoreRow(A, i, &nc, &cols, &vals));
      L->rowptr.push_back((int)L->col.size());
    }
  }
  if (sub) PetscCall(MatDestroySubMatrices(1, &sub));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// r and u = W r + q gathered to rank 0.
PetscErrorCode GatherSolution(const FCProblem &p, Vec r, Vec u, fclib_raw::Solution *s) {
  Vec w = nullptr;
  PetscFunctionBeginUser;
  if (!u) {
    PetscCall(VecDuplicate(p.q, &w));
    PetscCall(MatMultAdd(p.W, r, p.q, w));
    u = w;
  }
  PetscCall(GatherToZero(r, &s->r));
  PetscCall(GatherToZero(u, &s->u));
  PetscCall(VecDestroy(&w));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Copies this rank's part [lo, hi) of the full array into v.
PetscErrorCode SetLocalPart(Vec v, const std::vector<double> &all) {
  PetscInt lo, hi;
  PetscScalar *a;
  PetscFunctionBeginUser;
  PetscCall(VecGetOwnershipRange(v, &lo, &hi));
  PetscCall(VecGetArray(v, &a));
  std::copy(all.begin() + lo, all.begin() + hi, a);
  PetscCall(VecRestoreArray(v, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode FCProblemLoadFCLIB(MPI_Comm comm, const char *path, FCProblem *p) {
  PetscMPIInt rank;
  fclib_raw::Local L;
  std::string err;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    PetscCall(FCLIBCheckFile(path, false, false, nullptr, &err));
    if (err.empty()) err = fclib_raw::ReadLocal(path, &L);
  }
  PetscCall(Bcast(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_READ, "FCLIB file '%s': %s", path, err.c_str());
  PetscCallMPI(MPI_Bcast(&L.n, 1, MPI_INT, 0, comm));
  PetscCall(Bcast(comm, &L.rowptr));
  PetscCall(Bcast(comm, &L.col));
  PetscCall(Bcast(comm, &L.val));
  PetscCall(Bcast(comm, &L.q));
  PetscCall(Bcast(comm, &L.mu));

  // Contact (block) rows [lo, hi) are this rank's; blocks are counted for exact preallocation.
  PetscInt nc = L.n / 3, nloc = PETSC_DECIDE, hi;
  PetscCall(PetscSplitOwnership(comm, &nloc, &nc));
  PetscCallMPI(MPI_Scan(&nloc, &hi, 1, MPIU_INT, MPI_SUM, comm));
  const PetscInt lo = hi - nloc;
  std::vector<PetscInt> d_nnz(nloc), o_nnz(nloc);
  for (PetscInt a = lo; a < hi; a++) {
    std::set<PetscInt> blocks = {a}; // the diagonal block always exists (nsgs reads it)
    for (PetscInt i = 3 * a; i < 3 * a + 3; i++)
      for (int k = L.rowptr[i]; k < L.rowptr[i + 1]; k++) blocks.insert(L.col[k] / 3);
    for (PetscInt b : blocks) (b >= lo && b < hi ? d_nnz : o_nnz)[a - lo]++;
  }
  PetscCall(FCProblemCreate(comm, nloc, d_nnz.data(), o_nnz.data(), p));
  const PetscScalar zero[9] = {0};
  std::vector<PetscInt> cols;
  for (PetscInt a = lo; a < hi; a++) {
    PetscCall(MatSetValuesBlocked(p->W, 1, &a, 1, &a, zero, ADD_VALUES));
    for (PetscInt i = 3 * a; i < 3 * a + 3; i++) {
      const int b = L.rowptr[i], e = L.rowptr[i + 1];
      cols.assign(L.col.begin() + b, L.col.begin() + e);
      // ADD: a duplicated (row, col) entry sums, as in u = W r + q computed from the CSR.
      PetscCall(MatSetValues(p->W, 1, &i, e - b, cols.data(), L.val.data() + b, ADD_VALUES));
    }
  }
  PetscCall(MatAssemblyBegin(p->W, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(p->W, MAT_FINAL_ASSEMBLY));
  PetscCall(SetLocalPart(p->q, L.q));
  PetscCall(SetLocalPart(p->mu, L.mu));
  p->name = std::filesystem::path(path).stem().string();
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCProblemWriteFCLIB(const FCProblem &p, const char *path, Vec r_solution,
                                   Vec u_solution, Vec r_guess) {
  MPI_Comm comm = PetscObjectComm((PetscObject)p.W);
  PetscMPIInt rank;
  fclib_raw::Local L;
  fclib_raw::Solution sol, guess;
  std::string err;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCheck(p.nc > 0, comm, PETSC_ERR_ARG_WRONG, "writing FCLIB file '%s': %s has no contacts (FCLIB cannot store an empty problem)",
             path, p.name.c_str());
  Mat W; // FCLIB stores W itself: the low-rank term goes back into its blocks
  PetscCall(FCProblemAssembled(p, &W));
  PetscCall(GatherRowsToZero(W, &L));
  PetscCall(MatDestroy(&W));
  PetscCall(GatherToZero(p.q, &L.q));
  PetscCall(GatherToZero(p.mu, &L.mu));
  if (r_solution) PetscCall(GatherSolution(p, r_solution, u_solution, &sol));
  if (r_guess) PetscCall(GatherSolution(p, r_guess, nullptr, &guess));
  if (rank == 0) {
    L.title = p.name;
    L.description = "delassus frictional-contact problem: rows (N, T1, T2) per contact, u = W r + q";
    std::error_code ec;
    std::filesystem::remove(path, ec); // libfclib refuses to write into an existing problem
    err = fclib_raw::WriteLocal(path, L, r_solution ? &sol : nullptr, r_guess ? &guess : nullptr);
  }
  PetscCall(Bcast(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_WRITE, "writing FCLIB file '%s': %s", path, err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCSolutionLoadFCLIB(const FCProblem &p, const char *path, FCLIBSolutionKind which,
                                   Vec r, Vec u) {
  MPI_Comm comm = PetscObjectComm((PetscObject)p.W);
  PetscMPIInt rank;
  PetscInt n;
  fclib_raw::Solution s;
  std::string err;
  const bool guess = which == FCLIBSolutionKind::guess;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(VecGetSize(p.q, &n));
  if (rank == 0) {
    PetscInt rows;
    PetscCall(FCLIBCheckFile(path, !guess, guess, &rows, &err));
    if (err.empty() && rows != n)
      err = "its problem has " + std::to_string(rows / 3) + " contacts, this one " + std::to_string(n / 3);
    if (err.empty()) err = fclib_raw::ReadSolution(path, guess, (int)n, &s);
  }
  PetscCall(Bcast(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_READ, "FCLIB file '%s' (%s): %s", path,
             guess ? "/guesses" : "/solution", err.c_str());
  PetscCall(Bcast(comm, &s.r));
  PetscCall(Bcast(comm, &s.u));
  PetscCall(SetLocalPart(r, s.r));
  if (u) PetscCall(SetLocalPart(u, s.u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
