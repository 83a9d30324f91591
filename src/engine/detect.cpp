#include "engine/detect.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace delassus {

namespace {

// Global ids of a decomposed world's spheres (its own first, then ghosts, each ascending):
// contacts are oriented, ordered and keyed by them, and kept by the owner of their lower sphere.
// Without a decomposition the ids are the local indices and every contact is kept.
struct BodyIds {
  const Decomposition *dec = nullptr;
  PetscInt n = 0; // spheres in the undecomposed world: planes and the piston come after them
  PetscInt of(PetscInt b) const { return dec ? dec->globalId(b) : b; }
  bool owns(PetscInt b) const { return !dec || b < dec->owned(); }
  uint64_t key(PetscInt a, PetscInt gb) const { return (uint64_t)of(a) << 32 | (uint64_t)gb; }
};

// Cells of side >= reach = 2 R_max + alert, numbered with x fastest, so that the cells
// ix-1..ix+1 of one (y, z) row hold one contiguous range of entries. In a periodic y the cells
// tile [y_lo, y_hi) exactly and positions are stored wrapped into it.
struct CellGrid {
  Vec3 lo;
  double h = 1;  // cell side in x and z
  double hy = 1; // cell side in y (L/ny when periodic)
  double L = 0;  // periodic length in y, 0 when not periodic
  int nx = 1, ny = 1, nz = 1;

