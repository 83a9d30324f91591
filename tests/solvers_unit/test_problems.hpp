// Small frictional-contact problems built by hand for the solver unit tests: rigid bodies
// (spheres, boxes) on a fixed plane, W = H M⁻¹ Hᵀ and q = H v_free formed densely with Eigen and
// assembled block by block (MatSetValuesBlocked) into a BAIJ W distributed over the
// communicator; plus the tests' own (dense, independent) residual.
#pragma once

#include "solvers/fc.hpp"

#include <Eigen/Dense>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fctest {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

struct Body {
  Vector3d x, v, omega;
  double inv_mass;
  Matrix3d inv_inertia; // world frame
};

struct Contact {
  int i, j;   // body indices; i = -1 for the fixed plane. Normal from i to j.
  Vector3d p; // contact point
  Vector3d n; // unit normal
  double mu;
};

struct DenseProblem {
  MatrixXd W; // 3nc x 3nc
  VectorXd q; // 3nc
  std::vector<double> mu;
  int nc() const { return (int)mu.size(); }
};

// u = H v: frame rows (n, t1, t2) of the relative velocity of body j with respect to body i.
DenseProblem Assemble(const std::vector<Body> &bodies, const std::vector<Contact> &contacts,
                      double dt, const Vector3d &gravity);

Body Sphere(const Vector3d &x, double R, double m);
Body Box(const Vector3d &x, const Vector3d &half, double m);

// A column of k spheres (radius R, mass m) standing on the plane z = 0.
DenseProblem SphereColumn(int k, double R, double m, double mu, double dt, double g);
// Two spheres side by side on the plane, touching, pushed towards each other and sideways.
DenseProblem TwoSpheresOnPlane(double mu, double dt);
// An n x n square layer of touching spheres on the plane with a second layer in its hollows;
// the top spheres get pseudo-random horizontal velocities (seeded), so contacts stick and slide.
DenseProblem SpherePyramid(int n, double mu, double dt, unsigned seed);
// A box on the plane (4 corner contacts) sliding along x, and (stack = true) a second box on
// top of it (4 more contacts): general diagonal blocks, singular W.
DenseProblem BoxesOnPlane(bool stack, double vx, double mu, double dt);

// The dense problem as an FCProblem on comm (contacts split over the ranks).
PetscErrorCode MakeFCProblem(MPI_Comm comm, const DenseProblem &d, const char *name,
                             delassus::FCProblem *p);
// Solver options as (name without the leading "-" and prefix, value) pairs.
using OptionList = std::vector<std::pair<std::string, std::string>>;
struct SolveResult {
  delassus::FCResult res;
  VectorXd r; // gathered on every rank
};
// Creates a solver of `type`, sets `options` under `prefix` (and clears them again, so tests
// do not leak options into each other), solves d on comm from r = 0 and gathers r.
PetscErrorCode SolveDense(MPI_Comm comm, const DenseProblem &d, const std::string &type,
                          const std::string &prefix, const OptionList &options, SolveResult *out);
// The same from r = *r0 (r0 gathered, as Gather returns it; nullptr: from r = 0).
PetscErrorCode SolveDenseFrom(MPI_Comm comm, const DenseProblem &d, const std::string &type,
                              const std::string &prefix, const OptionList &options, const VectorXd *r0,
                              SolveResult *out);

// All of a distributed Vec on every rank.
VectorXd Gather(Vec v);
// The tests' own natural-map residual e(r) = ‖r − P_K(r − (u + s))‖ with u = W r + q (dense).
double NaturalMapResidual(const DenseProblem &d, const VectorXd &r);
// Per-contact projection onto K_mu, written independently of fc_cone.hpp (by cases).
Vector3d ProjectCone(double mu, const Vector3d &z);

} // namespace fctest
