// The simulated world: spheres (mobile or driven), infinite planes, an optional piston, and
// the contacts between them. Structure-of-arrays, SI units.
#pragma once

#include "solvers/petsc_compat.hpp"

#include <Eigen/Dense>

#include <cstdint>
#include <string>
#include <vector>

namespace delassus {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Points = Eigen::Matrix<double, 3, Eigen::Dynamic>;

enum class BodyKind : int8_t { mobile = 0, driven = 1, plane = 2, piston = 3 };

struct Spheres {
  Points x, v, w;         // position, velocity, angular velocity
  Points v_drive;         // prescribed velocity of driven spheres (ignored for mobile ones)
  Eigen::VectorXd radius; // > 0
  Eigen::VectorXd invm;   // 1/m, 0 for driven spheres
  Eigen::VectorXd invI;   // 1/I (I = 2/5 m R^2), 0 for driven spheres or locked rotation
  std::vector<BodyKind> kind;
  std::vector<PetscInt> dof; // first of 6 columns of H for mobile spheres, -1 otherwise

  PetscInt size() const { return (PetscInt)radius.size(); }
  void resize(PetscInt n);
  PetscInt add(const Vec3 &x, double radius, double density, BodyKind kind);
};

struct Plane {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ(); // unit, pointing into the domain
  Vec3 velocity = Vec3::Zero();
  double mu = 0;
  std::string name;
};

// A frictionless lid: one translational dof along z, normal -e_z, pushed down by force.
struct Piston {
  bool active = false;
  double z = 0, vz = 0, mass = 1, force = 0;
  PetscInt dof = -1;
};

// Contacts of one step, structure-of-arrays. Body ids: spheres 0..N-1, planes N..N+P-1,
// the piston N+P. The normal n points from body i to body j (j is always a sphere).
struct Contacts {
  std::vector<PetscInt> i, j;
  std::vector<uint64_t> key; // persistent id: the sorted body pair
  Points n, t1, t2;          // local frame
  std::vector<double> gap, mu;
  Points r_world; // impulse on body j in world coordinates (warm start across steps)

  PetscInt size() const { return (PetscInt)i.size(); }
  void clear();
  // Room for cap contacts, so that push does not reallocate below that count.
  void reserve(PetscInt cap);
  void push(PetscInt bi, PetscInt bj, const Vec3 &normal, double gap, double mu);
};

struct WorldParams {
  double dt = 1e-4;
  Vec3 gravity = Vec3::Zero();
  double alert = 0.1; // contact enters the problem when its gap < alert * R_min
  bool periodic_y = false;
  double y_lo = 0, y_hi = 1;
  double overlap_tol = 0.01; // initial overlap allowed, fraction of the smaller radius
  // A step moves no driven body farther than guard_fraction x the alert distance, no mobile
  // body (grains, the piston) farther than guard_mobile_fraction x (engine/guard.hpp).
  double guard_fraction = 1.0, guard_mobile_fraction = 4.0;
};

struct World {
  WorldParams par;
  Spheres s;
  std::vector<Plane> planes;
  Piston piston;
  double mu_spheres = 0.2;
  Contacts c;
  double t = 0;
  PetscInt step = 0;
  PetscInt ndof = 0; // columns of H

  PetscInt planeId(PetscInt k) const { return s.size() + k; }
  PetscInt pistonId() const { return s.size() + (PetscInt)planes.size(); }
  // Numbers the dofs of mobile spheres and the piston; call after the bodies are set.
  void numberDofs();
  double ly() const { return par.y_hi - par.y_lo; }
  // Minimum-image difference x_b - x_a in the periodic direction.
  Vec3 delta(const Vec3 &xa, const Vec3 &xb) const;
};

} // namespace delassus
