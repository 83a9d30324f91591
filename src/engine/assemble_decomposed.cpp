// W on a decomposed world: rows are the rank's contacts; a row's blocks are the contacts that
// share a sphere with dofs with it, on any rank. Each rank learns those of other ranks through
// the spheres' owners (two SendRecords), then counts them exactly for the preallocation.
#include "engine/assemble.hpp"
#include "engine/assemble_blocks.hpp"
#include "engine/sf_send.hpp"

#include <algorithm>
#include <numeric>

namespace delassus {

namespace {

// A contact seen from one of its spheres: the sphere's global id, the contact's global block
// row, the sphere's side (0: body i, 1: body j), the rank owning the contact, its frame n, t1,
// t2, its colour (FCProblem::colour).
constexpr PetscInt kWidth = 14;

void PackSide(const World &w, const Decomposition &dec, PetscInt k, PetscInt row, int side, PetscInt colour,
              std::vector<double> *out) {
  const Contacts &c = w.c;
  out->insert(out->end(), {(double)dec.globalId(side ? c.j[k] : c.i[k]), (double)row, (double)side, (double)dec.rank()});
  for (const Points *p : {&c.n, &c.t1, &c.t2})
    for (int d = 0; d < 3; d++) out->push_back((*p)(d, k));
  out->push_back((double)colour);
}

// FCProblem::colour: the half of the rank's slab a contact's point lies in (body j is always a
// sphere: x_j - R_j n is on its surface). Contacts of one colour on two ranks lie at least
// half a slab minus R_max apart, farther than one grain spans (2 R_max) when the slab is wider
// than 6 R_max: they share no grain, and nsgs sweeps them by Gauss–Seidel across ranks.
void ContactColours(const World &w, const Decomposition &dec, PetscInt colours, std::vector<PetscInt> *colour) {
  const Contacts &c = w.c;
  colour->assign(colours > 1 ? c.size() : 0, 0);
  for (PetscInt k = 0; k < (PetscInt)colour->size(); k++)
    (*colour)[k] = dec.halfOf(w.s.x(1, c.j[k]) - w.s.radius(c.j[k]) * c.n(1, k));
}

// Every record of another rank's contact that shares a sphere with one of this rank's: each
// rank sends its contacts' sphere sides to the spheres' owners, and an owner passes each on to
// the other ranks with a contact on the same sphere.
PetscErrorCode ContactsSharingSpheres(const World &w, const Decomposition &dec, PetscInt rstart,
                                      const std::vector<PetscInt> &colour, std::vector<double> *remote) {
  const Contacts &c = w.c;
  std::vector<double> send, at_owner, back;
  std::vector<PetscMPIInt> dest, back_dest;
  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < c.size(); k++)
    for (int side : {0, 1}) {
      const PetscInt b = side ? c.j[k] : c.i[k];
      if (b >= w.s.size() || !BodyHasDofs(w, b)) continue;
      PackSide(w, dec, k, rstart + k, side, colour.empty() ? 0 : colour[k], &send);
      dest.push_back(dec.ownerOf(b));
    }
  PetscCall(SendRecords(dec.comm(), kWidth, send, dest, &at_owner));
  const PetscInt n = (PetscInt)at_owner.size() / kWidth;
  std::vector<PetscInt> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto rec = [&](PetscInt e) { return &at_owner[e * kWidth]; };
  std::sort(order.begin(), order.end(), [&](PetscInt x, PetscInt y) {
    return std::make_pair(rec(x)[0], rec(x)[3]) < std::make_pair(rec(y)[0], rec(y)[3]);
  });
  std::vector<PetscMPIInt> ranks;
  for (PetscInt g0 = 0, g1; g0 < n; g0 = g1) { // one sphere's records, by rank
    for (g1 = g0; g1 < n && rec(order[g1])[0] == rec(order[g0])[0]; g1++) {}
    ranks.clear();
    for (PetscInt e = g0; e < g1; e++)
      if (ranks.empty() || ranks.back() != (PetscMPIInt)rec(order[e])[3]) ranks.push_back((PetscMPIInt)rec(order[e])[3]);
    if (ranks.size() < 2) continue;
    for (PetscInt e = g0; e < g1; e++)
      for (PetscMPIInt r : ranks)
        if (r != (PetscMPIInt)rec(order[e])[3]) {
          back.insert(back.end(), rec(order[e]), rec(order[e]) + kWidth);
          back_dest.push_back(r);
        }
  }
  PetscCall(SendRecords(dec.comm(), kWidth, back, back_dest, remote));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode AssembleProblemDecomposed(const World &w, const Decomposition &dec, const Points &vfree,
                                         const Points &wfree, double vzfree, Assembly *a) {
  PetscFunctionBeginUser;
  const MPI_Comm comm = dec.comm();
  const Contacts &c = w.c;
  const PetscInt nc = c.size(), ns = w.s.size();
  AssembleWork &wk = a->work;
  PetscInt rstart = 0;
  PetscCallMPI(MPI_Exscan(&nc, &rstart, 1, MPIU_INT, MPI_SUM, comm));
  if (dec.rank() == 0) rstart = 0; // MPI_Exscan leaves rank 0's result undefined

  // Other ranks' contacts on this rank's spheres: remote contact m gets index nc + m, by global row.
  const PetscInt colours = dec.size() > 1 ? std::max<PetscInt>(a->colours, 1) : 1;
  std::vector<PetscInt> colour;
  ContactColours(w, dec, colours, &colour);
  std::vector<double> rem;
  PetscCall(ContactsSharingSpheres(w, dec, rstart, colour, &rem));
  const PetscInt nrec = (PetscInt)rem.size() / kWidth;
  std::vector<PetscInt> order(nrec), index(nrec), grow;
  std::vector<PetscMPIInt> grank; // the rank owning each remote contact (as grow)
  std::vector<PetscInt> gcolour;  // its colour (as grow)
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](PetscInt x, PetscInt y) { return rem[x * kWidth + 1] < rem[y * kWidth + 1]; });
  wk.frame.resize(nc);
  for (PetscInt k = 0; k < nc; k++)
    for (int d = 0; d < 3; d++)
      wk.frame[k][d] = c.n(d, k), wk.frame[k][3 + d] = c.t1(d, k), wk.frame[k][6 + d] = c.t2(d, k);
  for (PetscInt e : order) {
    const double *r = &rem[e * kWidth];
    if (grow.empty() || grow.back() != (PetscInt)r[1]) {
      grow.push_back((PetscInt)r[1]);
      grank.push_back((PetscMPIInt)r[3]);
      gcolour.push_back((PetscInt)r[13]);
      wk.frame.push_back({});
      std::copy(r + 4, r + 13, wk.frame.back().begin());
    }
    index[e] = nc + (PetscInt)grow.size() - 1;
  }

