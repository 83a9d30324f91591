// newton_ac: semismooth Newton on the Alart–Curnier function (fc_newton.hpp for the method,
// fc_ncp_functions.hpp for the function). Variant option:
//   -<p>newton_ac_radius ac|jm   friction-disk radius mu max(0, r_N − rho_N u_N) (Alart–Curnier,
//                                Siconos' default) or mu max(0, r_N) (Jean–Moreau).
#include "solvers/local/fc_ncp_functions.hpp"
#include "solvers/impls/newton/fc_newton.hpp"

namespace delassus {

namespace {

const char *const kRadii[] = {"ac", "jm"};

class FCNewtonAC : public FCNewton {
public:
  explicit FCNewtonAC(MPI_Comm comm) : FCNewton(comm, 0.3) {}

protected:
  void contactFunction(PetscReal mu, const PetscReal rho[3], const PetscReal r[3],
                       const PetscReal u[3], PetscReal F[3], PetscReal A[9],
                       PetscReal B[9]) const override {
    FCAlartCurnierFunction(variant_, mu, rho, r, u, F, A, B);
  }
  const char *functionName() const override { return "Alart-Curnier"; }

  PetscErrorCode setFromOptionsVariant(PetscOptionItems *PetscOptionsObject) override {
    PetscInt iv = (PetscInt)variant_;
    PetscFunctionBeginUser;
    PetscCall(PetscOptionsEList("-newton_ac_radius", "Radius of the friction disk", "FCNewtonAC",
                                kRadii, 2, kRadii[iv], &iv, nullptr));
    variant_ = (FCACVariant)iv;
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscErrorCode viewVariant(PetscViewer v) const override {
    PetscFunctionBeginUser;
    PetscCall(PetscViewerASCIIPrintf(v, "friction-disk radius %s\n", kRadii[(int)variant_]));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

private:
  FCACVariant variant_ = FCACVariant::ac;
};

} // namespace

std::unique_ptr<FCSolver> FCCreate_newton_ac(MPI_Comm comm) {
  return std::make_unique<FCNewtonAC>(comm);
}

} // namespace delassus