  int cellIndex(int ix, int iy, int iz) const { return (iz * ny + iy) * nx + ix; }
  double wrapY(double y) const { return L > 0 ? y - L * std::floor((y - lo.y()) / L) : y; }
  int cellOf(const Vec3 &x) const {
    const int ix = std::clamp((int)std::floor((x.x() - lo.x()) / h), 0, nx - 1);
    const int iy = std::clamp((int)std::floor((wrapY(x.y()) - lo.y()) / hy), 0, ny - 1);
    const int iz = std::clamp((int)std::floor((x.z() - lo.z()) / h), 0, nz - 1);
    return cellIndex(ix, iy, iz);
  }
};

// The grid, and the spheres sorted into it (counting sort: ascending index inside a cell).
CellGrid BuildCells(const World &w, double reach, DetectWork *wk) {
  const Spheres &s = w.s;
  const PetscInt n = s.size();
  const Vec3 lo = s.x.leftCols(n).rowwise().minCoeff(), hi = s.x.leftCols(n).rowwise().maxCoeff();
  CellGrid g;
  g.lo = lo;
  g.L = w.par.periodic_y ? w.ly() : 0;
  if (g.L > 0) g.lo.y() = w.par.y_lo;
  auto cells = [](double len, double h) { return std::max(1, (int)std::floor(len / h) + 1); };
  // A spread-out (gas) state would need many empty cells: coarsen until memory is O(N).
  for (double h = reach;; h *= 1.5) {
    g.h = h;
    g.nx = cells(hi.x() - lo.x(), h);
    g.nz = cells(hi.z() - lo.z(), h);
    if (g.L > 0) {
      g.ny = std::max(1, (int)std::floor(g.L / h));
      g.hy = g.L / g.ny;
    } else {
      g.ny = cells(hi.y() - lo.y(), h);
      g.hy = h;
    }
    if ((double)g.nx * g.ny * g.nz <= 8.0 * n + 64) break;
  }
  wk->start.assign((size_t)g.nx * g.ny * g.nz + 1, 0);
  wk->cell.resize(n);
  for (PetscInt b = 0; b < n; b++) {
    wk->cell[b] = g.cellOf(s.x.col(b));
    wk->start[wk->cell[b] + 1]++;
  }
  std::partial_sum(wk->start.begin(), wk->start.end(), wk->start.begin());
  wk->fill.assign(wk->start.begin(), wk->start.end() - 1);
  wk->body.resize(n);
  wk->p.resize(n);
  wk->mobile.resize(n);
  for (PetscInt b = 0; b < n; b++) {
    const PetscInt e = wk->fill[wk->cell[b]]++;
    wk->body[e] = b;
    wk->p[e] = Eigen::Vector4d(s.x(0, b), g.wrapY(s.x(1, b)), s.x(2, b), s.radius(b));
    wk->mobile[e] = s.kind[b] == BodyKind::mobile;
  }
  return g;
}

// Every sphere pair within the alert distance, once: each entry looks at the entries after it
// in the 3 x 3 x 3 cells around its own (the rows before it in cell order cost nothing). The
// stencil is symmetric, so the pair is found from whichever of the two comes first.
// MinImage: fewer than 3 periodic rows, each visited once, distances by the minimum image.
// Pairs are oriented and kept by global id (ids.gid, see BodyIds): lo has the lower one and is
// owned by this rank.
template <bool MinImage> void SpherePairs(const CellGrid &g, double alert, const BodyIds &ids, DetectWork *wk) {
  const PetscInt *start = wk->start.data();
  const Eigen::Vector4d *p = wk->p.data();
  wk->pairs.clear();
  auto delta = [&](const Eigen::Vector4d &pa, PetscInt e, double shift) {
    Vec3 d(p[e].x() - pa.x(), p[e].y() + shift - pa.y(), p[e].z() - pa.z());
    if (MinImage) d.y() -= g.L * std::round(d.y() / g.L);
    return d;
  };
  for (int iz = 0; iz < g.nz; iz++)
    for (int iy = 0; iy < g.ny; iy++)
      for (int ix = 0; ix < g.nx; ix++) {
        const int c = g.cellIndex(ix, iy, iz);
        if (start[c] == start[c + 1]) continue;
        // The (up to) nine rows of three cells around c; with >= 3 periodic rows, rows iy-1,
        // iy, iy+1 are distinct and a row across the period is shifted by +-L.
        PetscInt r0[9], r1[9];
        double shift[9];
        int nr = 0;
        const int jx0 = std::max(ix - 1, 0), jx1 = std::min(ix + 1, g.nx - 1);
        for (int jz = std::max(iz - 1, 0); jz <= std::min(iz + 1, g.nz - 1); jz++)
          for (int dy = MinImage ? 0 : -1; dy <= (MinImage ? g.ny - 1 : 1); dy++) {
            int jy = MinImage ? dy : iy + dy;
            double sh = 0;
            if (jy < 0 || jy >= g.ny) {
              if (g.L == 0) continue;
              sh = jy < 0 ? -g.L : g.L;
              jy = jy < 0 ? jy + g.ny : jy - g.ny;
            }
            r0[nr] = start[g.cellIndex(jx0, jy, jz)];
            r1[nr] = start[g.cellIndex(jx1, jy, jz) + 1];
            shift[nr++] = sh;
          }
        for (PetscInt ea = start[c]; ea < start[c + 1]; ea++) {
          const Eigen::Vector4d pa = p[ea];
          // Candidates within reach (with a margin that keeps every pair the exact test below
          // accepts), collected without a branch: most candidates are rejected here.
          size_t cand = 0;
          for (int r = 0; r < nr; r++) cand += std::max<PetscInt>(0, r1[r] - std::max(r0[r], ea + 1));
          if (wk->hits.size() < cand) wk->hits.resize(cand);
          PetscInt *hit = wk->hits.data();
          size_t nh = 0;
          for (int r = 0; r < nr; r++)
            for (PetscInt e = std::max(r0[r], ea + 1); e < r1[r]; e++) {
              const double reach = pa.w() + p[e].w() + alert;
              hit[nh] = 16 * e + r; // entry and row (n < 2^27 spheres)
              nh += delta(pa, e, shift[r]).squaredNorm() < reach * reach * (1 + 1e-12);
            }
          for (size_t h = 0; h < nh; h++) {
            const PetscInt e = hit[h] / 16;
            if (!wk->mobile[ea] && !wk->mobile[e]) continue;
            const Vec3 d = delta(pa, e, shift[hit[h] % 16]);
            const double dist = d.norm(), gap = dist - pa.w() - p[e].w();
            if (gap >= alert || dist == 0) continue;
            const PetscInt a = wk->body[ea], b = wk->body[e];
            const bool a_lo = ids.of(a) < ids.of(b);
            if (!ids.owns(a_lo ? a : b)) continue; // another rank's contact
            if (a_lo) wk->pairs.push_back({a, b, d, dist, gap});
            else wk->pairs.push_back({b, a, -d, dist, gap});
          }
        }
      }
}

// Copies last step's world impulses to the contacts that persist (same key). Both lists are in
// ascending key order when DetectContacts built them (a merge); any other old order is sorted first.
void WarmStart(const Contacts &old, Contacts *c) {
  const size_t no = old.key.size();
  std::vector<PetscInt> perm;
  if (!std::is_sorted(old.key.begin(), old.key.end())) {
    perm.resize(no);
    std::iota(perm.begin(), perm.end(), 0);
    std::stable_sort(perm.begin(), perm.end(), [&](PetscInt x, PetscInt y) { return old.key[x] < old.key[y]; });
  }
  auto at = [&](size_t p) { return perm.empty() ? (PetscInt)p : perm[p]; };
  size_t p = 0;
  for (PetscInt k = 0; k < c->size(); k++) {
    while (p < no && old.key[at(p)] < c->key[k]) p++;
    if (p < no && old.key[at(p)] == c->key[k]) c->r_world.col(k) = old.r_world.col(at(p));
  }
}

} // namespace

