// In-place block access to W (SeqBAIJ, or the diagonal part of MPIBAIJ) for the solvers that
// work contact by contact, and the per-contact local-solver data built from its diagonal blocks.
#include "solvers/local/fc_local.hpp"

#include "solvers/fc_lowrank.hpp"

#include <algorithm>

#include <string>

namespace delassus {

PetscErrorCode FCBlockCSRGet(Mat M, const char *name, FCBlockCSR *v) {
  PetscBool seqbaij, done;
  PetscInt bs;
  PetscFunctionBeginUser;
  PetscCall(PetscObjectTypeCompare((PetscObject)M, MATSEQBAIJ, &seqbaij));
  PetscCall(MatGetBlockSize(M, &bs));
  PetscCheck(seqbaij && bs == 3, PetscObjectComm((PetscObject)M), PETSC_ERR_SUP,
             "%s: W must be (MPI)BAIJ with block size 3 for contact-wise solvers", name);
  v->M = M;
  PetscCall(MatGetRowIJ(M, 0, PETSC_FALSE, PETSC_TRUE, &v->n, &v->ia, &v->ja, &done));
  PetscCheck(done, PetscObjectComm((PetscObject)M), PETSC_ERR_SUP,
             "%s: MatGetRowIJ failed on W", name);
  PetscCall(MatSeqBAIJGetArray(M, &v->a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCBlockCSRRestore(FCBlockCSR *v) {
  PetscBool done;
  PetscFunctionBeginUser;
  if (!v->M) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(MatSeqBAIJRestoreArray(v->M, &v->a));
  PetscCall(MatRestoreRowIJ(v->M, 0, PETSC_FALSE, PETSC_TRUE, &v->n, &v->ia, &v->ja, &done));
  *v = FCBlockCSR{};
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCBlockCSRDiagonal(const FCBlockCSR &v, const char *name,
                                  std::vector<PetscInt> *diag) {
  PetscFunctionBeginUser;
  diag->assign(v.n, -1);
  for (PetscInt i = 0; i < v.n; i++) {
    for (PetscInt k = v.ia[i]; k < v.ia[i + 1]; k++)
      if (v.ja[k] == i) (*diag)[i] = k;
    PetscCheck((*diag)[i] >= 0, PetscObjectComm((PetscObject)v.M), PETSC_ERR_ARG_WRONG,
               "%s: local contact %" PetscInt_FMT " has no diagonal block in W", name, i);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCLocalOptions(PetscOptionItems *PetscOptionsObject, const char *type,
                              FCLocalKind *kind, FCLocalParams *prm) {
  const std::string t = std::string("-") + type;
  PetscInt ik = (PetscInt)*kind;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsEList((t + "_local").c_str(),
                              "Local 3x3 solver (hybrid: analytic on diag(a,b,b) blocks, "
                              "Newton elsewhere)",
                              "FCLocalSolve", FCLocalKindNames, 4, FCLocalKindNames[ik], &ik,
                              nullptr));
  PetscCall(PetscOptionsReal((t + "_local_tol").c_str(),
                             "Relative tolerance of the iterative local solvers", "FCLocalSolve",
                             prm->tol, &prm->tol, nullptr));
  PetscCall(PetscOptionsInt((t + "_local_max_it").c_str(),
                            "Newton steps of the local solver (projection: 20x as many)",
                            "FCLocalSolve", prm->max_it, &prm->max_it, nullptr));
  PetscCheck(prm->tol > 0 && prm->max_it > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "%s_local_tol and %s_local_max_it must be positive", t.c_str(), t.c_str());
  *kind = (FCLocalKind)ik;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCLocalBlocksFromProblem(const FCProblem &p, FCLocalKind kind, const char *option,
                                        std::vector<FCLocalBlock> *blocks, Mat diag_part,
                                        PetscReal lowrank_scale) {
  Mat Ad, W = FCProblemSparse(p);
  FCBlockCSR v;
  FCLowRankRows lr;
  std::vector<PetscInt> diag;
  const char *name = p.name.c_str();
  PetscFunctionBeginUser;
  PetscCall(FCLowRankRowsGet(p, &lr));
  if (lowrank_scale != 1)
    for (PetscScalar &c : lr.c) c *= lowrank_scale;
  if (diag_part) Ad = diag_part;
  else PetscCall(MatGetDiagonalBlock(W, &Ad));
  PetscCall(FCBlockCSRGet(Ad, name, &v));
  PetscCall(FCBlockCSRDiagonal(v, name, &diag));
  blocks->resize(v.n);
  PetscInt first_general = -1;
  for (PetscInt i = 0; i < v.n; i++) {
    PetscScalar A[9];
    std::copy(v.a + 9 * diag[i], v.a + 9 * diag[i] + 9, A);
    if (lr.k && lr.slot[i] >= 0) FCLowRankAddBlock(lr, lr.slot[i], lr.slot[i], A);
    FCLocalBlockSetUp(A, kind, &(*blocks)[i]);
    if (!(*blocks)[i].sphere && first_general < 0) first_general = i;
  }
  PetscCall(FCBlockCSRRestore(&v));
  if (kind == FCLocalKind::analytic) { // collective, so that every rank stops together
    PetscMPIInt bad = first_general >= 0, any;
    PetscCallMPI(MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, PetscObjectComm((PetscObject)W)));
    PetscCheck(!any, PetscObjectComm((PetscObject)W), PETSC_ERR_ARG_WRONG,
               "%s: %s analytic needs diagonal blocks diag(a,b,b); a contact (local index %" PetscInt_FMT
               " on some rank) has a general block (use hybrid)",
               name, option, first_general);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
