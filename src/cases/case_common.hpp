// Option readers shared by cases: lists, planes, the piston. Each reads inside an options
// block (so -help lists it) and has no side effect; the *Build functions apply what was read.
#pragma once

#include "engine/world.hpp"

#include <string>
#include <vector>

namespace delassus {

PetscErrorCode CheckListLength(const char *name, size_t got, size_t one, size_t all);

// Inside an options block: a comma list of numbers (any length, a multiple of `multiple` when
// > 1); *found false when absent.
PetscErrorCode OptionsRealList(PetscOptionItems *PetscOptionsObject, const char *opt, const char *text,
                               PetscInt multiple, std::vector<PetscReal> *v, bool *found);
// Inside an options block: n bools given as one value (for all) or n values; default all false.
PetscErrorCode OptionsBoolList(PetscOptionItems *PetscOptionsObject, const char *opt, const char *text, PetscInt n,
                               std::vector<PetscBool> *v);

// -planes_point, -planes_normal, -planes_velocity (3 per plane), -planes_mu (1 or 1 per plane).
struct PlanesOptions {
  std::vector<PetscReal> point, normal, velocity, mu;
  bool point_set = false, normal_set = false, velocity_set = false, mu_set = false;
};
PetscErrorCode PlanesSetFromOptions(PlanesOptions *o);
PetscErrorCode PlanesBuild(const PlanesOptions &o, World *w);

// -piston_z (its presence, or z0 > 0 in PistonBuild, activates the piston), -piston_mass,
// -piston_force or -piston_pressure (times the case's area), -piston_vz.
struct PistonOptions {
  PetscReal z = 0, mass = 0, force = 0, pressure = 0, vz = 0;
  PetscBool z_set = PETSC_FALSE, mass_set = PETSC_FALSE, force_set = PETSC_FALSE, pressure_set = PETSC_FALSE,
            vz_set = PETSC_FALSE;
};
PetscErrorCode PistonSetFromOptions(PistonOptions *o);
// The piston at -piston_z (default z0), of -piston_mass (default mass0); its force stays as the
// case set it unless -piston_force or -piston_pressure (area > 0) is given.
PetscErrorCode PistonBuild(const PistonOptions &o, World *w, double z0, double area, double mass0);

} // namespace delassus
