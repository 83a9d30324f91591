// The frictional-contact (FC) problem and the solver interface, organised like PETSc's KSP:
// one abstract solver, implementations registered by name (solvers/<name>.cpp), chosen at run
// time with -fc_type, configured with options under a prefix (default "fc_").
//
// Problem (FCLIB local form, 3 rows per contact: N, T1, T2):
//   u = W r + q,  û = u + [mu‖u_T‖, 0, 0],  K* ∋ û ⊥ r ∈ K,  K = {‖r_T‖ ≤ mu r_N}.
#pragma once

#include "solvers/petsc_compat.hpp"

#include <petscmat.h>

#include <memory>
#include <string>
#include <vector>

namespace delassus {

// W is the operator every solver multiplies with. It is either MATBAIJ (seq or mpi, block
// size 3, one block row per contact) or, when a body touches very many contacts (the piston),
// the low-rank form W = Ws + U diag(C) U^T as MATLRC: Ws the BAIJ of all other couplings, U
// dense (3 nc x k, rows as W's) with the body's k dofs seen at its contacts, C its k inverse
// masses (a sequential Vec, the same on every rank). Solvers that read blocks take them from
// FCProblemSparse(p) and add the low-rank term themselves, or ask for FCProblemAssembled(p).
struct FCProblem {
  Mat W = nullptr;  // the operator (MATBAIJ, or MATLRC when U is set)
  Mat Ws = nullptr; // low-rank form only: the sparse part (MATBAIJ bs 3)
  Mat U = nullptr;  // low-rank form only: MATDENSE, 3 nc x k
  Vec C = nullptr;  // low-rank form only: k entries
  Vec q = nullptr;  // 3 entries per contact, same layout as W's rows
  Vec mu = nullptr; // one friction coefficient per contact (same row distribution / 3)
  // Decomposed problems (optional): E, local rows and columns (MATSEQBAIJ bs 3), such that
  // W's diagonal part + E is W with every body that contacts of n > 1 ranks touch given n times
  // its inverse mass (1/n of it per rank). nsgs sweeps a rank's contacts on that operator, so
  // that the ranks' answers to one body's motion between two exchanges add up to one answer.
  Mat Esplit = nullptr;
  // Decomposed problems (optional): colour[i] of local row i in 0..colours-1 (empty: one colour).
  // nsgs sweeps the colours one after the other with an exchange between them; the engine
  // colours a contact by the half of its rank's slab it lies in, so that the contacts of
  // different ranks swept between two exchanges share no grain (slabs wider than about three
  // grain diameters), and Esplit splits only a body that contacts of one colour on several
  // ranks touch. The same number of colours on every rank.
  PetscInt colours = 1;
  std::vector<PetscInt> colour;
  // Optional: the order in which sweeping solvers (nsgs) visit the local rows, a permutation of
  // 0..n-1 given by the problem's origin (the engine: contacts by height); empty: row order.
  // Within it, colours still come one after the other.
  std::vector<PetscInt> order;
  PetscInt nc = 0;  // number of contacts (global)
  std::string name; // where it came from (file name, "step 120"), for messages only
};

// Creates W (block size 3, preallocated from per-block-row counts), q and mu on comm.
PetscErrorCode FCProblemCreate(MPI_Comm comm, PetscInt nc_local, const PetscInt *d_nnz,
                               const PetscInt *o_nnz, FCProblem *p);
PetscErrorCode FCProblemDestroy(FCProblem *p);
// Turns the assembled BAIJ W of p into the low-rank form W = Ws + U diag(C) U^T (Ws the BAIJ
// given before; p takes over U and C).
PetscErrorCode FCProblemSetLowRank(FCProblem *p, Mat U, Vec C);
// The BAIJ part: Ws in the low-rank form, W otherwise (borrowed).
inline Mat FCProblemSparse(const FCProblem &p) { return p.U ? p.Ws : p.W; }
// W as one BAIJ (bs 3), the low-rank term added into its blocks: a new reference the caller
// destroys (p.W itself, referenced, when p has no low-rank term). Collective.
PetscErrorCode FCProblemAssembled(const FCProblem &p, Mat *full);

enum class FCReason {
  iterating = 0,
  converged_rtol,
  converged_atol,
  converged_trivial, // nothing to solve (no contacts)
  diverged_max_it,
  diverged_nan,
  diverged_local,       // a local (per-contact) solve failed
  diverged_line_search, // Newton's line search could not decrease the merit function
  diverged_linear_solve,
  diverged_breakdown
};
const char *FCReasonName(FCReason r);
inline bool FCReasonConverged(FCReason r) {
  return r == FCReason::converged_rtol || r == FCReason::converged_atol ||
         r == FCReason::converged_trivial;
}

struct FCResult {
  PetscInt iterations = 0;
  PetscReal residual = 0;   // the chosen residual (-fc_residual) of the returned r
  PetscReal error = 0;      // unscaled natural-map residual e(r)
  FCReason reason = FCReason::iterating;
  PetscReal seconds = 0;
  std::vector<PetscReal> history;         // residual per iteration when monitored / recorded
  std::vector<PetscReal> history_seconds; // wall seconds at each history entry
  std::vector<PetscInt> history_iterations; // iteration of each history entry (checks may skip some)
};

enum class FCResidualKind { plain, siconos };
enum class FCOnFailure { cont, warn, abort };

// Natural-map residual e(r) = ‖r − P_K(r − (u + s))‖₂ with s = [mu‖u_T‖,0,0] per contact
// and u = W r + q (computed here into u). Scaled as `kind` says: plain e/(1+‖q‖),
// siconos e/max(‖q‖,‖r‖,‖u‖). Collective.
PetscErrorCode FCResidual(const FCProblem &p, Vec r, Vec u, FCResidualKind kind,
                          PetscReal *scaled, PetscReal *e);
// Same, when u = W r + q is already known.
PetscErrorCode FCResidualKnownU(const FCProblem &p, Vec r, Vec u, FCResidualKind kind,
                                PetscReal *scaled, PetscReal *e);

class FCSolver {
public:
  explicit FCSolver(MPI_Comm comm) : comm_(comm) {}
  virtual ~FCSolver() = default;
  FCSolver(const FCSolver &) = delete;
  FCSolver &operator=(const FCSolver &) = delete;

