// The split-bottom cell's options and geometry: glued layers, back-stop planes, gas, piston.
#include "cases/split_bottom/case_split_bottom.hpp"

#include "cases/case_common.hpp"
#include "cases/gas.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

namespace delassus {

double SBParams::surface() const { return wallRMin() + wallRMax(); }

double SBParams::meanGrainVolume() const {
  // <r^3> for r uniform in [a, b] is (b^4 - a^4) / (4 (b - a)).
  const double a = r_min, b = r_max;
  const double r3 = b > a ? (b * b * b * b - a * a * a * a) / (4 * (b - a)) : a * a * a;
  return 4.0 / 3.0 * M_PI * r3;
}

namespace {

// Old names of options that shadowed general ones, replaced in the options database (so the
// run file records the new ones) with one warning each.
PetscErrorCode SBReplaceDeprecated() {
  PetscBool gravity = PETSC_FALSE, fgrav, fg;
  PetscReal g = 9.81;
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, nullptr, "Deprecated split-bottom options", "Case");
  PetscCall(PetscOptionsDeprecated("-sb_piston_mass", "-piston_mass", "2026-12", nullptr));
  PetscCall(PetscOptionsDeprecated("-sb_rest_velocity", "-sb_rest_piston_velocity", "2026-12",
                                   "It bounds the piston's mean velocity; -run_rest_velocity is another test."));
  PetscCall(PetscOptionsBool("-sb_gravity", "Deprecated: use -world_gravity 0,0,-g", "Case", gravity, &gravity, &fgrav));
  PetscCall(PetscOptionsReal("-sb_g", "Deprecated: use -world_gravity 0,0,-g", "Case", g, &g, &fg));
  PetscOptionsEnd();
  if (!fgrav && !fg) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "delassus: -sb_gravity and -sb_g are deprecated: use -world_gravity 0,0,%g "
                        "(the split-bottom case switches it on after the compression)\n", -g));
  PetscCall(PetscOptionsClearValue(nullptr, "-sb_gravity"));
  PetscCall(PetscOptionsClearValue(nullptr, "-sb_g"));
  if (!gravity) PetscFunctionReturn(PETSC_SUCCESS);
  PetscBool world;
  PetscCall(PetscOptionsHasName(nullptr, nullptr, "-world_gravity", &world));
  PetscCheck(!world, PETSC_COMM_WORLD, PETSC_ERR_ARG_INCOMP, "give -world_gravity alone, without the deprecated -sb_gravity");
  char value[64];
  PetscCall(PetscSNPrintf(value, sizeof(value), "0,0,%.15g", -g));
  PetscCall(PetscOptionsSetValue(nullptr, "-world_gravity", value));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SBCellOptions(PetscOptionItems *PetscOptionsObject, SBParams *p) {
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsReal("-r_max", "Largest grain radius R_max (m)", "Case", p->r_max, &p->r_max, nullptr));
  p->r_min = 0.8 * p->r_max;
  PetscCall(PetscOptionsReal("-r_min", "Smallest grain radius (m; default 0.8 R_max)", "Case", p->r_min, &p->r_min,
                             nullptr));
  PetscCall(PetscOptionsReal("-wall_radius", "Radius of the glued wall/bottom grains (m; 0: same distribution as "
                             "the grains)", "Case", p->wall_radius, &p->wall_radius, nullptr));
  p->lx = 40 * p->r_max;
  p->ly = 12.5 * p->r_max;
  PetscCall(PetscOptionsReal("-lx", "Width between the rough side walls, split at lx/2 (m)", "Case", p->lx, &p->lx,
                             nullptr));
  PetscCall(PetscOptionsReal("-ly", "Periodic length along the shear direction y (m)", "Case", p->ly, &p->ly, nullptr));
  PetscCall(PetscOptionsInt("-n", "Number of grains (0: from -sb_height)", "Case", p->n, &p->n, &p->n_set));
  PetscCall(PetscOptionsReal("-height", "Filling height H above the rough bottom (m), gives N with -sb_phi_estimate",
                             "Case", p->height, &p->height, &p->height_set));
  PetscCall(PetscOptionsReal("-phi_estimate", "Packing fraction expected after compression (for N from H)", "Case",
                             p->phi_estimate, &p->phi_estimate, nullptr));
  PetscCall(PetscOptionsReal("-density", "Grain density (kg/m^3)", "Case", p->density, &p->density, nullptr));
  PetscCall(PetscOptionsInt("-seed", "Random seed of the gas and the glued layers", "Case", p->seed, &p->seed, nullptr));
  PetscCall(PetscOptionsReal("-gas_fraction", "Packing fraction of the initial gas (sets its height)", "Case",
                             p->gas_fraction, &p->gas_fraction, nullptr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The preparation: load, compression and the rest test that ends it.
PetscErrorCode SBPrepareOptions(PetscOptionItems *PetscOptionsObject, SBParams *p) {
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsReal("-pressure", "Piston pressure p, F_pist = p lx ly (Pa; default 500, 25 with gravity)",
                             "Case", p->pressure, &p->pressure, &p->pressure_set));
  // A stage option, not a second -world_dt: the preparation's step is a numerical device (the
  // gas only has to come to rest), the shear's is the physics measured.
  PetscCall(PetscOptionsReal("-prepare_dt", "Time step of the compress and settle stages, in place of -world_dt "
                             "(s; 0: -world_dt)", "Case", p->prepare_dt, &p->prepare_dt, nullptr));
  PetscCall(PetscOptionsReal("-prepare_fc_atol", "Solver tolerance of the compress and settle stages, in place of "
                             "-fc_atol (0: -fc_atol); the rest test on the grain speed needs a tighter one than shearing",
                             "Case", p->prepare_fc_atol, &p->prepare_fc_atol, nullptr));
  PetscCall(PetscOptionsReal("-compress_velocity", "Speed of the governed piston while compressing the gas (m/s)", "Case",
                             p->compress_velocity, &p->compress_velocity, nullptr));
  PetscCall(PetscOptionsReal("-rest_piston_velocity", "At rest: |mean piston velocity| over a block of -sb_rest_steps "
                             "below this (m/s)", "Case", p->rest_piston_velocity, &p->rest_piston_velocity, nullptr));
  PetscCall(PetscOptionsReal("-rest_grain_velocity", "At rest: r.m.s. grain speed (rattlers included) below this "
                             "throughout the block (m/s)", "Case", p->rest_grain_velocity, &p->rest_grain_velocity,
                             nullptr));
  PetscCall(PetscOptionsReal("-rest_force_tol", "At rest: block mean of |contact force on the piston - its load| / "
                             "load below this", "Case", p->rest_force_tol, &p->rest_force_tol, nullptr));
  PetscCall(PetscOptionsInt("-rest_steps", "Steps per block of the rest test", "Case", p->rest_steps, &p->rest_steps,
                            nullptr));
  PetscCall(PetscOptionsInt("-rest_max_steps", "Error when a stage has not come to rest within this many steps", "Case",
                            p->rest_max_steps, &p->rest_max_steps, nullptr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The shear and its measurement windows.
PetscErrorCode SBShearOptions(PetscOptionItems *PetscOptionsObject, SBParams *p) {
  const char *stops[] = {"none", "compressed", "prepared", "preshear"};
  PetscInt istop = (PetscInt)p->stop_after;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsReal("-v_shear", "Speed of each bottom half and side wall (m/s)", "Case", p->v_shear,
                             &p->v_shear, nullptr));
  PetscCall(PetscOptionsReal("-preshear_lambda", "Shear displacement lambda = 2 v_shear t / R_max before measuring",
                             "Case", p->preshear_lambda, &p->preshear_lambda, nullptr));
  PetscCall(PetscOptionsReal("-window_lambda", "Length of each measurement window in lambda", "Case", p->window_lambda,
                             &p->window_lambda, nullptr));
  PetscCall(PetscOptionsInt("-windows", "Number of measurement windows", "Case", p->windows, &p->windows, nullptr));
  PetscCall(PetscOptionsReal("-lambda_end", "Alternative to -sb_windows: measure until this lambda", "Case",
                             p->lambda_end, &p->lambda_end, &p->lambda_end_set));
  p->field_dx = p->field_dz = p->r_max;
  PetscCall(PetscOptionsReal("-field_dx", "Field cell width in x (m; default R_max, rounded to divide lx)", "Case",
                             p->field_dx, &p->field_dx, nullptr));
  PetscCall(PetscOptionsReal("-field_dz", "Field cell height in z (m; default R_max)", "Case", p->field_dz,
                             &p->field_dz, nullptr));
  PetscCall(PetscOptionsEList("-stop_after", "End the run after this stage (with -checkpoint_dir, continue with "
                              "-checkpoint_restart)", "Case", stops, 4, stops[istop], &istop, nullptr));
  p->stop_after = (SBStopAfter)istop;
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The case sets the piston itself: of the general piston options only -piston_mass applies.
PetscErrorCode SBPistonOptions(SBParams *p) {
  PistonOptions o;
  PetscFunctionBeginUser;
  PetscCall(PistonSetFromOptions(&o));
  PetscCheck(!o.z_set && !o.force_set && !o.pressure_set && !o.vz_set, PETSC_COMM_WORLD, PETSC_ERR_ARG_INCOMP,
             "-case_type split_bottom places and loads the piston itself: of the -piston_ options only -piston_mass "
             "applies (the load is -sb_pressure)");
  p->piston_mass = o.mass;
  p->piston_mass_set = o.mass_set;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SBCellCheck(SBParams *p) {
  PetscFunctionBeginUser;
  PetscCheck(p->r_max > 0 && p->r_min > 0 && p->r_min <= p->r_max, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-sb_r_min, -sb_r_max: need 0 < r_min <= r_max (got %g, %g m)", p->r_min, p->r_max);
  PetscCheck(p->wall_radius >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-sb_wall_radius must be >= 0");
  PetscCheck(p->lx > 4 * p->r_max && p->ly >= 2 * p->wallRMax(), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-sb_lx (%g m) must exceed 4 R_max and -sb_ly (%g m) at least one glued grain diameter", p->lx, p->ly);
  PetscCheck(p->density > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-sb_density must be positive");
  PetscCheck(!p->n_set || p->n >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-sb_n must be positive (or 0: from -sb_height), got %" PetscInt_FMT, p->n);
  if (p->n_set && p->n == 0) p->n_set = PETSC_FALSE; // -sb_n 0 -sb_height H overrides a case file's n
  PetscCheck(!p->height_set || p->height > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-sb_height must be positive, got %g m", p->height);
  PetscCheck(!(p->n_set && p->height_set), PETSC_COMM_WORLD, PETSC_ERR_ARG_INCOMP, "give -sb_n or -sb_height, not both");
  if (!p->n_set) {
    PetscCheck(p->height_set && p->height > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONGSTATE,
               "the split-bottom cell needs -sb_n (number of grains) or -sb_height (filling height, m)");
    PetscCheck(p->phi_estimate > 0 && p->phi_estimate < 0.75, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "-sb_phi_estimate must lie in (0, 0.75), got %g", p->phi_estimate);
    p->n = (PetscInt)std::lround(p->phi_estimate * p->lx * p->ly * p->height / p->meanGrainVolume());
  }
  PetscCheck(p->n > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-sb_n must be positive");
  PetscCheck(p->gas_fraction > 0 && p->gas_fraction <= 0.35, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-sb_gas_fraction must lie in (0, 0.35] (random insertion jams above), got %g", p->gas_fraction);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SBPrepareCheck(SBParams *p, const Vec3 &world_gravity) {
  PetscFunctionBeginUser;
  PetscCheck(world_gravity.x() == 0 && world_gravity.y() == 0 && world_gravity.z() <= 0, PETSC_COMM_WORLD,
             PETSC_ERR_ARG_OUTOFRANGE, "-case_type split_bottom: -world_gravity must point down, 0,0,-g (got %g,%g,%g)",
             world_gravity.x(), world_gravity.y(), world_gravity.z());
  p->gravity = world_gravity.z() < 0 ? PETSC_TRUE : PETSC_FALSE;
  if (p->gravity) p->g = -world_gravity.z();
  if (!p->pressure_set) p->pressure = p->gravity ? 25 : 500;
  PetscCheck(p->pressure >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-sb_pressure must be >= 0");
  if (!p->piston_mass_set) p->piston_mass = 0.05 * p->density * p->phi_estimate * p->area() * 2 * p->r_max;
  PetscCheck(p->piston_mass > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-piston_mass must be positive");
  PetscCheck(!p->gravity || p->piston_mass * p->g < p->pressure * p->area(), PETSC_COMM_WORLD,
             PETSC_ERR_ARG_OUTOFRANGE,
             "with gravity the piston's weight (%g N) must stay below F_pist = p lx ly = %g N (-piston_mass)",
             p->piston_mass * p->g, p->pressure * p->area());
  PetscCheck(p->compress_velocity > 0 && p->rest_piston_velocity > 0 && p->rest_grain_velocity > 0 &&
                 p->rest_force_tol > 0 && p->rest_steps > 0,
             PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-sb_compress_velocity, -sb_rest_piston_velocity, -sb_rest_grain_velocity, -sb_rest_force_tol, "
             "-sb_rest_steps must be positive");
  PetscCheck(p->rest_max_steps > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-sb_rest_max_steps must be positive");
  PetscCheck(p->prepare_dt >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-sb_prepare_dt must be >= 0");
  PetscCheck(p->prepare_fc_atol >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-sb_prepare_fc_atol must be >= 0");
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SBShearCheck(SBParams *p) {
  PetscFunctionBeginUser;
  PetscCheck(p->v_shear >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-sb_v_shear must be >= 0");
  PetscCheck(p->preshear_lambda >= 0 && p->window_lambda > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-sb_preshear_lambda must be >= 0 and -sb_window_lambda > 0");
  if (p->lambda_end_set) {
    PetscCheck(p->lambda_end > p->preshear_lambda, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "-sb_lambda_end (%g) must exceed -sb_preshear_lambda (%g)", p->lambda_end, p->preshear_lambda);
    p->windows = (PetscInt)std::floor((p->lambda_end - p->preshear_lambda) / p->window_lambda + 1e-9);
    PetscCheck(p->windows > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "-sb_lambda_end leaves no whole window of -sb_window_lambda %g", p->window_lambda);
  }
  PetscCheck(p->windows >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-sb_windows must be >= 0");
  PetscCheck(p->field_dx > 0 && p->field_dz > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-sb_field_dx and -sb_field_dz must be positive");
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode SBParamsFromOptions(SBParams *p) {
  PetscFunctionBeginUser;
  PetscCall(SBReplaceDeprecated());
  PetscOptionsBegin(PETSC_COMM_WORLD, "sb_", "Linear split-bottom shear cell (lengths in m, SI units)", "Case");
  PetscCall(SBCellOptions(PetscOptionsObject, p));
  PetscCall(SBPrepareOptions(PetscOptionsObject, p));
  PetscCall(SBShearOptions(PetscOptionsObject, p));
  PetscOptionsEnd();
  PetscCall(SBPistonOptions(p));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SBParamsComplete(SBParams *p, const Vec3 &world_gravity) {
  PetscFunctionBeginUser;
  PetscCall(SBCellCheck(p));
  PetscCall(SBPrepareCheck(p, world_gravity));
  PetscCall(SBShearCheck(p));
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {

// One glued layer on a jittered square lattice: cell (a, b) of size ha x hb holds one grain
// whose centre stays within half the free play of its cell, so neighbours never overlap and
// no hole lets a grain through to the back-stop plane.
template <class Place>
void gluedLattice(int na, int nb, double ha, double hb, double rmin, double rmax, std::mt19937_64 &rng, Place place) {
  std::uniform_real_distribution<double> U(0, 1);
  for (int a = 0; a < na; a++)
    for (int b = 0; b < nb; b++) {
      const double r = rmin + (rmax - rmin) * U(rng);
      const double ja = 0.5 * (0.5 * ha - r) * (2 * U(rng) - 1), jb = 0.5 * (0.5 * hb - r) * (2 * U(rng) - 1);
      place((a + 0.5) * ha + ja, (b + 0.5) * hb + jb, r);
    }
}

} // namespace

PetscErrorCode SBBuildCell(const SBParams &p, World *w, std::vector<SBRole> *roles, double *gas_height) {
  PetscFunctionBeginUser;
  const double s = p.surface(), rwmin = p.wallRMin(), rwmax = p.wallRMax();
  w->par.periodic_y = true;
  w->par.y_lo = 0;
  w->par.y_hi = p.ly;
  auto plane = [&](Vec3 pt, Vec3 nrm, const char *name) {
    Plane pl;
    pl.point = pt, pl.normal = nrm, pl.mu = 0, pl.name = name; // smooth back stops
    w->planes.push_back(pl);
  };
  plane(Vec3(0, 0, -s), Vec3::UnitZ(), "bottom");
  plane(Vec3(-s, 0, 0), Vec3::UnitX(), "left");
  plane(Vec3(p.lx + s, 0, 0), -Vec3::UnitX(), "right");

  const double H_gas = p.n * p.meanGrainVolume() / (p.gas_fraction * p.area());
  *gas_height = H_gas;
  std::mt19937_64 rng((uint64_t)p.seed);
  roles->clear();
  auto glue = [&](const Vec3 &x, double r, SBRole role) {
    w->s.add(x, r, p.density, BodyKind::driven);
    roles->push_back(role);
  };
  // Bottom: the full width between the back stops, an even number of columns so the split at
  // lx/2 falls on a lattice line.
  const double wb = p.lx + 2 * s;
  const int nxb = std::max(2, 2 * (int)std::floor(wb / (4 * rwmax))), ny = std::max(1, (int)std::floor(p.ly / (2 * rwmax)));
  gluedLattice(nxb, ny, wb / nxb, p.ly / ny, rwmin, rwmax, rng, [&](double a, double b, double r) {
    const double x = a - s;
    glue(Vec3(x, b, r - s), r, x < 0.5 * p.lx ? SBRole::bottom_left : SBRole::bottom_right);
  });
  // Side walls from the top of the bottom layer to the gas height, so that no grain can get
  // above a wall column and wedge the piston.
  const double z0 = 2 * rwmax - s;
  const int nzw = std::max(1, (int)std::ceil((H_gas + p.r_max - z0) / (2 * rwmax)));
  for (int side = 0; side < 2; side++)
    gluedLattice(nzw, ny, 2 * rwmax, p.ly / ny, rwmin, rwmax, rng, [&](double a, double b, double r) {
      const double x = side == 0 ? r - s : p.lx + s - r;
      glue(Vec3(x, b, z0 + a), r, side == 0 ? SBRole::wall_left : SBRole::wall_right);
    });

  // The gas: random non-overlapping positions in the granular region.
  const PetscInt first = w->s.size();
  GasSpec g;
  g.n = p.n, g.lo = Vec3::Zero(), g.hi = Vec3(p.lx, p.ly, H_gas), g.r_min = p.r_min, g.r_max = p.r_max;
  g.density = p.density, g.gap = 0.05 * p.r_min;
  PetscCall(GasFill(g, rng, w));
  // Number the grains by position (z slab, then x, then y) so that contacts of neighbours sit
  // near each other in W and the solver's sweeps stay in cache.
  {
    const PetscInt n = w->s.size() - first;
    std::vector<PetscInt> idx(n);
    std::iota(idx.begin(), idx.end(), first);
    const double h = 2 * p.r_max;
    auto key = [&](PetscInt b) {
      return std::make_tuple((long)std::floor(w->s.x(2, b) / h), (long)std::floor(w->s.x(0, b) / h), w->s.x(1, b));
    };
    std::sort(idx.begin(), idx.end(), [&](PetscInt a, PetscInt b) { return key(a) < key(b); });
    const Points x = w->s.x;
    const Eigen::VectorXd rad = w->s.radius, im = w->s.invm, iI = w->s.invI;
    for (PetscInt k = 0; k < n; k++) {
      w->s.x.col(first + k) = x.col(idx[k]);
      w->s.radius(first + k) = rad(idx[k]);
      w->s.invm(first + k) = im(idx[k]);
      w->s.invI(first + k) = iI(idx[k]);
    }
  }
  roles->resize(w->s.size(), SBRole::mobile);

  Piston &pi = w->piston;
  pi.active = true;
  pi.z = H_gas;
  pi.vz = 0;
  pi.mass = p.piston_mass;
  pi.force = p.pressure * p.area();
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
