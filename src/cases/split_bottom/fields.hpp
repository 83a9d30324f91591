// Coarse-grained bulk fields on an (x, z) grid, averaged over y (the whole periodic length)
// and over a time window (DESIGN.md section 4). Per step, weighted by dt:
//   mass      M_c  += Σ_{mobile grains with centre in c} m dt
//   momentum  P_c  += Σ m v dt,   K_c += Σ m v⊗v dt   (v: the step's end velocity)
//   contacts  S_c  += Σ_contacts f_c(ℓ) ℓ⊗r,  r the impulse on body j of the step, ℓ the branch
//             vector from body i to sphere j: (R_i + R_j + gap) n, R_i = 0 for planes and
//             the piston (from the contact point to the grain centre). f_c is the fraction of
//             the branch's (x, z) projection lying in cell c; parts outside the grid are dropped.
// At the end of the window (T = Σ dt, V = dx dz L_y):
//   mass  = M / T (time-averaged mass in the cell, kg)
//   v     = P / M (mass-weighted; NaN where no grain centre was ever in the cell)
//   sigma_contact = S / (V T);  sigma_kinetic = (K − P⊗P/M) / (V T), i.e. the velocity
//             fluctuations about the cell's window-mean velocity;  sigma = both summed.
// Sign: compression positive (σ_zz ≈ +p under the piston): ℓ⊗r > 0 for a repulsive contact,
// and the kinetic part adds to it with the same sign, as in the virial/Love-Weber formula.
// Glued (driven) grains carry no mass or velocity here; their contacts do carry stress.
#pragma once

#include "io/checkpoint.hpp"
#include "engine/world.hpp"

#include <hdf5.h>

#include <vector>

namespace delassus {

struct FieldGrid {
  double x0 = 0, dx = 1, z0 = 0, dz = 1, ly = 1;
  int nx = 0, nz = 0;
  int cells() const { return nx * nz; }
  double cellVolume() const { return dx * dz * ly; }
};

// One window's averages, row-major (nz, nx[, 3[, 3]]).
struct FieldWindow {
  std::vector<double> mass, v, sigma_contact, sigma_kinetic, sigma;
};

class FieldAccumulator {
public:
  void setGrid(const FieldGrid &g);
  const FieldGrid &grid() const { return g_; }
  bool hasGrid() const { return g_.nx > 0; }
  void reset(); // zero the sums (a new window)
  double time() const { return T_; }
  PetscInt steps() const { return steps_; }
  // One step's contribution: w after the update, its contacts with this step's impulses; the
  // grains are w's first `grains` spheres (-1: all; a decomposed world's own ones).
  void addStep(const World &w, PetscInt grains = -1);
  // Decomposed: the sums of all ranks, on every rank (reduce) or on rank 0 alone, zeroed on
  // the others (collect). The time and step count are the same on every rank already.
  PetscErrorCode reduce(MPI_Comm comm);
  PetscErrorCode collect(MPI_Comm comm);
  // The averages of the steps added since reset() (needs at least one step).
  void result(FieldWindow *r) const;
  // Writes /fields/x, /fields/z (cell centres) under fields when absent.
  PetscErrorCode writeGrid(hid_t fields) const;
  // Writes group window_<k> under fields with v, sigma, sigma_kinetic, sigma_contact, mass.
  PetscErrorCode writeWindow(hid_t fields, int k, double lambda_begin, double lambda_end) const;
  void save(ByteWriter *o) const;
  PetscErrorCode load(ByteReader *in);

private:
  template <class F> void splitSegment(double ax, double az, double bx, double bz, F &&f);
  FieldGrid g_;
  double T_ = 0;
  PetscInt steps_ = 0;
  std::vector<double> M_, P_, K_, S_; // per cell: 1, 3, 9, 9
  std::vector<double> cuts_;          // scratch
};

} // namespace delassus