  // Reads the common options (-<prefix>rtol, atol, max_it, residual, monitor, view,
  // warm_start, on_failure) and then the implementation's own, in a block of its own.
  PetscErrorCode setFromOptions(const char *prefix = "fc_");
  // The same inside an options block the caller opened with this prefix
  // (FCSolverCreateFromOptions), then checkOptions() after its end (ranges, -view).
  PetscErrorCode setFromOptionsItems(PetscOptionItems *PetscOptionsObject, const char *prefix);
  PetscErrorCode checkOptions();
  virtual PetscErrorCode setUp(const FCProblem &p) {
    (void)p;
    return PETSC_SUCCESS;
  }
  // Solves from the initial r given (zeroed first unless warm_start); on return r and
  // u = W r + q belong together and res holds the independent residual of r.
  PetscErrorCode solve(const FCProblem &p, Vec r, Vec u, FCResult *res);
  PetscErrorCode view(PetscViewer viewer) const;

  const std::string &type() const { return type_; }
  const std::string &prefix() const { return prefix_; }
  PetscReal rtol() const { return rtol_; }
  PetscReal atol() const { return atol_; }
  bool atolGiven() const { return atol_given_; } // -<prefix>atol was in the options
  PetscInt maxIt() const { return max_it_; }
  FCResidualKind residualKind() const { return residual_kind_; }
  bool warmStart() const { return warm_start_; }
  void setTolerances(PetscReal rtol, PetscReal atol, PetscInt max_it) {
    rtol_ = rtol;
    atol_ = atol;
    max_it_ = max_it;
  }
  // The absolute tolerance alone, changed during a run (a composite solver passes it on to
  // all its stages, overriding their own -*_atol).
  virtual void setAtol(PetscReal atol) { atol_ = atol; }
  void setWarmStart(bool w) { warm_start_ = w; }
  void setRecordHistory(bool h) { record_history_ = h; }
  void setOnFailure(FCOnFailure f) { on_failure_ = f; }
  // For composite solvers (fallback): take over another solver's tolerances, iteration cap,
  // residual kind, monitor and history settings (not view, warm start or failure policy).
  void copyCommonSettings(const FCSolver &o) {
    rtol_ = o.rtol_, atol_ = o.atol_, max_it_ = o.max_it_;
    residual_kind_ = o.residual_kind_, monitor_ = o.monitor_, record_history_ = o.record_history_;
  }

  // For implementations: the stopping test on the scaled residual, the monitor line and the
  // history record. Returns the reason (iterating while neither converged nor diverged).
  FCReason checkConvergence(PetscInt it, PetscReal scaled, PetscReal e, FCResult *res) const;

  std::string type_;

protected:
  virtual PetscErrorCode setFromOptionsImpl(PetscOptionItems *PetscOptionsObject) {
    (void)PetscOptionsObject;
    return PETSC_SUCCESS;
  }
  virtual PetscErrorCode solveImpl(const FCProblem &p, Vec r, Vec u, FCResult *res) = 0;
  virtual PetscErrorCode viewImpl(PetscViewer viewer) const {
    (void)viewer;
    return PETSC_SUCCESS;
  }

  MPI_Comm comm_;
  std::string prefix_ = "fc_";
  PetscReal rtol_ = 1e-8, atol_ = 1e-14;
  PetscBool atol_given_ = PETSC_FALSE;
  PetscInt max_it_ = 10000;
  FCResidualKind residual_kind_ = FCResidualKind::plain;
  bool monitor_ = false, view_ = false, warm_start_ = true, record_history_ = false;
  FCOnFailure on_failure_ = FCOnFailure::warn;
  PetscReal t_start_ = 0;
};

using FCSolverCreateFn = std::unique_ptr<FCSolver> (*)(MPI_Comm);

// The registry, a PetscFunctionList (FCList) like KSPList. FCRegisterAll() registers every
// built-in type (fc_register_all.cpp).
extern PetscFunctionList FCList;
PetscErrorCode FCRegister(const char *name, FCSolverCreateFn create);
PetscErrorCode FCRegisterAll();
std::vector<std::string> FCRegisteredTypes(); // sorted
std::string FCRegisteredTypesText();          // the same, space separated (help texts, errors)
// Creates the solver named by -<prefix>type (default "nsgs", read with PetscOptionsFList so
// -help lists the types) and reads its options, all in one options block.
PetscErrorCode FCSolverCreateFromOptions(MPI_Comm comm, const char *prefix,
                                         std::unique_ptr<FCSolver> *solver);
// Creates a solver of the given type (no options read yet).
PetscErrorCode FCSolverCreate(MPI_Comm comm, const char *type, std::unique_ptr<FCSolver> *solver);

// The PetscLogEvent of the whole solve (every solver's own events are registered by itself).
PetscErrorCode FCLogEventsRegister();
extern PetscLogEvent FC_Solve, FC_Residual;

} // namespace delassus
