// Option readers shared by cases: planes, the piston, list lengths.
#pragma once

#include "engine/world.hpp"

#include <vector>

namespace delassus {

PetscErrorCode CheckListLength(const char *name, size_t got, size_t one, size_t all);
// A list of N bools given as one value (applies to all) or N values; default all false.
PetscErrorCode GetBoolList(const char *name, PetscInt n, std::vector<PetscBool> *v);
// -planes_point, -planes_normal, -planes_velocity, -planes_mu, -planes_names.
PetscErrorCode PlanesFromOptions(World *w);
// -piston_z (its presence, or z0 > 0, activates the piston), -piston_mass (default mass0),
// -piston_force, or -piston_pressure times the given area, -piston_vz.
PetscErrorCode PistonFromOptions(World *w, double z0, double area, double mass0 = 1);

} // namespace delassus
