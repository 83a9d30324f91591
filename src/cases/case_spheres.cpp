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
  bool runsDecomposed() const override { return true; } // builds the bodies, steers nothing
  PetscErrorCode setFromOptions() override {
    PetscFunctionBeginUser;
    PetscOptionsBegin(PETSC_COMM_WORLD, "spheres_", "Spheres listed one by one (-case_type spheres)", "Case");
    PetscCall(OptionsRealList(PetscOptionsObject, "-x", "Centres x0,y0,z0,x1,y1,z1,... (m)", 3, &x_, &x_set_));
    PetscCall(OptionsRealList(PetscOptionsObject, "-radius", "Radius, one for all or one per sphere (m)", 0, &radius_,
                              &radius_set_));
    PetscCall(PetscOptionsReal("-density", "Density (kg/m^3)", "Case", density_, &density_, nullptr));
    PetscCall(OptionsRealList(PetscOptionsObject, "-v", "Velocity, 3 for all or 3 per sphere (m/s)", 3, &v_, &v_set_));
    PetscCall(OptionsRealList(PetscOptionsObject, "-omega", "Angular velocity, 3 for all or 3 per sphere (rad/s)", 3,
                              &omega_, &omega_set_));
    const PetscInt n = (PetscInt)x_.size() / 3;
    PetscCall(OptionsBoolList(PetscOptionsObject, "-lock_rotation", "No rotation, one for all or one per sphere", n,
                              &lock_));
    PetscCall(OptionsBoolList(PetscOptionsObject, "-driven", "Moves at its given velocity, one for all or one per sphere",
                              n, &driven_));
    PetscOptionsEnd();
    PetscCall(PlanesSetFromOptions(&planes_));
    PetscCall(PistonSetFromOptions(&piston_));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode build(World *w) override {
    PetscFunctionBeginUser;
    PetscCheck(x_set_ && !x_.empty(), PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONGSTATE,
               "-case_type spheres needs -spheres_x x0,y0,z0,x1,y1,z1,...");
    const PetscInt n = (PetscInt)x_.size() / 3;
    PetscCheck(radius_set_, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONGSTATE, "-case_type spheres needs -spheres_radius");
    PetscCall(CheckListLength("-spheres_radius", radius_.size(), 1, n));
    PetscCheck(density_ > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-spheres_density must be positive, got %g",
               density_);
    if (v_set_) PetscCall(CheckListLength("-spheres_v", v_.size(), 3, 3 * n));
    if (omega_set_) PetscCall(CheckListLength("-spheres_omega", omega_.size(), 3, 3 * n));
    for (PetscInt b = 0; b < n; b++) {
      const double r = radius_[radius_.size() == 1 ? 0 : b];
      PetscCheck(r > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
                 "-spheres_radius: sphere %" PetscInt_FMT " has radius %g; radii must be positive", b, r);
      const PetscInt k = w->s.add(Vec3(x_[3 * b], x_[3 * b + 1], x_[3 * b + 2]), r, density_,
                                  driven_[b] ? BodyKind::driven : BodyKind::mobile);
      if (v_set_) w->s.v.col(k) = Column(v_, b);
      if (omega_set_) w->s.w.col(k) = Column(omega_, b);
      if (driven_[b]) w->s.v_drive.col(k) = w->s.v.col(k);
      if (lock_[b]) w->s.invI(k) = 0, w->s.w.col(k).setZero();
    }
    PetscCall(PlanesBuild(planes_, w));
    PetscCall(PistonBuild(piston_, w, 0, 0, 1));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

private:
  // Sphere b's vector from a list of 3 (for all) or 3 per sphere.
  static Vec3 Column(const std::vector<PetscReal> &l, PetscInt b) {
    const size_t at = l.size() == 3 ? 0 : 3 * (size_t)b;
    return Vec3(l[at], l[at + 1], l[at + 2]);
  }

  std::vector<PetscReal> x_, radius_, v_, omega_;
  bool x_set_ = false, radius_set_ = false, v_set_ = false, omega_set_ = false;
  PetscReal density_ = 2400;
  std::vector<PetscBool> lock_, driven_;
  PlanesOptions planes_;
  PistonOptions piston_;
};

} // namespace

std::unique_ptr<Case> CaseCreate_spheres() { return std::make_unique<CaseSpheres>(); }

} // namespace delassus
