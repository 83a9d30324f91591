// Contact detection: cell list (linear in N, periodic in y) for sphere pairs, a direct pass
// for planes and the piston. Keeps last step's impulses by persistent contact id.
#pragma once

#include "engine/decomp.hpp"
#include "engine/world.hpp"

namespace delassus {

// Buffers of one detection, kept from step to step: once warm, a step allocates no fresh
// memory (every fresh page costs a page fault, which is slow on the VMs this runs on).
struct DetectWork {
  struct Pair {
    PetscInt lo, hi; // sphere indices, lo < hi
    Vec3 d;          // x_hi - x_lo (periodic image)
    double dist, gap;
  };
  Contacts previous;                  // last step's contacts while this step's are built
  std::vector<PetscInt> start, body;  // cell list: entries of cell c are start[c] .. start[c+1]-1
  std::vector<Eigen::Vector4d> p;     // (x, wrapped y, z, R) of each entry
  std::vector<int8_t> mobile;         // of each entry
  std::vector<int> cell;              // of each sphere
  std::vector<Pair> pairs;
  std::vector<PetscInt> hits; // candidates of one sphere
  std::vector<PetscInt> first, order, fill;
};

// Rebuilds w->c; impulses of contacts that existed last step are carried over (world frame).
// Contacts come out in ascending key order (lower body, then higher body). With a
// decomposition, w is one rank's part (its spheres, then ghosts): bodies are ordered and keyed
// by global id and the rank keeps the contacts of its own spheres (those whose lower sphere it
// owns), the same contacts one rank finds for them in the whole world.
PetscErrorCode DetectContacts(World *w, DetectWork *work, const Decomposition *dec = nullptr);
// The same with buffers of its own (allocates every call).
PetscErrorCode DetectContacts(World *w, const Decomposition *dec = nullptr);

// Errors, naming both bodies, when two bodies overlap by more than overlap_tol * R_min.
PetscErrorCode CheckInitialOverlaps(const World &w);

} // namespace delassus
