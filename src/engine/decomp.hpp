// The particles over ranks: slabs along y, one per rank. y is the periodic shear direction of
// the split-bottom cell, along which the cell is uniform, so slabs of equal width carry equal
// work (DESIGN.md section 7). Communication goes through PetscSF.
//
// A rank's World holds the spheres it owns (ascending global id), then ghost copies of other
// ranks' spheres within reach of its slab (ascending global id), and the contacts it owns:
// those whose lower-id sphere it owns (a plane's or the piston's: those of its sphere). Global
// body ids: a sphere's index in the undecomposed world, planes N.., the piston N+P, with N the
// total sphere count; a decomposed world keys its contacts by these (on one rank they are the
// local ids).
#pragma once

#include "engine/world.hpp"

#include <petscsf.h>

#include <vector>

namespace delassus {

class Decomposition {
public:
  Decomposition() = default;
  Decomposition(const Decomposition &) = delete;
  Decomposition &operator=(const Decomposition &) = delete;
  ~Decomposition();

  // The communicator alone, for what is created before the world is built (the step's solver);
  // setUp() completes it.
  void setComm(MPI_Comm comm) {
    comm_ = comm;
    (void)MPI_Comm_rank(comm, &rank_);
    (void)MPI_Comm_size(comm, &size_);
  }
  // reach: how far beyond its slab a rank sees (2 R_max + alert distance, the detection reach).
  PetscErrorCode setUp(MPI_Comm comm, const WorldParams &par, double reach);
  // From a world built alike on every rank (global id = index): each rank keeps its slab's
  // spheres and contacts, and gets its ghosts.
  PetscErrorCode distribute(World *w);
  // After the positions changed: spheres that left their slab move to the new owner with all
  // their state and the contacts they own (warm-start impulses included); ghosts are rebuilt.
  PetscErrorCode migrate(World *w);
  // Ghost copies take their owners' x, v and w.
  PetscErrorCode refreshGhosts(World *w) const;
  // p (3 per local sphere) holds, in ghost columns, contributions to other ranks' spheres (the
  // velocity changes from the contacts this rank owns): adds them into the owners' columns and
  // zeroes the ghost columns. Sums over ranks in the order PETSc reduces them.
  PetscErrorCode addGhostsToOwners(Points *p) const;

  // On rank 0, the whole world as one rank holds it: spheres by global id, contacts in global
  // body numbering and ascending key order (as one-rank detection makes them), dofs numbered.
  // Other ranks' *global is left alone. Collective.
  PetscErrorCode gather(const World &w, World *global) const;

  PetscMPIInt slabOf(double y) const;
  // Whether y lies within reach of slab r (minimum image in a periodic direction).
  bool withinReach(double y, PetscMPIInt r) const;
  // The half of this rank's slab y is nearer to: 0 the lower, 1 the upper (minimum image).
  int halfOf(double y) const;
  bool distributed() const { return ntotal_ > 0; } // until distribute(), a rank holds the whole world
  PetscInt owned() const { return nowned_; }
  PetscInt total() const { return ntotal_; }
  // Radii over all ranks: the alert distance and the detection reach depend on them.
  double rmin() const { return rmin_; }
  double rmax() const { return rmax_; }
  double reach() const { return reach_; }
  PetscInt globalId(PetscInt b) const { return gid_[b]; } // of local sphere b
  // The rank owning local sphere b (this one for its own spheres).
  PetscMPIInt ownerOf(PetscInt b) const { return b < nowned_ ? rank_ : ghost_owner_[b - nowned_]; }
  PetscMPIInt rank() const { return rank_; }
  PetscMPIInt size() const { return size_; }
  // Global body id of local body b (sphere, plane or piston of w).
  PetscInt globalBody(const World &w, PetscInt b) const;
  // Local body of global body g, -1 if this rank holds no copy.
  PetscInt localBody(const World &w, PetscInt g) const;
  MPI_Comm comm() const { return comm_; }

private:
  PetscErrorCode exchange(World *w, bool replicated);
  PetscErrorCode buildGhosts(World *w, Spheres *owned);
  void remapContacts(World *w, const std::vector<double> &records);

  MPI_Comm comm_ = MPI_COMM_NULL;
  PetscMPIInt rank_ = 0, size_ = 1;
  double y_lo_ = 0, ly_ = 1, reach_ = 0, rmin_ = 0, rmax_ = 0;
  bool periodic_ = false;
  PetscInt ntotal_ = 0, nowned_ = 0;
  std::vector<PetscInt> gid_;
  std::vector<PetscMPIInt> ghost_owner_;
  PetscSF ghost_sf_ = nullptr; // leaves: ghost columns; roots: the owners' columns
  MPI_Datatype vec3_ = MPI_DATATYPE_NULL;
};

} // namespace delassus
