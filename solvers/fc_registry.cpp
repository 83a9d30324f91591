// The solver registry: name -> factory, like KSPRegister/KSPSetType.
#include "solvers/fc.hpp"

#include <map>

namespace delassus {

PetscLogEvent FC_Solve = 0, FC_Residual = 0;

static std::map<std::string, FCSolverFactory> &registry() {
  static std::map<std::string, FCSolverFactory> r;
  return r;
}

PetscErrorCode FCRegister(const char *name, FCSolverFactory factory) {
  PetscFunctionBeginUser;
  registry()[name] = std::move(factory);
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<std::string> FCRegisteredTypes() {
  std::vector<std::string> names;
  for (auto &kv : registry()) names.push_back(kv.first);
  return names;
}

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
  PetscFunctionBeginUser;
  PetscCall(FCRegisterAll());
  auto it = registry().find(type);
  if (it == registry().end()) {
    std::string known;
    for (auto &kv : registry()) known += " " + kv.first;
    SETERRQ(comm, PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown frictional-contact solver type '%s'; known:%s",
            type, known.c_str());
  }
  *solver = it->second(comm);
  (*solver)->type_ = type;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCSolverCreateFromOptions(MPI_Comm comm, const char *prefix,
                                         std::unique_ptr<FCSolver> *solver) {
  char type[256] = "nsgs";
  PetscFunctionBeginUser;
  PetscCall(FCRegisterAll());
  PetscCall(PetscOptionsGetString(nullptr, prefix, "-type", type, sizeof(type), nullptr));
  PetscCall(FCSolverCreate(comm, type, solver));
  PetscCall((*solver)->setFromOptions(prefix));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
