// The linear split-bottom shear cell (DESIGN.md section 4; Ries, Unger, Wolf, PRE 76 051301).
// Options -sb_*, SI units (lengths in metres). Geometry: the granular region is
// [0, Lx] x [0, Ly) x [0, z_piston], periodic in y. Its bottom (z = 0) and side walls (x = 0,
// x = Lx) are rough surfaces: one layer of glued (driven) grains whose mean top lies on the
// surface, i.e. a glued grain of radius r sits with its centre r - s behind the surface,
// s = r_wall_min + r_wall_max (twice the mean glued radius), on a frictionless back-stop plane
// at distance s behind the surface. Left bottom half (centre x < Lx/2) and left wall move with
// -v_shear e_y, the right ones with +v_shear e_y once shearing starts.
#pragma once

#include "engine/world.hpp"

#include <random>
#include <vector>

namespace delassus {

enum class SBRole : int8_t { mobile = 0, bottom_left, bottom_right, wall_left, wall_right };

enum class SBStopAfter { none = 0, compressed, prepared, preshear };

struct SBParams {
  PetscInt n = 0, seed = 1, windows = 1, rest_steps = 100, rest_max_steps = 20000; // minutes for the small cell, whose stages rest in 1100-2300
  PetscReal r_max = 1e-3, r_min = 0.8e-3, wall_radius = 0, lx = 0.04, ly = 0.0125, height = 0, phi_estimate = 0.6;
  PetscReal density = 2400, v_shear = 0.007, pressure = -1, gas_fraction = 0.3, piston_mass = 0;
  PetscReal compress_velocity = 0.05, rest_piston_velocity = 7e-5, rest_grain_velocity = 3.5e-4, rest_force_tol = 0.01;
  PetscReal prepare_dt = 0;     // time step of the compress and settle stages (0: -world_dt)
  PetscReal prepare_fc_atol = 0; // solver atol of the compress and settle stages (0: -fc_atol)
  PetscReal preshear_lambda = 60, window_lambda = 10, lambda_end = -1, field_dx = 0, field_dz = 0;
  PetscBool gravity = PETSC_FALSE; // -world_gravity, switched on after the compression
  PetscReal g = 9.81;              // its magnitude (recorded as the fields' g even without gravity)
  SBStopAfter stop_after = SBStopAfter::none;
  // Which options were given (defaults that depend on others are derived in SBParamsComplete).
  PetscBool n_set = PETSC_FALSE, height_set = PETSC_FALSE, pressure_set = PETSC_FALSE, lambda_end_set = PETSC_FALSE,
            piston_mass_set = PETSC_FALSE;

  double surface() const; // s: distance of a rough surface in front of its back-stop plane
  double wallRMin() const { return wall_radius > 0 ? wall_radius : r_min; }
  double wallRMax() const { return wall_radius > 0 ? wall_radius : r_max; }
  double area() const { return lx * ly; }
  double meanGrainVolume() const; // of the mobile grains' radius distribution
};

// Reads the -sb_* options and -piston_mass, replacing deprecated names first; no checks, so
// that -help needs nothing else.
PetscErrorCode SBParamsFromOptions(SBParams *p);
// Checks them against each other and derives the defaults that depend on others: N from
// -sb_height, the windows from -sb_lambda_end, the pressure and piston mass; gravity from the
// world's (-world_gravity, which must point down).
PetscErrorCode SBParamsComplete(SBParams *p, const Vec3 &world_gravity);

// Adds the glued layers, the back-stop planes, the gas of mobile grains and the piston to w;
// roles gets one entry per sphere. Returns the gas height (initial piston z).
PetscErrorCode SBBuildCell(const SBParams &p, World *w, std::vector<SBRole> *roles, double *gas_height);

} // namespace delassus