// For each sphere a: its spheres b > a, then the planes, then the piston. That order does not
// depend on the cell grid, and it makes the warm start a merge of two sorted lists.
PetscErrorCode DetectContacts(World *w, DetectWork *wk, const Decomposition *dec) {
  PetscFunctionBeginUser;
  const Spheres &s = w->s;
  const PetscInt n = s.size();
  const BodyIds ids{dec, dec ? dec->total() : n};
  const double rmin = dec ? dec->rmin() : n ? s.radius.minCoeff() : 0;
  const double rmax = dec ? dec->rmax() : n ? s.radius.maxCoeff() : 0;
  const double alert = w->par.alert * rmin;
  PetscCheck(!dec || 2 * rmax + alert <= dec->reach(), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE,
             "detection: its reach %g (2 R_max + alert distance) exceeds the %g the decomposition's ghosts cover",
             2 * rmax + alert, dec->reach());

  std::swap(wk->previous, w->c);
  Contacts &c = w->c;
  c.clear();
  c.reserve(wk->previous.size() + wk->previous.size() / 8 + 64);
  if (n > 0) {
    const CellGrid g = BuildCells(*w, 2 * rmax + alert, wk);
    if (g.L > 0 && g.ny < 3) SpherePairs<true>(g, alert, ids, wk);
    else SpherePairs<false>(g, alert, ids, wk);
    // Pairs by lower sphere (counting sort), ascending higher sphere inside each.
    const std::vector<DetectWork::Pair> &pairs = wk->pairs;
    wk->first.assign(n + 1, 0);
    for (const DetectWork::Pair &q : pairs) wk->first[q.lo + 1]++;
    std::partial_sum(wk->first.begin(), wk->first.end(), wk->first.begin());
    wk->fill.assign(wk->first.begin(), wk->first.end() - 1);
    wk->order.resize(pairs.size());
    for (size_t q = 0; q < pairs.size(); q++) wk->order[wk->fill[pairs[q].lo]++] = (PetscInt)q;
    for (PetscInt a = 0; a < n; a++) {
      PetscInt *o = wk->order.data() + wk->first[a];
      const PetscInt m = wk->first[a + 1] - wk->first[a];
      for (PetscInt x = 1; x < m; x++) // insertion sort: a sphere has a handful of neighbours
        for (PetscInt y = x; y > 0 && ids.of(pairs[o[y - 1]].hi) > ids.of(pairs[o[y]].hi); y--) std::swap(o[y - 1], o[y]);
      for (PetscInt x = 0; x < m; x++) {
        const DetectWork::Pair &q = pairs[o[x]];
        // j is a mobile sphere whenever one of the two is.
        if (s.kind[q.hi] == BodyKind::mobile) c.push(a, q.hi, q.d / q.dist, q.gap, w->mu_spheres);
        else c.push(q.hi, a, -q.d / q.dist, q.gap, w->mu_spheres);
        if (dec) c.key.back() = ids.key(a, ids.of(q.hi));
      }
      if (s.kind[a] != BodyKind::mobile || !ids.owns(a)) continue;
      for (size_t k = 0; k < w->planes.size(); k++) {
        const Plane &p = w->planes[k];
        const double g = (s.x.col(a) - p.point).dot(p.normal) - s.radius(a);
        if (g < alert) c.push(w->planeId((PetscInt)k), a, p.normal, g, p.mu);
        if (g < alert && dec) c.key.back() = ids.key(a, ids.n + (PetscInt)k);
      }
      if (w->piston.active) {
        const double g = w->piston.z - s.x(2, a) - s.radius(a);
        if (g < alert) c.push(w->pistonId(), a, -Vec3::UnitZ(), g, 0.0);
        if (g < alert && dec) c.key.back() = ids.key(a, ids.n + (PetscInt)w->planes.size());
      }
    }
  }
  WarmStart(wk->previous, &c);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DetectContacts(World *w, const Decomposition *dec) {
  DetectWork wk;
  return DetectContacts(w, &wk, dec);
}

PetscErrorCode CheckInitialOverlaps(const World &w) {
  PetscFunctionBeginUser;
  World probe = w;
  PetscCall(DetectContacts(&probe));
  const Contacts &c = probe.c;
  const PetscInt n = w.s.size();
  for (PetscInt k = 0; k < c.size(); k++) {
    const PetscInt i = c.i[k], j = c.j[k];
    const double r = i < n ? std::min(w.s.radius(i), w.s.radius(j)) : w.s.radius(j);
    if (c.gap[k] < -w.par.overlap_tol * r) {
      auto name = [&](PetscInt b) {
        if (b < n) return std::string("sphere ") + std::to_string(b);
        if (b < w.pistonId()) return std::string("plane ") + w.planes[b - n].name;
        return std::string("the piston");
      };
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
              "initial state: %s and %s overlap by %g m (%.3g radii; tolerance %g, "
              "-world_overlap_tol)",
              name(i).c_str(), name(j).c_str(), -c.gap[k], -c.gap[k] / r, w.par.overlap_tol);
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
