// Registers every built-in solver (like KSPRegisterAll). Each solver file defines its
// FCCreate_<name>; adding one is a line here and a file, nothing else.
#include "solvers/fc.hpp"

namespace delassus {

std::unique_ptr<FCSolver> FCCreate_nsgs(MPI_Comm comm);
std::unique_ptr<FCSolver> FCCreate_pjacobi(MPI_Comm comm);
std::unique_ptr<FCSolver> FCCreate_apgd(MPI_Comm comm);
std::unique_ptr<FCSolver> FCCreate_newton_ac(MPI_Comm comm);
std::unique_ptr<FCSolver> FCCreate_newton_fb(MPI_Comm comm);
std::unique_ptr<FCSolver> FCCreate_fallback(MPI_Comm comm);
std::unique_ptr<FCSolver> FCCreate_admm(MPI_Comm comm);

PetscErrorCode FCRegisterAll() {
  static bool done = false;
  PetscFunctionBeginUser;
  if (done) PetscFunctionReturn(PETSC_SUCCESS);
  done = true;
  PetscCall(FCLogEventsRegister());
  PetscCall(FCRegister("nsgs", FCCreate_nsgs));
  PetscCall(FCRegister("pjacobi", FCCreate_pjacobi));
  PetscCall(FCRegister("apgd", FCCreate_apgd));
  PetscCall(FCRegister("newton_ac", FCCreate_newton_ac));
  PetscCall(FCRegister("newton_fb", FCCreate_newton_fb));
  PetscCall(FCRegister("fallback", FCCreate_fallback));
  PetscCall(FCRegister("admm", FCCreate_admm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
