#include "cases/gas.hpp"

#include <cmath>
#include <unordered_map>

namespace delassus {

PetscErrorCode GasFill(const GasSpec &g, std::mt19937_64 &rng, World *w) {
  PetscFunctionBeginUser;
  PetscCheck(g.r_min > 0 && g.r_max >= g.r_min, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "radii must satisfy 0 < r_min <= r_max (got %g, %g)", g.r_min, g.r_max);
  const double h = 2 * g.r_max + g.gap;
  auto key = [&](const Vec3 &x) {
    const long ix = (long)std::floor(x.x() / h), iy = (long)std::floor(x.y() / h), iz = (long)std::floor(x.z() / h);
    return (ix * 73856093L) ^ (iy * 19349663L) ^ (iz * 83492791L);
  };
  std::unordered_multimap<long, PetscInt> grid;
  for (PetscInt b = 0; b < w->s.size(); b++) grid.emplace(key(w->s.x.col(b)), b);
  std::uniform_real_distribution<double> U(0, 1);
  const bool per = w->par.periodic_y;
  const long long max_tries = 2000LL * (g.n + 10);
  long long tries = 0;
  for (PetscInt k = 0; k < g.n; k++) {
    for (;;) {
      PetscCheck(++tries < max_tries, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
                 "gas: placed only %" PetscInt_FMT " of %" PetscInt_FMT
                 " spheres without overlap; the box is too small (raise its height)", k, g.n);
      const double r = g.r_min + (g.r_max - g.r_min) * U(rng);
      Vec3 x;
      x.x() = g.lo.x() + r + (g.hi.x() - g.lo.x() - 2 * r) * U(rng);
      x.y() = per ? w->par.y_lo + w->ly() * U(rng) : g.lo.y() + r + (g.hi.y() - g.lo.y() - 2 * r) * U(rng);
      x.z() = g.lo.z() + r + (g.hi.z() - g.lo.z() - 2 * r) * U(rng);
      bool ok = true;
      for (int dz = -1; dz <= 1 && ok; dz++)
        for (int dy = -1; dy <= 1 && ok; dy++)
          for (int dx = -1; dx <= 1 && ok; dx++) {
            for (double shift : {0.0, per ? w->ly() : 0.0, per ? -w->ly() : 0.0}) {
              const Vec3 probe = x + Vec3(dx * h, dy * h + shift, dz * h);
              auto range = grid.equal_range(key(probe));
              for (auto it = range.first; it != range.second && ok; ++it) {
                const PetscInt b = it->second;
                ok = w->delta(x, w->s.x.col(b)).norm() >= r + w->s.radius(b) + g.gap;
              }
              if (!per) break;
            }
          }
      if (!ok) continue;
      const PetscInt b = w->s.add(x, r, g.density, BodyKind::mobile);
      grid.emplace(key(x), b);
      break;
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
