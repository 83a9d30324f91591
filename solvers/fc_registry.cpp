// The solver registry: a PetscFunctionList of constructors, like KSPList with KSPRegister /
// KSPSetType; -<prefix>type is read through PetscOptionsFList, so -help lists the choices.
#include "solvers/fc.hpp"
#include "solvers/function_list.hpp"

namespace delassus {

PetscLogEvent FC_Solve = 0, FC_Residual = 0;
PetscFunctionList FCList = nullptr;

PetscErrorCode FCRegister(const char *name, FCSolverCreateFn create) {
  PetscFunctionBeginUser;
  PetscCall(PetscFunctionListAdd(&FCList, name, create));
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<std::string> FCRegisteredTypes() { return FunctionListNames(FCList); }

std::string FCRegisteredTypesText() { return FunctionListText(FCList); }

PetscErrorCode FCLogEventsRegister() {
  static bool done = false;
  PetscFunctionBeginUser;
  if (done) PetscFunctionReturn(PETSC_SUCCESS);
  PetscClassId id;
  PetscCall(PetscClassIdRegister("FCSolver", &id));
  PetscCall(PetscLogEventRegister("FCSolve", id, &FC_Solve));
  PetscCall(PetscLogEventRegister("FCResidual", id, &FC_Residual));
  done = true;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCSolverCreate(MPI_Comm comm, const char *type, std::unique_ptr<FCSolver> *solver) {
  FCSolverCreateFn create = nullptr;
  PetscFunctionBeginUser;
  PetscCall(FCRegisterAll());
  PetscCall(PetscFunctionListFind(FCList, type, &create));
  PetscCheck(create, comm, PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown frictional-contact solver type '%s'; known: %s", type,
             FCRegisteredTypesText().c_str());
  *solver = create(comm);
  (*solver)->type_ = type;
  PetscFunctionReturn(PETSC_SUCCESS);
}

// One options block, as KSPSetFromOptions: the type first, then the common and the type's own
// options of the solver it created.
PetscErrorCode FCSolverCreateFromOptions(MPI_Comm comm, const char *prefix, std::unique_ptr<FCSolver> *solver) {
  char type[256] = "nsgs";
  PetscFunctionBeginUser;
  PetscCall(FCRegisterAll());
  PetscOptionsBegin(comm, prefix, "Frictional-contact solver options", "FC");
  PetscCall(PetscOptionsFList("-type", "Frictional-contact solver", "FCSolverCreate", FCList, type, type, sizeof(type),
                              nullptr));
  PetscCall(FCSolverCreate(comm, type, solver));
  PetscCall((*solver)->setFromOptionsItems(PetscOptionsObject, prefix));
  PetscOptionsEnd();
  PetscCall((*solver)->checkOptions());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
