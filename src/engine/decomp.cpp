#include "engine/decomp.hpp"

#include "engine/sf_send.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace delassus {

namespace {

// A sphere as it travels: global id, state, and (for a ghost) the rank and column it is
// refreshed from.
constexpr PetscInt kSphereWidth = 19;
// A contact as it travels: global body ids, frame, gap, mu, impulse (world).
constexpr PetscInt kContactWidth = 16;

void PackSphere(const Spheres &s, PetscInt b, PetscInt gid, PetscMPIInt rank, PetscInt col, std::vector<double> *out) {
  out->push_back((double)gid);
  for (const Points *p : {&s.x, &s.v, &s.w, &s.v_drive})
    for (int d = 0; d < 3; d++) out->push_back((*p)(d, b));
  out->insert(out->end(), {s.radius(b), s.invm(b), s.invI(b), (double)s.kind[b], (double)rank, (double)col});
}

void UnpackSphere(const double *rec, Spheres *s, PetscInt b) {
  int k = 1;
  for (Points *p : {&s->x, &s->v, &s->w, &s->v_drive})
    for (int d = 0; d < 3; d++) (*p)(d, b) = rec[k++];
  s->radius(b) = rec[13];
  s->invm(b) = rec[14];
  s->invI(b) = rec[15];
  s->kind[b] = (BodyKind)(int)rec[16];
  s->dof[b] = -1;
}

void CopySphere(const Spheres &from, PetscInt a, Spheres *to, PetscInt b) {
  for (auto [p, q] : {std::pair{&from.x, &to->x}, {&from.v, &to->v}, {&from.w, &to->w}, {&from.v_drive, &to->v_drive}})
    q->col(b) = p->col(a);
  to->radius(b) = from.radius(a);
  to->invm(b) = from.invm(a);
  to->invI(b) = from.invI(a);
  to->kind[b] = from.kind[a];
  to->dof[b] = -1;
}

void PackContact(const Contacts &c, PetscInt k, PetscInt gi, PetscInt gj, std::vector<double> *out) {
  out->insert(out->end(), {(double)gi, (double)gj});
  for (const Points *p : {&c.n, &c.t1, &c.t2})
    for (int d = 0; d < 3; d++) out->push_back((*p)(d, k));
  out->insert(out->end(), {c.gap[k], c.mu[k], c.r_world(0, k), c.r_world(1, k), c.r_world(2, k)});
}

uint64_t PairKey(PetscInt a, PetscInt b) { return (uint64_t)std::min(a, b) << 32 | (uint64_t)std::max(a, b); }

// Indices of records (width doubles each) in ascending order of their first entry.
std::vector<PetscInt> OrderByFirst(const std::vector<double> &rec, PetscInt width) {
  std::vector<PetscInt> order(rec.size() / width);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](PetscInt a, PetscInt b) { return rec[a * width] < rec[b * width]; });
  return order;
}

// Contacts from records (PackContact) on the bodies local(global id) gives, in ascending key
// order; those with a body local() does not know (-1) are dropped.
template <class Local>
void SetContacts(const std::vector<double> &rec, Local local, Contacts *c) {
  const PetscInt n = (PetscInt)rec.size() / kContactWidth;
  std::vector<std::pair<uint64_t, PetscInt>> order(n);
  for (PetscInt k = 0; k < n; k++)
    order[k] = {PairKey((PetscInt)rec[k * kContactWidth], (PetscInt)rec[k * kContactWidth + 1]), k};
  std::sort(order.begin(), order.end());
  c->clear();
  c->reserve(n);
  for (const auto &[key, k] : order) {
    const double *r = &rec[k * kContactWidth];
    const PetscInt li = local((PetscInt)r[0]), lj = local((PetscInt)r[1]);
    if (li < 0 || lj < 0) continue;
    const PetscInt m = c->size();
    c->push(li, lj, Vec3(r[2], r[3], r[4]), r[11], r[12]);
    c->key[m] = key;
    c->t1.col(m) = Vec3(r[5], r[6], r[7]);
    c->t2.col(m) = Vec3(r[8], r[9], r[10]);
    c->r_world.col(m) = Vec3(r[13], r[14], r[15]);
  }
}

} // namespace