  // Contacts of each sphere with dofs (CSR, entry 2 l + side): this rank's, then remote ones,
  // each ascending. The piston is the low-rank term and couples no blocks.
  wk.start.assign(ns + 1, 0);
  auto sphere = [&](PetscInt b) { return b < ns && BodyHasDofs(w, b); };
  std::vector<PetscInt> rbody(nrec);
  for (PetscInt k = 0; k < nc; k++) {
    if (sphere(c.i[k])) wk.start[c.i[k] + 1]++;
    if (sphere(c.j[k])) wk.start[c.j[k] + 1]++;
  }
  for (PetscInt e = 0; e < nrec; e++) {
    rbody[e] = dec.localBody(w, (PetscInt)rem[e * kWidth]);
    PetscCheck(rbody[e] >= 0 && rbody[e] < ns, PETSC_COMM_SELF, PETSC_ERR_PLIB,
               "assembly: a contact of sphere %" PetscInt_FMT " arrived on a rank that holds no copy of it",
               (PetscInt)rem[e * kWidth]);
    wk.start[rbody[e] + 1]++;
  }
  std::partial_sum(wk.start.begin(), wk.start.end(), wk.start.begin());
  wk.list.resize(wk.start[ns]);
  wk.fill.assign(wk.start.begin(), wk.start.end() - 1);
  for (PetscInt k = 0; k < nc; k++) {
    if (sphere(c.i[k])) wk.list[wk.fill[c.i[k]]++] = 2 * k;
    if (sphere(c.j[k])) wk.list[wk.fill[c.j[k]]++] = 2 * k + 1;
  }
  for (PetscInt e : order) wk.list[wk.fill[rbody[e]]++] = 2 * index[e] + (PetscInt)rem[e * kWidth + 2];

