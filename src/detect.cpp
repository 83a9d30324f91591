#include "detect.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace delassus {

namespace {

struct CellList {
  Vec3 lo;
  double h = 1;   // cell side in x and z
  double hy = 1;  // cell side in y (L/ny when periodic)
  double L = 0;   // periodic length in y, 0 when not periodic
  int nx = 1, ny = 1, nz = 1;
  std::vector<PetscInt> head, next; // linked lists of spheres per cell

  int cellIndex(int ix, int iy, int iz) const { return (iz * ny + iy) * nx + ix; }
  void coords(const Vec3 &x, int *ix, int *iy, int *iz) const {
    double y = x.y() - lo.y();
    if (L > 0) y -= L * std::floor(y / L);
    *ix = std::clamp((int)std::floor((x.x() - lo.x()) / h), 0, nx - 1);
    *iy = std::clamp((int)std::floor(y / hy), 0, ny - 1);
    *iz = std::clamp((int)std::floor((x.z() - lo.z()) / h), 0, nz - 1);
  }
};

// Cells of side >= reach = 2 R_max + alert; in a periodic y they tile [y_lo, y_hi) exactly.
void buildCells(const World &w, double reach, CellList *cl) {
  const Spheres &s = w.s;
  const PetscInt n = s.size();
  const Vec3 lo = s.x.leftCols(n).rowwise().minCoeff(), hi = s.x.leftCols(n).rowwise().maxCoeff();
  cl->lo = lo;
  cl->L = w.par.periodic_y ? w.ly() : 0;
  if (cl->L > 0) cl->lo.y() = w.par.y_lo;
  auto cells = [](double len, double h) { return std::max(1, (int)std::floor(len / h) + 1); };
  // A spread-out (gas) state would need many empty cells: coarsen until memory is O(N).
  for (double h = reach;; h *= 1.5) {
    cl->h = h;
    cl->nx = cells(hi.x() - lo.x(), h);
    cl->nz = cells(hi.z() - lo.z(), h);
    if (cl->L > 0) {
      cl->ny = std::max(1, (int)std::floor(cl->L / h));
      cl->hy = cl->L / cl->ny;
    } else {
      cl->ny = cells(hi.y() - lo.y(), h);
      cl->hy = h;
    }
    if ((double)cl->nx * cl->ny * cl->nz <= 8.0 * n + 64) break;
  }
  cl->head.assign((size_t)cl->nx * cl->ny * cl->nz, -1);
  cl->next.assign(n, -1);
  for (PetscInt b = 0; b < n; b++) {
    int ix, iy, iz;
    cl->coords(s.x.col(b), &ix, &iy, &iz);
    const int c = cl->cellIndex(ix, iy, iz);
    cl->next[b] = cl->head[c];
    cl->head[c] = b;
  }
}

} // namespace

PetscErrorCode DetectContacts(World *w) {
  PetscFunctionBeginUser;
  Spheres &s = w->s;
  const PetscInt n = s.size();
  const double rmin = n ? s.radius.minCoeff() : 0, rmax = n ? s.radius.maxCoeff() : 0;
  const double alert = w->par.alert * rmin;

  // Last step's impulses by persistent id, for the warm start.
  std::unordered_map<uint64_t, Vec3> old;
  old.reserve(2 * w->c.size());
  for (PetscInt k = 0; k < w->c.size(); k++) old.emplace(w->c.key[k], w->c.r_world.col(k));
  w->c.clear();

  if (n > 0) {
    CellList cl;
    buildCells(*w, 2 * rmax + alert, &cl);
    for (PetscInt a = 0; a < n; a++) {
      int ix, iy, iz;
      const Vec3 xa = s.x.col(a);
      cl.coords(xa, &ix, &iy, &iz);
      // Neighbour cells, each once even when a short periodic axis maps two offsets together.
      int cells[27], nc = 0;
      for (int dz = -1; dz <= 1; dz++)
        for (int dy = -1; dy <= 1; dy++)
          for (int dx = -1; dx <= 1; dx++) {
            int jx = ix + dx, jy = iy + dy, jz = iz + dz;
            if (jx < 0 || jx >= cl.nx || jz < 0 || jz >= cl.nz) continue;
            if (cl.L > 0) jy = (jy + cl.ny) % cl.ny;
            else if (jy < 0 || jy >= cl.ny) continue;
            const int c = cl.cellIndex(jx, jy, jz);
            if (std::find(cells, cells + nc, c) == cells + nc) cells[nc++] = c;
          }
      for (int ci = 0; ci < nc; ci++)
        for (PetscInt b = cl.head[cells[ci]]; b >= 0; b = cl.next[b]) {
          if (b <= a) continue;
          if (s.kind[a] != BodyKind::mobile && s.kind[b] != BodyKind::mobile) continue;
          const Vec3 d = w->delta(xa, s.x.col(b));
          const double dist = d.norm(), g = dist - s.radius(a) - s.radius(b);
          if (g >= alert || dist == 0) continue;
          // j is a mobile sphere whenever one of the two is.
          if (s.kind[b] == BodyKind::mobile) w->c.push(a, b, d / dist, g, w->mu_spheres);
          else w->c.push(b, a, -d / dist, g, w->mu_spheres);
        }
    }
    for (size_t k = 0; k < w->planes.size(); k++) {
      const Plane &p = w->planes[k];
      for (PetscInt b = 0; b < n; b++) {
        if (s.kind[b] != BodyKind::mobile) continue;
        const double g = (s.x.col(b) - p.point).dot(p.normal) - s.radius(b);
        if (g < alert) w->c.push(w->planeId((PetscInt)k), b, p.normal, g, p.mu);
      }
    }
    if (w->piston.active)
      for (PetscInt b = 0; b < n; b++) {
        if (s.kind[b] != BodyKind::mobile) continue;
        const double g = w->piston.z - s.x(2, b) - s.radius(b);
        if (g < alert) w->c.push(w->pistonId(), b, -Vec3::UnitZ(), g, 0.0);
      }
  }
  for (PetscInt k = 0; k < w->c.size(); k++) {
    auto it = old.find(w->c.key[k]);
    if (it != old.end()) w->c.r_world.col(k) = it->second;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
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
