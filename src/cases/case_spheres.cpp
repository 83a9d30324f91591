// -case_type spheres: bodies listed in the options, for verification cases.
//   -spheres_x x0,y0,z0,x1,...   -spheres_radius r (or one per sphere)   -spheres_density rho
//   -spheres_v / -spheres_omega (3 or 3N)   -spheres_lock_rotation / -spheres_driven (1 or N bools)
//   -planes_point, -planes_normal, -planes_velocity (3 per plane), -planes_mu (1 or 1 per plane)
//   -piston_z, -piston_mass, -piston_force, -piston_vz
#include "cases/case.hpp"
#include "cases/case_common.hpp"

namespace delassus {

namespace {

class CaseSpheres : public Case {
public:
  PetscErrorCode build(World *w) override {
    std::vector<PetscReal> x, rad, v, om;
    bool fx, fr, fv, fo;
    PetscReal density = 2400;
    PetscFunctionBeginUser;
    PetscCall(OptionsGetRealList("-spheres_x", 3, &x, &fx));
    PetscCheck(fx && !x.empty(), PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONGSTATE,
               "-case_type spheres needs -spheres_x x0,y0,z0,x1,y1,z1,...");
    const PetscInt n = (PetscInt)x.size() / 3;
    PetscCall(OptionsGetRealList("-spheres_radius", 0, &rad, &fr));
    PetscCheck(fr, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONGSTATE, "-case_type spheres needs -spheres_radius");
    PetscCall(CheckListLength("-spheres_radius", rad.size(), 1, n));
    PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-spheres_density", &density, nullptr));
    PetscCheck(density > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-spheres_density must be positive, got %g", density);
    PetscCall(OptionsGetRealList("-spheres_v", 3, &v, &fv));
    PetscCall(OptionsGetRealList("-spheres_omega", 3, &om, &fo));
    if (fv) PetscCall(CheckListLength("-spheres_v", v.size(), 3, 3 * n));
    if (fo) PetscCall(CheckListLength("-spheres_omega", om.size(), 3, 3 * n));
    std::vector<PetscBool> lock, driven;
    PetscCall(GetBoolList("-spheres_lock_rotation", n, &lock));
    PetscCall(GetBoolList("-spheres_driven", n, &driven));
    for (PetscInt b = 0; b < n; b++) {
      const double r = rad[rad.size() == 1 ? 0 : b];
      PetscCheck(r > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
                 "-spheres_radius: sphere %" PetscInt_FMT " has radius %g; radii must be positive", b, r);
      const PetscInt k = w->s.add(Vec3(x[3 * b], x[3 * b + 1], x[3 * b + 2]), r, density,
                                  driven[b] ? BodyKind::driven : BodyKind::mobile);
      if (fv) w->s.v.col(k) = Vec3(v[v.size() == 3 ? 0 : 3 * b], v[v.size() == 3 ? 1 : 3 * b + 1],
                                   v[v.size() == 3 ? 2 : 3 * b + 2]);
      if (fo) w->s.w.col(k) = Vec3(om[om.size() == 3 ? 0 : 3 * b], om[om.size() == 3 ? 1 : 3 * b + 1],
                                   om[om.size() == 3 ? 2 : 3 * b + 2]);
      if (driven[b]) w->s.v_drive.col(k) = w->s.v.col(k);
      if (lock[b]) w->s.invI(k) = 0, w->s.w.col(k).setZero();
    }
    PetscCall(PlanesFromOptions(w));
    PetscCall(PistonFromOptions(w, 0, 0));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
};

} // namespace

std::unique_ptr<Case> CaseCreate_spheres() { return std::make_unique<CaseSpheres>(); }

} // namespace delassus