  // Block rows: the union of the two bodies' lists; diagonal part = this rank's contacts.
  auto first = [&](PetscInt b) { return b < ns ? wk.start[b] : 0; };
  auto last = [&](PetscInt b) { return b < ns ? wk.start[b + 1] : 0; };
  wk.rowptr.assign(nc + 1, 0);
  wk.cols.clear();
  wk.code.clear();
  wk.nnz.assign(nc, 0);           // diagonal part
  std::vector<PetscInt> onnz(nc, 0); // off-diagonal part
  for (PetscInt k = 0; k < nc; k++) {
    const PetscInt *p = wk.list.data() + first(c.i[k]), *pe = wk.list.data() + last(c.i[k]);
    const PetscInt *q = wk.list.data() + first(c.j[k]), *qe = wk.list.data() + last(c.j[k]);
    ForEachCoupled(p, pe, q, qe, [&](PetscInt l, uint8_t code) {
      wk.cols.push_back(l);
      wk.code.push_back(code);
      (l < nc ? wk.nnz : onnz)[k]++;
    });
    if ((PetscInt)wk.cols.size() == wk.rowptr[k]) wk.cols.push_back(k), wk.code.push_back(0), wk.nnz[k]++;
    wk.rowptr[k + 1] = (PetscInt)wk.cols.size();
  }
  PetscCall(FCProblemCreate(comm, nc, wk.nnz.data(), onnz.data(), &a->fc));
  a->fc.colours = colours;
  a->fc.colour = std::move(colour);
  ContactSweepOrder(w, a);
  a->fc.name = "step " + std::to_string(w.step);

  PetscCall(MatSetOption(a->fc.W, MAT_ROW_ORIENTED, PETSC_FALSE)); // blocks column-major
  std::vector<PetscInt> gcols;
  std::vector<double> vals;
  for (PetscInt k = 0; k < nc; k++) {
    const RowMass m = RowMassOf(w, k, true);
    const PetscInt row = rstart + k, ncols = wk.rowptr[k + 1] - wk.rowptr[k];
    gcols.resize(ncols);
    vals.resize(9 * ncols);
    for (PetscInt e = 0; e < ncols; e++) {
      const PetscInt l = wk.cols[wk.rowptr[k] + e];
      gcols[e] = l < nc ? rstart + l : grow[l - nc];
      DelassusBlock(wk.frame[k].data(), wk.frame[l].data(), m, wk.code[wk.rowptr[k] + e], &vals[9 * e]);
    }
    PetscCall(MatSetValuesBlocked(a->fc.W, 1, &row, ncols, gcols.data(), vals.data(), INSERT_VALUES));
  }
  PetscCall(AssembleRhs(w, vfree, wfree, vzfree, a));
  PetscCall(MatAssemblyBegin(a->fc.W, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(a->fc.W, MAT_FINAL_ASSEMBLY));
  if (w.piston.active) PetscCall(SetPistonLowRank(w, a));
  if (dec.size() > 1) PetscCall(AssembleMassSplit(w, dec, grank, gcolour, a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
