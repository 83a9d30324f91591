// -case_type packing: a random gas in a box [0,Lx] x [0,Ly) x [0,H], periodic in y, walls at
// x = 0 and x = Lx, a bottom plane, compressed by the piston under -packing_pressure.
#include "cases/case.hpp"
#include "cases/case_common.hpp"
#include "cases/gas.hpp"

namespace delassus {

namespace {

class CasePacking : public Case {
public:
  bool runsDecomposed() const override { return true; } // builds the bodies, steers nothing
  PetscErrorCode setFromOptions() override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(PETSC_COMM_WORLD, "packing_", "Random packing options", "Case");
    PetscCall(PetscOptionsInt("-n", "Number of grains", "Case", n_, &n_, nullptr));
    PetscCall(PetscOptionsInt("-seed", "Random seed", "Case", seed_, &seed_, nullptr));
    PetscCall(PetscOptionsReal("-lx", "Box width (m)", "Case", lx_, &lx_, nullptr));
    PetscCall(PetscOptionsReal("-ly", "Box length, periodic (m)", "Case", ly_, &ly_, nullptr));
    PetscCall(PetscOptionsReal("-height", "Height of the gas (m)", "Case", height_, &height_, nullptr));
    PetscCall(PetscOptionsReal("-r_min", "Smallest radius (m)", "Case", rmin_, &rmin_, nullptr));
    PetscCall(PetscOptionsReal("-r_max", "Largest radius (m)", "Case", rmax_, &rmax_, nullptr));
    PetscCall(PetscOptionsReal("-density", "Grain density (kg/m^3)", "Case", density_, &density_, nullptr));
    PetscCall(PetscOptionsReal("-pressure", "Piston pressure (Pa)", "Case", pressure_, &pressure_, nullptr));
    PetscCall(PetscOptionsReal("-wall_mu", "Friction of the side walls (default: -world_mu)", "Case", wall_mu_,
                               &wall_mu_, nullptr));
    PetscOptionsEnd();
    PetscCall(PistonSetFromOptions(&piston_));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode build(World *w) override {
    PetscFunctionBeginUser;
    PetscCheck(n_ > 0 && lx_ > 0 && ly_ > 0 && height_ > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "-packing_n, -packing_lx, -packing_ly, -packing_height must be positive");
    PetscCheck(pressure_ >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-packing_pressure must be >= 0");
    const double wall_mu = wall_mu_ < 0 ? w->mu_spheres : wall_mu_;
    w->par.periodic_y = true;
    w->par.y_lo = 0;
    w->par.y_hi = ly_;
    auto plane = [&](Vec3 p, Vec3 nrm, double mu, const char *name) {
      Plane pl;
      pl.point = p, pl.normal = nrm, pl.mu = mu, pl.name = name;
      w->planes.push_back(pl);
    };
    plane(Vec3::Zero(), Vec3::UnitZ(), w->mu_spheres, "bottom");
    plane(Vec3::Zero(), Vec3::UnitX(), wall_mu, "left");
    plane(Vec3(lx_, 0, 0), -Vec3::UnitX(), wall_mu, "right");
    GasSpec g;
    g.n = n_, g.lo = Vec3::Zero(), g.hi = Vec3(lx_, ly_, height_), g.r_min = rmin_, g.r_max = rmax_;
    g.density = density_, g.gap = 0.05 * rmin_;
    std::mt19937_64 rng(seed_);
    PetscCall(GasFill(g, rng, w));
    double mass = 0;
    for (PetscInt b = 0; b < w->s.size(); b++) mass += 1 / w->s.invm(b);
    w->piston.force = pressure_ * lx_ * ly_;
    PetscCall(PistonBuild(piston_, w, height_, lx_ * ly_, 0.05 * mass)); // default: 5% of the grains' mass
    PetscFunctionReturn(PETSC_SUCCESS);
  }

private:
  PetscInt n_ = 200, seed_ = 1;
  PetscReal lx_ = 0.012, ly_ = 0.012, height_ = 0.03, rmin_ = 0.8e-3, rmax_ = 1e-3, density_ = 2400, pressure_ = 500,
            wall_mu_ = -1;
  PistonOptions piston_;
};

} // namespace

std::unique_ptr<Case> CaseCreate_packing() { return std::make_unique<CasePacking>(); }

} // namespace delassus
