// -case_type packing: a random gas in a box [0,Lx] x [0,Ly) x [0,H], periodic in y, walls at
// x = 0 and x = Lx, a bottom plane, compressed by the piston under -packing_pressure.
#include "cases/case.hpp"
#include "cases/case_common.hpp"
#include "cases/gas.hpp"

namespace delassus {

namespace {

class CasePacking : public Case {
public:
  PetscErrorCode build(World *w) override {
    PetscInt n = 200, seed = 1;
    PetscReal lx = 0.012, ly = 0.012, height = 0.03, rmin = 0.8e-3, rmax = 1e-3, density = 2400,
              pressure = 500, wall_mu = -1;
    PetscFunctionBeginUser;
    PetscOptionsBegin(PETSC_COMM_WORLD, "packing_", "Random packing options", "Case");
    PetscCall(PetscOptionsInt("-n", "Number of grains", "Case", n, &n, nullptr));
    PetscCall(PetscOptionsInt("-seed", "Random seed", "Case", seed, &seed, nullptr));
    PetscCall(PetscOptionsReal("-lx", "Box width (m)", "Case", lx, &lx, nullptr));
    PetscCall(PetscOptionsReal("-ly", "Box length, periodic (m)", "Case", ly, &ly, nullptr));
    PetscCall(PetscOptionsReal("-height", "Height of the gas (m)", "Case", height, &height, nullptr));
    PetscCall(PetscOptionsReal("-r_min", "Smallest radius (m)", "Case", rmin, &rmin, nullptr));
    PetscCall(PetscOptionsReal("-r_max", "Largest radius (m)", "Case", rmax, &rmax, nullptr));
    PetscCall(PetscOptionsReal("-density", "Grain density (kg/m^3)", "Case", density, &density, nullptr));
    PetscCall(PetscOptionsReal("-pressure", "Piston pressure (Pa)", "Case", pressure, &pressure, nullptr));
    PetscCall(PetscOptionsReal("-wall_mu", "Friction of the side walls (default: -world_mu)", "Case", wall_mu,
                               &wall_mu, nullptr));
    PetscOptionsEnd();
    PetscCheck(n > 0 && lx > 0 && ly > 0 && height > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "-packing_n, -packing_lx, -packing_ly, -packing_height must be positive");
    PetscCheck(pressure >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-packing_pressure must be >= 0");
    if (wall_mu < 0) wall_mu = w->mu_spheres;
    w->par.periodic_y = true;
    w->par.y_lo = 0;
    w->par.y_hi = ly;
    auto plane = [&](Vec3 p, Vec3 nrm, double mu, const char *name) {
      Plane pl;
      pl.point = p, pl.normal = nrm, pl.mu = mu, pl.name = name;
      w->planes.push_back(pl);
    };
    plane(Vec3::Zero(), Vec3::UnitZ(), w->mu_spheres, "bottom");
    plane(Vec3::Zero(), Vec3::UnitX(), wall_mu, "left");
    plane(Vec3(lx, 0, 0), -Vec3::UnitX(), wall_mu, "right");
    GasSpec g;
    g.n = n, g.lo = Vec3::Zero(), g.hi = Vec3(lx, ly, height), g.r_min = rmin, g.r_max = rmax, g.density = density;
    g.gap = 0.05 * rmin;
    std::mt19937_64 rng(seed);
    PetscCall(GasFill(g, rng, w));
    double mass = 0;
    for (PetscInt b = 0; b < w->s.size(); b++) mass += 1 / w->s.invm(b);
    w->piston.force = pressure * lx * ly;
    PetscCall(PistonFromOptions(w, height, lx * ly, 0.05 * mass));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
};

} // namespace

std::unique_ptr<Case> CaseCreate_packing() { return std::make_unique<CasePacking>(); }

} // namespace delassus
