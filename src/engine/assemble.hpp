// Local frames, the contact Jacobian H (u = H v), the Delassus operator W = H M^-1 H^T as
// MATBAIJ (bs 3) with exact preallocation, and q = H v_free + [g/dt, 0, 0].
//
// Every body has a generalised velocity of 6 (v, omega) and a diagonal inverse mass of 6:
// a mobile sphere (1/m, 1/I), the piston (only 1/m_p on v_z), planes and driven spheres
// (zero: kinematic). One 3x6 Jacobian block per (contact, body) serves H, W, u and the update.
#pragma once

#include "engine/decomp.hpp"
#include "engine/world.hpp"
#include "solvers/fc.hpp"

#include <array>

namespace delassus {

using Jac = Eigen::Matrix<double, 3, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Jacobian blocks of contact k for body i and body j: u_k = Ji v_i + Jj v_j.
void ContactJacobian(const World &w, PetscInt k, Jac *Ji, Jac *Jj);
Vec6 BodyInvMass(const World &w, PetscInt body);
bool BodyHasDofs(const World &w, PetscInt body);
// Body velocity: free (mobile sphere, piston) as given in vfree/wfree/vz, prescribed otherwise.
Vec6 BodyVelocity(const World &w, PetscInt body, const Points &v, const Points &omega,
                  double piston_vz);

// Buffers of one assembly, kept from step to step so that a warm step allocates no fresh memory.
struct AssembleWork {
  std::vector<PetscInt> start, list, fill; // contacts of each body with dofs (CSR)
  std::vector<PetscInt> rowptr, cols, nnz, next;
  std::vector<uint8_t> code;                 // how the contacts of a block share bodies
  std::vector<std::array<double, 9>> frame; // n, t1, t2 of each contact
};

// The Jacobian blocks are not kept: ContactJacobian recomputes them from the frame in a few
// operations, cheaper than storing and reloading 36 doubles per contact.
struct Assembly {
  FCProblem fc; // W, q, mu of this step
  // The piston couples all its contacts densely in W; from this many contacts on it goes into
  // W as the rank-one term U (1/m_p) U^T instead (FCProblemSetLowRank; -1: never).
  PetscInt lowrank_min_contacts = 32;
  // Decomposed worlds: colours of nsgs' sweep per slab (FCProblem::colour; 1: all contacts
  // swept between the same two exchanges).
  PetscInt colours = 2;
  // The order nsgs sweeps the contacts in (FCProblem::order), by the height of the contact
  // point: the load enters at the piston and a sweep carries it one contact per visit.
  enum class SweepOrder { rows, top_down, bottom_up } sweep_order = SweepOrder::rows;
  PetscLogEvent ev = 0;
  AssembleWork work;
};

// Assembles W, q (using the free velocities) and mu for the current contacts.
PetscErrorCode AssembleProblem(const World &w, const Points &vfree, const Points &wfree,
                               double piston_vzfree, Assembly *a);
// The same on a decomposed world (engine/decomp.hpp), collective on dec.comm(): W as MATMPIBAIJ,
// one block row per contact the rank owns (global rows by an exclusive scan of the contact
// counts), exactly preallocated; a block couples contacts of different ranks through a sphere
// one of them holds as a ghost. The piston, touching grains on every rank, is always the
// low-rank term: its coupling costs one reduction of U^T r per product.
PetscErrorCode AssembleProblemDecomposed(const World &w, const Decomposition &dec, const Points &vfree,
                                         const Points &wfree, double piston_vzfree, Assembly *a);
// FCProblem::order of the contacts by height of their point, as a->sweep_order asks.
void ContactSweepOrder(const World &w, Assembly *a);
// H as MATAIJ (3 nc x ndof) and diag(M^-1) as a Vec over the dofs: for checks and tests.
PetscErrorCode AssembleH(const World &w, Mat *H, Vec *minv);

} // namespace delassus