Decomposition::~Decomposition() {
  int finalized = 1;
  (void)MPI_Finalized(&finalized);
  if (finalized) return;
  (void)PetscSFDestroy(&ghost_sf_);
  if (vec3_ != MPI_DATATYPE_NULL) (void)MPI_Type_free(&vec3_);
}

PetscErrorCode Decomposition::setUp(MPI_Comm comm, const WorldParams &par, double reach) {
  PetscFunctionBeginUser;
  comm_ = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &rank_));
  PetscCallMPI(MPI_Comm_size(comm, &size_));
  PetscCheck(par.y_hi > par.y_lo, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "decomposition: the y range [%g, %g] (-world_y_range) is empty; the slabs cut it", par.y_lo, par.y_hi);
  PetscCheck(reach > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "decomposition: the reach %g must be positive", reach);
  y_lo_ = par.y_lo;
  ly_ = par.y_hi - par.y_lo;
  periodic_ = par.periodic_y;
  reach_ = reach;
  if (vec3_ == MPI_DATATYPE_NULL) {
    PetscCallMPI(MPI_Type_contiguous(3, MPI_DOUBLE, &vec3_));
    PetscCallMPI(MPI_Type_commit(&vec3_));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscMPIInt Decomposition::slabOf(double y) const {
  double t = (y - y_lo_) / ly_;
  if (periodic_) t -= std::floor(t);
  return (PetscMPIInt)std::clamp<double>(std::floor(t * size_), 0, size_ - 1);
}

bool Decomposition::withinReach(double y, PetscMPIInt r) const {
  // The outer slabs of a non-periodic range extend to infinity.
  const double a = r == 0 && !periodic_ ? -INFINITY : y_lo_ + ly_ * r / size_;
  const double b = r == size_ - 1 && !periodic_ ? INFINITY : y_lo_ + ly_ * (r + 1) / size_;
  double d = std::max({0.0, a - y, y - b});
  if (periodic_)
    for (const double shift : {-ly_, ly_}) d = std::min(d, std::max({0.0, a - (y + shift), y + shift - b}));
  return d < reach_;
}

int Decomposition::halfOf(double y) const {
  double d = y - (y_lo_ + ly_ * (rank_ + 0.5) / size_);
  if (periodic_) d -= ly_ * std::round(d / ly_);
  return d >= 0;
}

PetscInt Decomposition::globalBody(const World &w, PetscInt b) const {
  return b < w.s.size() ? gid_[b] : ntotal_ + (b - w.s.size());
}

PetscInt Decomposition::localBody(const World &w, PetscInt g) const {
  if (g >= ntotal_) return w.s.size() + (g - ntotal_);
  for (auto [lo, hi] : {std::pair<PetscInt, PetscInt>{0, nowned_}, {nowned_, (PetscInt)gid_.size()}}) {
    const auto it = std::lower_bound(gid_.begin() + lo, gid_.begin() + hi, g);
    if (it != gid_.begin() + hi && *it == g) return (PetscInt)(it - gid_.begin());
  }
  return -1;
}

PetscErrorCode Decomposition::distribute(World *w) {
  PetscInt n = w->s.size(), nmin, nmax;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Allreduce(&n, &nmin, 1, MPIU_INT, MPI_MIN, comm_));
  PetscCallMPI(MPI_Allreduce(&n, &nmax, 1, MPIU_INT, MPI_MAX, comm_));
  PetscCheck(nmin == nmax, comm_, PETSC_ERR_ARG_WRONG,
             "decomposition: the world to distribute has %" PetscInt_FMT " to %" PetscInt_FMT
             " spheres on different ranks; every rank must build the same one",
             nmin, nmax);
  ntotal_ = nowned_ = n;
  rmin_ = n ? w->s.radius.minCoeff() : 0;
  rmax_ = n ? w->s.radius.maxCoeff() : 0;
  gid_.resize(n);
  std::iota(gid_.begin(), gid_.end(), 0);
  PetscCall(exchange(w, true));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Decomposition::migrate(World *w) { return exchange(w, false); }

// replicated: every rank holds every sphere (distribute), so nothing needs sending; a sphere
// outside this rank's slab is just dropped.
PetscErrorCode Decomposition::exchange(World *w, bool replicated) {
  const Spheres &s = w->s;
  const Contacts &c = w->c;
  PetscFunctionBeginUser;
  std::vector<PetscMPIInt> slab(nowned_), sdest, cdest;
  for (PetscInt b = 0; b < nowned_; b++) slab[b] = slabOf(s.x(1, b));

  // Contacts go with the sphere of lower global id (planes and the piston rank above spheres).
  std::vector<double> crec, csend;
  for (PetscInt k = 0; k < c.size(); k++) {
    const PetscInt gi = globalBody(*w, c.i[k]), gj = globalBody(*w, c.j[k]);
    const PetscInt lo = gi < gj ? c.i[k] : c.j[k];
    if (lo >= nowned_) continue; // another rank's contact
    if (slab[lo] != rank_ && replicated) continue;
    std::vector<double> *to = slab[lo] == rank_ ? &crec : &csend;
    if (to == &csend) cdest.push_back(slab[lo]);
    PackContact(c, k, gi, gj, to);
  }
  std::vector<double> ssend, srecv, crecv;
  std::vector<PetscInt> stay;
  for (PetscInt b = 0; b < nowned_; b++) {
    if (slab[b] == rank_) stay.push_back(b);
    else if (!replicated) {
      PackSphere(s, b, gid_[b], rank_, b, &ssend);
      sdest.push_back(slab[b]);
    }
  }
  PetscCall(SendRecords(comm_, kSphereWidth, ssend, sdest, &srecv));
  PetscCall(SendRecords(comm_, kContactWidth, csend, cdest, &crecv));

  // The owned spheres: those that stay and those that arrived, by global id.
  const PetscInt nstay = (PetscInt)stay.size(), narrive = (PetscInt)srecv.size() / kSphereWidth;
  std::vector<std::pair<PetscInt, PetscInt>> order; // (gid, stay index or -1 - arrival index)
  for (PetscInt k = 0; k < nstay; k++) order.push_back({gid_[stay[k]], k});
  for (PetscInt k = 0; k < narrive; k++) order.push_back({(PetscInt)srecv[k * kSphereWidth], -1 - k});
  std::sort(order.begin(), order.end());
  Spheres owned;
  owned.resize(nstay + narrive);
  std::vector<PetscInt> gid(nstay + narrive);
  for (PetscInt b = 0; b < nstay + narrive; b++) {
    const auto [g, from] = order[b];
    gid[b] = g;
    if (from >= 0) CopySphere(s, stay[from], &owned, b);
    else UnpackSphere(&srecv[(-1 - from) * kSphereWidth], &owned, b);
  }
  gid_ = std::move(gid);
  PetscCall(buildGhosts(w, &owned));
  crec.insert(crec.end(), crecv.begin(), crecv.end());
  remapContacts(w, crec);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Each owner sends a copy of its spheres to every other rank within whose reach they lie;
// the ghost SF then refreshes them from their owners' columns.
PetscErrorCode Decomposition::buildGhosts(World *w, Spheres *owned) {
  PetscFunctionBeginUser;
  nowned_ = owned->size();
  std::vector<double> send, recv;
  std::vector<PetscMPIInt> dest;
  for (PetscInt b = 0; b < nowned_; b++)
    for (PetscMPIInt r = 0; r < size_; r++)
      if (r != rank_ && withinReach(owned->x(1, b), r)) {
        PackSphere(*owned, b, gid_[b], rank_, b, &send);
        dest.push_back(r);
      }
  PetscCall(SendRecords(comm_, kSphereWidth, send, dest, &recv));
  const std::vector<PetscInt> order = OrderByFirst(recv, kSphereWidth);
  const PetscInt nghost = (PetscInt)order.size();
  owned->resize(nowned_ + nghost);
  gid_.resize(nowned_ + nghost);
  std::vector<PetscInt> leaves(nghost);
  std::vector<PetscSFNode> roots(nghost);
  ghost_owner_.resize(nghost);
  for (PetscInt g = 0; g < nghost; g++) {
    const double *rec = &recv[order[g] * kSphereWidth];
    UnpackSphere(rec, owned, nowned_ + g);
    gid_[nowned_ + g] = (PetscInt)rec[0];
    leaves[g] = nowned_ + g;
    roots[g] = {(PetscInt)rec[17], (PetscInt)rec[18]};
    ghost_owner_[g] = (PetscMPIInt)rec[17];
  }
  PetscCall(PetscSFDestroy(&ghost_sf_));
  PetscCall(PetscSFCreate(comm_, &ghost_sf_));
  PetscCall(PetscSFSetGraph(ghost_sf_, nowned_, nghost, leaves.data(), PETSC_COPY_VALUES, roots.data(),
                            PETSC_COPY_VALUES));
  PetscCall(PetscSFSetUp(ghost_sf_));
  w->s = std::move(*owned);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The contacts this rank owns now, on its new columns and keyed by global ids, in ascending
// key order as detection makes them. A contact whose other body is no longer within reach has
// opened beyond the alert distance and is dropped.
void Decomposition::remapContacts(World *w, const std::vector<double> &rec) {
  SetContacts(rec, [&](PetscInt g) { return localBody(*w, g); }, &w->c);
}

PetscErrorCode Decomposition::gather(const World &w, World *global) const {
  std::vector<double> ssend, srecv, csend, crecv;
  PetscFunctionBeginUser;
  for (PetscInt b = 0; b < nowned_; b++) PackSphere(w.s, b, gid_[b], rank_, b, &ssend);
  for (PetscInt k = 0; k < w.c.size(); k++) PackContact(w.c, k, globalBody(w, w.c.i[k]), globalBody(w, w.c.j[k]), &csend);
  PetscCall(SendRecords(comm_, kSphereWidth, ssend, std::vector<PetscMPIInt>(nowned_, 0), &srecv));
  PetscCall(SendRecords(comm_, kContactWidth, csend, std::vector<PetscMPIInt>(w.c.size(), 0), &crecv));
  if (rank_ != 0) PetscFunctionReturn(PETSC_SUCCESS);
  global->par = w.par;
  global->planes = w.planes;
  global->piston = w.piston;
  global->mu_spheres = w.mu_spheres;
  global->t = w.t;
  global->step = w.step;
  global->s.resize(ntotal_);
  PetscCheck((PetscInt)srecv.size() == ntotal_ * kSphereWidth, PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "decomposition: gathered %zu spheres of %" PetscInt_FMT, srecv.size() / kSphereWidth, ntotal_);
  for (size_t e = 0; e < srecv.size(); e += kSphereWidth) UnpackSphere(&srecv[e], &global->s, (PetscInt)srecv[e]);
  global->numberDofs();
  SetContacts(crecv, [](PetscInt g) { return g; }, &global->c);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Decomposition::refreshGhosts(World *w) const {
  PetscFunctionBeginUser;
  for (Points *p : {&w->s.x, &w->s.v, &w->s.w}) {
    PetscCall(PetscSFBcastBegin(ghost_sf_, vec3_, p->data(), p->data(), MPI_REPLACE));
    PetscCall(PetscSFBcastEnd(ghost_sf_, vec3_, p->data(), p->data(), MPI_REPLACE));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Decomposition::addGhostsToOwners(Points *p) const {
  PetscFunctionBeginUser;
  PetscCheck(p->cols() == (Eigen::Index)gid_.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "decomposition: %td columns for %zu local spheres", (ptrdiff_t)p->cols(), gid_.size());
  PetscCall(PetscSFReduceBegin(ghost_sf_, vec3_, p->data(), p->data(), MPI_SUM));
  PetscCall(PetscSFReduceEnd(ghost_sf_, vec3_, p->data(), p->data(), MPI_SUM));
  p->rightCols(p->cols() - nowned_).setZero();
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
