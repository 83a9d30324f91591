// newton_fb: semismooth Newton on the SOC Fischer–Burmeister function of the De Saxcé
// formulation (fc_newton.hpp for the method, fc_ncp_functions.hpp for the function). Its merit
// ½‖F‖² is continuously differentiable, so the bt line search's slope F·J d is exact.
#include "solvers/local/fc_ncp_functions.hpp"
#include "solvers/impls/newton/fc_newton.hpp"

namespace delassus {

namespace {

class FCNewtonFB : public FCNewton {
public:
  explicit FCNewtonFB(MPI_Comm comm) : FCNewton(comm, 0.1) {}

protected:
  void contactFunction(PetscReal mu, const PetscReal rho[3], const PetscReal r[3],
                       const PetscReal u[3], PetscReal F[3], PetscReal A[9],
                       PetscReal B[9]) const override {
    FCFischerBurmeisterFunction(mu, rho[0], r, u, F, A, B);
  }
  const char *functionName() const override { return "Fischer-Burmeister (SOC)"; }
  bool splitRhoAllowed() const override { return false; } // the cone needs one scale
};

} // namespace

std::unique_ptr<FCSolver> FCCreate_newton_fb(MPI_Comm comm) {
  return std::make_unique<FCNewtonFB>(comm);
}

} // namespace delassus
