// -case_type split_bottom: the linear split-bottom shear cell and its preparation stages
//   compress  the gas under the piston until at rest. A gas offers no resistance, so the
//             piston is governed: mass m = max(-piston_mass, F_pist dt / v_c) and force
//             min(F_pist, m (v_z + v_c) / dt) with v_c = -sb_compress_velocity, i.e. in free fall
//             it moves at exactly v_c (carrying the momentum of one step's load, F_pist dt) and
//             at rest it pushes with the full F_pist. At rest, tested on blocks of -sb_rest_steps steps:
//             |mean piston velocity over the block| < -sb_rest_piston_velocity, block mean of
//             |contact force on the piston - its load| < -sb_rest_force_tol x load, and the
//             r.m.s. grain speed sqrt(2 E_kin,trans / M) < -sb_rest_grain_velocity at every step
//             of the block (rattlers never stop without gravity: hence a bound, not zero);
//             Compress and settle run with -sb_prepare_dt (default -world_dt) and the solver
//             tolerance -sb_prepare_fc_atol (default -fc_atol).
//   settle    (with -world_gravity 0,0,-g) gravity on, piston load p lx ly (its own weight included),
//             until at rest by the same criterion;
//   preshear  glued grains move with -/+ v_shear e_y; lambda grows by 2 v_shear dt / R_max a step;
//   measure   -sb_windows windows of -sb_window_lambda, fields averaged per window (fields.hpp).
// A finished run restarted with more -sb_windows measures on from where it ended, at the options
// given (another -sb_v_shear: a rate step from a sheared cell): windows k, k+1, ... of the same
// lambda scheme, in the new run's file.
// Timeseries added: packing_fraction, coordination, bottom_force, side_force_z, side_force_n,
// v_rms, stage
// (1 compress, 2 settle, 3 preshear, 4 measure: the stage the step ran in).
#include "cases/case.hpp"
#include "cases/split_bottom/case_split_bottom.hpp"
#include "engine/guard.hpp"
#include "cases/split_bottom/fields.hpp"
#include "io/h5util.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace delassus {

namespace {

enum Stage : int { compress = 1, settle = 2, preshear = 3, measure = 4, done = 5 };

const char *StageName(int s) {
  const char *names[] = {"gas", "compress", "settle", "preshear", "measure", "done"};
  return s >= 0 && s <= done ? names[s] : "?";
}

class CaseSplitBottom : public Case {
public:
  bool runsDecomposed() const override { return true; }
  PetscErrorCode setFromOptions() override { return SBParamsFromOptions(&p_); }

  PetscErrorCode build(World *w) override {
    PetscFunctionBeginUser;
    PetscCall(SBParamsComplete(&p_, w->par.gravity));
    PetscCall(SBBuildCell(p_, w, &roles_, &gas_height_));
    shear_dt_ = w->par.dt;
    if (p_.prepare_dt <= 0) p_.prepare_dt = shear_dt_;
    // The driven speeds are known now: a dt too long for them is an error before any step.
    PetscCall(GuardSpeed(*w, p_.v_shear, shear_dt_, "the shearing walls (-sb_v_shear, with -world_dt)"));
    PetscCall(GuardSpeed(*w, p_.compress_velocity, p_.prepare_dt,
                         "the compressing piston (-sb_compress_velocity, with -sb_prepare_dt)"));
    mass_ = volume_ = 0;
    nmobile_ = 0;
    for (PetscInt b = 0; b < w->s.size(); b++)
      if (w->s.kind[b] == BodyKind::mobile) {
        mass_ += 1 / w->s.invm(b);
        volume_ += 4.0 / 3.0 * M_PI * std::pow(w->s.radius(b), 3);
        nmobile_++;
      }
    applyStage(w);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "split_bottom: %" PetscInt_FMT " grains, %zu glued, lx %g ly %g m (%.4g x %.4g R_max), gas "
                          "height %.4g m, F_pist %g N, %s\n",
                          nmobile_, roles_.size() - (size_t)nmobile_, p_.lx, p_.ly, p_.lx / p_.r_max, p_.ly / p_.r_max,
                          gas_height_, p_.pressure * p_.area(), p_.gravity ? "gravity after compression" : "no gravity"));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode beforeStep(World *w, bool *stop) override {
    PetscFunctionBeginUser;
    *stop = false;
    const bool rest = rest_;
    if (stage_ == compress && rest) {
      if (p_.stop_after == SBStopAfter::compressed || (p_.stop_after == SBStopAfter::prepared && !p_.gravity)) {
        *stop = true;
        PetscFunctionReturn(PETSC_SUCCESS);
      }
      PetscCall(enter(w, p_.gravity ? settle : preshear));
    } else if (stage_ == settle && rest) {
      if (p_.stop_after == SBStopAfter::prepared) {
        *stop = true;
        PetscFunctionReturn(PETSC_SUCCESS);
      }
      PetscCall(enter(w, preshear));
    }
    if (stage_ == preshear && lambda_ >= p_.preshear_lambda - 1e-9) {
      if (p_.stop_after == SBStopAfter::preshear) *stop = true;
      else PetscCall(enter(w, measure));
    }
    if (stage_ == done) *stop = true;
    if (stage_ == compress) { // the governed piston (see the top of the file)
      const double F = p_.pressure * p_.area(), m = w->piston.mass;
      w->piston.force = std::clamp(m * (w->piston.vz + p_.compress_velocity) / w->par.dt, 0.0, F);
    }
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode afterStep(const World &w, const Stepper &st, StepRecord *rec, Output *out) override {
    (void)st;
    PetscFunctionBeginUser;
    const int ran = stage_;
    // summed, not 2 v (t - t_shear) / R_max: a run continued at another v_shear keeps its lambda
    if (stage_ >= preshear) lambda_ += 2 * p_.v_shear * w.par.dt / p_.r_max;
    rec->lambda = lambda_;
    double v2 = 0;
    for (PetscInt b = 0; b < grains(w); b++)
      if (w.s.kind[b] == BodyKind::mobile) v2 += w.s.v.col(b).squaredNorm() / w.s.invm(b);
    if (dec_) PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &v2, 1, MPI_DOUBLE, MPI_SUM, dec_->comm()));
    const double v_rms = std::sqrt(v2 / mass_);
    PetscCall(recordContacts(w, out));
    const double h = w.piston.z;
    out->recordExtra("packing_fraction", h > 0 ? volume_ / (p_.area() * h) : 0.0);
    out->recordExtra("v_rms", v_rms);
    out->recordExtra("stage", ran);
    stage_steps_++;
    if (stage_ == compress || stage_ == settle) {
      const double load = p_.pressure * p_.area(); // the piston's weight is part of it (applyStage)
      if (block_steps_ == 0) {
        block_z0_ = h, block_t0_ = w.t, block_ferr_ = 0, block_vmax_ = 0;
      } else {
        block_ferr_ += std::fabs(rec->piston_force - load) / load;
        block_vmax_ = std::max(block_vmax_, v_rms);
      }
      if (++block_steps_ > p_.rest_steps) {
        const double vp = (h - block_z0_) / (w.t - block_t0_), ferr = block_ferr_ / p_.rest_steps;
        rest_ = std::fabs(vp) < p_.rest_piston_velocity && ferr < p_.rest_force_tol && block_vmax_ < p_.rest_grain_velocity;
        last_vp_ = vp, last_ferr_ = ferr, last_vmax_ = block_vmax_;
        block_steps_ = 0;
        char atol[32] = "0: -fc_atol";
        if (p_.prepare_fc_atol > 0) std::snprintf(atol, sizeof atol, "%g", p_.prepare_fc_atol);
        PetscCheck(rest_ || stage_steps_ <= p_.rest_max_steps, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED,
                   "split_bottom: the %s stage did not come to rest within %" PetscInt_FMT
                   " steps (last block: mean piston velocity %.3g m/s, force error %.3g, max v_rms %.3g m/s; "
                   "-sb_rest_piston_velocity %g, -sb_rest_force_tol %g, -sb_rest_grain_velocity %g, -sb_rest_max_steps); "
                   "a v_rms held just above its bound can be the solver's error, which a tighter -sb_prepare_fc_atol "
                   "(now %s) lowers",
                   stage_ == compress ? "compress" : "settle", p_.rest_max_steps, vp, ferr, block_vmax_,
                   p_.rest_piston_velocity, p_.rest_force_tol, p_.rest_grain_velocity,
                   atol);
      }
    } else if (stage_ == measure) {
      fields_.addStep(w, grains(w));
      hsum_ += h * w.par.dt;
      const double end = windowEnd(window_);
      if (lambda_ >= end - 1e-9) PetscCall(closeWindow(w, out));
    }
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode finish(const World &w, Output *out) override {
    PetscFunctionBeginUser;
    if (!fields_.hasGrid() || !writes()) PetscFunctionReturn(PETSC_SUCCESS);
    hid_t g;
    PetscCall(H5RequireGroup(out->file(), "fields", &g));
    PetscCall(fields_.writeGrid(g));
    PetscCall(writeFieldAttributes(w, g));
    H5Gclose(g);
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  // /fields' attributes, rewritten at every closed window too, so that the partial file of a long
  // run (flushed there) can be analysed while it runs (sb-analyze --allow-incomplete).
  PetscErrorCode writeFieldAttributes(const World &w, hid_t g) const {
    PetscFunctionBeginUser;
    const double H = htime_ > 0 ? hsum_all_ / htime_ : w.piston.z;
    for (auto [name, v] : std::initializer_list<std::pair<const char *, double>>{
             {"lx", p_.lx}, {"ly", p_.ly}, {"r_max", p_.r_max}, {"r_min", p_.r_min}, {"v_shear", p_.v_shear},
             {"gravity", p_.gravity ? 1.0 : 0.0}, {"g", p_.g}, {"pressure", p_.pressure}, {"H", H},
             {"density", p_.density}, {"mu", w.mu_spheres}, {"dt", w.par.dt}, {"n_grains", (double)nmobile_},
             {"grain_mass", mass_},
             {"preshear_lambda", p_.preshear_lambda}, {"window_lambda", p_.window_lambda},
             {"packing_fraction", H > 0 ? volume_ / (p_.area() * H) : 0.0}})
      PetscCall(H5WriteAttrDouble(g, name, v));
    PetscCall(H5WriteAttrInt(g, "windows", window_));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode saveState(std::vector<char> *bytes) const override {
    ByteWriter o;
    o.put(stage_);
    o.put<int>(rest_);
    o.put<int64_t>(block_steps_);
    o.put<int64_t>(stage_steps_);
    o.put<int64_t>(window_);
    for (double v : {t_shear_, lambda_, window_begin_, hsum_, hsum_all_, htime_, block_z0_, block_t0_, block_ferr_,
                     block_vmax_})
      o.put(v);
    fields_.save(&o);
    *bytes = std::move(o.bytes());
    return PETSC_SUCCESS;
  }

  PetscErrorCode loadState(World *w, const std::vector<char> &bytes) override {
    ByteReader in(bytes, "checkpoint: split_bottom state");
    int64_t i64[3];
    int rest;
    PetscFunctionBeginUser;
    PetscCall(in.get(&stage_));
    PetscCall(in.get(&rest));
    rest_ = rest;
    for (int64_t &v : i64) PetscCall(in.get(&v));
    block_steps_ = (PetscInt)i64[0], stage_steps_ = (PetscInt)i64[1], window_ = (PetscInt)i64[2];
    for (double *v : {&t_shear_, &lambda_, &window_begin_, &hsum_, &hsum_all_, &htime_, &block_z0_, &block_t0_,
                      &block_ferr_, &block_vmax_})
      PetscCall(in.get(v));
    PetscCall(fields_.load(&in));
    PetscCheck(in.left() == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
               "checkpoint: split_bottom state has %zu trailing bytes", in.left());
    if (!writes()) fields_.reset(); // rank 0 restored the sums (collectState)
    if (stage_ == done && window_ < p_.windows) PetscCall(continueMeasuring(w));
    applyStage(w);
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  // A finished run given more -sb_windows: the next window starts at its end.
  PetscErrorCode continueMeasuring(World *w) {
    PetscFunctionBeginUser;
    const double end = windowEnd(window_);
    PetscCheck(end > lambda_ + 0.5 * p_.window_lambda, PETSC_COMM_WORLD, PETSC_ERR_ARG_INCOMP,
               "split_bottom: the checkpoint ended at lambda %g after %" PetscInt_FMT " windows; with "
               "-sb_preshear_lambda %g and -sb_window_lambda %g window %" PetscInt_FMT " would end at lambda %g: "
               "continue with the lambda scheme of the run continued",
               lambda_, window_, p_.preshear_lambda, p_.window_lambda, window_, end);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "split_bottom: step %" PetscInt_FMT " lambda %.3f: continuing a finished run, windows %" PetscInt_FMT
                          "..%" PetscInt_FMT " at v_shear %g m/s\n",
                          w->step, lambda_, window_, p_.windows - 1, p_.v_shear));
    PetscCall(enter(w, measure)); // the grid is the checkpoint's
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode collectState() override {
    PetscFunctionBeginUser;
    if (dec_ && fields_.hasGrid()) PetscCall(fields_.collect(dec_->comm()));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  std::string stage() const override { return StageName(stage_); }
  std::string status() const override {
    switch (stage_) {
    case compress:
    case settle: {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: last block v_piston %.2e m/s, force err %.2e, v_rms max %.2e m/s",
                    stage_ == compress ? "compress" : "settle", last_vp_, last_ferr_, last_vmax_);
      return buf;
    }
    case preshear: return "preshear";
    case measure: return "window " + std::to_string(window_ + 1) + "/" + std::to_string(p_.windows);
    default: return "done";
    }
  }
  bool endsRun() const override { return true; }
  double progress() const override {
    if (stage_ != preshear && stage_ != measure) return -1;
    return lambda_ / windowEnd(p_.windows - 1);
  }
  // The lambda at which measuring window k ends.
  double windowEnd(PetscInt k) const { return p_.preshear_lambda + (k + 1) * p_.window_lambda; }
  PetscReal solverAtol() const override { return stage_ <= settle ? p_.prepare_fc_atol : 0; }

private:
  // Local sphere b's role; decomposed, the grains are the rank's own spheres.
  bool split() const { return dec_ && dec_->distributed(); }
  SBRole role(PetscInt b) const { return roles_[split() ? dec_->globalId(b) : b]; }
  PetscInt grains(const World &w) const { return split() ? dec_->owned() : w.s.size(); }

  // What follows from the stage and the options: gravity, the piston's load, wall motion.
  void applyStage(World *w) const {
    // Preparation and shear may use different steps (-sb_prepare_dt, -world_dt).
    w->par.dt = stage_ >= preshear ? shear_dt_ : p_.prepare_dt;
    const bool gravity = p_.gravity && stage_ >= settle;
    w->par.gravity = gravity ? Vec3(0, 0, -p_.g) : Vec3::Zero();
    const double F = p_.pressure * p_.area();
    w->piston.mass = stage_ == compress ? std::max(p_.piston_mass, F * w->par.dt / p_.compress_velocity)
                                        : p_.piston_mass;
    // The load on the grains is p lx ly: the piston's weight is part of it.
    w->piston.force = F - (gravity ? w->piston.mass * p_.g : 0.0);
    const double v = stage_ >= preshear ? p_.v_shear : 0.0;
    for (PetscInt b = 0; b < w->s.size(); b++) {
      const SBRole r = role(b);
      if (r == SBRole::mobile) continue;
      const double sign = r == SBRole::bottom_left || r == SBRole::wall_left ? -1 : 1;
      w->s.v_drive.col(b) = Vec3(0, sign * v, 0);
      w->s.v.col(b) = w->s.v_drive.col(b);
    }
  }

  PetscErrorCode enter(World *w, int stage) {
    PetscFunctionBeginUser;
    const int from = stage_;
    if (stage == preshear) {
      t_shear_ = w->t;
      lambda_ = 0;
    }
    if (stage == measure && p_.windows == 0) stage = done; // nothing to measure
    if (stage == measure) {
      if (!fields_.hasGrid()) {
        FieldGrid g;
        g.nx = std::max(1, (int)std::lround(p_.lx / p_.field_dx));
        g.dx = p_.lx / g.nx;
        g.dz = p_.field_dz;
        // Grains nest into the rough bottom below z = 0 (the tiny cell lost 1.7% of its mass
        // there): whole rows down to the back-stop plane keep every centre on the grid and the
        // rows above z = 0 where they were.
        const int below = (int)std::ceil(p_.surface() / g.dz);
        g.z0 = -below * g.dz;
        g.nz = below + std::max(1, (int)std::ceil((w->piston.z + 2 * p_.r_max) / g.dz));
        g.ly = p_.ly;
        fields_.setGrid(g);
      }
      fields_.reset();
      window_begin_ = lambda_;
      hsum_ = 0;
    }
    stage_ = stage;
    stage_steps_ = block_steps_ = 0;
    rest_ = false;
    applyStage(w);
    // with the stage's dt: the run's opening line gives the dt it started with (a shear run restarted
    // from a prepared cell starts at -sb_prepare_dt)
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "split_bottom: step %" PetscInt_FMT " t %.5g s: %s -> %s%s, dt %g s\n", w->step,
                          w->t, StageName(from), StageName(stage_), stage_ == preshear ? " (shearing starts)" : "", w->par.dt));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode closeWindow(const World &w, Output *out) {
    hid_t g, wg;
    PetscFunctionBeginUser;
    if (dec_) PetscCall(fields_.reduce(dec_->comm()));
    const double H = hsum_ / fields_.time();
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "split_bottom: window %" PetscInt_FMT " lambda %.3f..%.3f, H %.4g m (%.3f R_max)\n",
                          window_, window_begin_, lambda_, H, H / p_.r_max));
    hsum_all_ += hsum_;
    htime_ += fields_.time();
    const PetscInt k = window_++;
    if (writes()) {
      PetscCall(H5RequireGroup(out->file(), "fields", &g));
      PetscCall(fields_.writeGrid(g));
      PetscCall(fields_.writeWindow(g, (int)k, window_begin_, lambda_));
      PetscCall(H5RequireGroup(g, ("window_" + std::to_string(k)).c_str(), &wg));
      PetscCall(H5WriteAttrDouble(wg, "H", H));
      H5Gclose(wg);
      PetscCall(writeFieldAttributes(w, g));
      H5Gclose(g);
      PetscCall(H5Flush(out->file()));
    }
    fields_.reset();
    window_begin_ = lambda_;
    hsum_ = 0;
    if (window_ >= p_.windows) stage_ = done;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  // Forces on the boundaries and the coordination number from this step's impulses.
  //   bottom_force  normal (downward) force of the grains on the bottom: its glued grains and
  //                 the back-stop plane; side_force_z: vertical (downward) force on the side
  //                 walls, side_force_n: their normal (|x|) force; coordination: force-carrying contacts per grain, a grain-grain
  //                 contact counting for both grains, a grain-boundary contact for one.
  PetscErrorCode recordContacts(const World &w, Output *out) const {
    PetscFunctionBeginUser;
    const Contacts &c = w.c;
    const PetscInt n = w.s.size();
    const double dt = w.par.dt;
    double bottom = 0, side = 0, side_n = 0, ends = 0;
    for (PetscInt k = 0; k < c.size(); k++) {
      const double rn = c.r_world.col(k).dot(c.n.col(k));
      if (rn <= 0) continue;
      const PetscInt i = c.i[k];
      const double fz = c.r_world(2, k) / dt; // force on the grain j, upward when pushed by the bottom
      bool is_bottom = false, is_side = false;
      if (i < n) {
        const SBRole r = role(i);
        is_bottom = r == SBRole::bottom_left || r == SBRole::bottom_right;
        is_side = r == SBRole::wall_left || r == SBRole::wall_right;
        ends += r == SBRole::mobile ? 2 : 1;
      } else if (i < w.pistonId()) {
        is_bottom = w.planes[i - n].name == "bottom";
        is_side = !is_bottom;
        ends += 1;
      } else {
        ends += 1;
      }
      if (is_bottom) bottom += fz;
      if (is_side) side += fz, side_n += std::fabs(c.r_world(0, k)) / dt;
    }
    if (dec_) { // sums over the ranks' own contacts
      double sums[4] = {bottom, side, side_n, ends};
      PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, sums, 4, MPI_DOUBLE, MPI_SUM, dec_->comm()));
      bottom = sums[0], side = sums[1], side_n = sums[2], ends = sums[3];
    }
    out->recordExtra("bottom_force", bottom);
    out->recordExtra("side_force_z", side);
    out->recordExtra("side_force_n", side_n);
    out->recordExtra("coordination", nmobile_ ? ends / nmobile_ : 0.0);
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  SBParams p_;
  std::vector<SBRole> roles_;
  double gas_height_ = 0, mass_ = 0, volume_ = 0, shear_dt_ = 0;
  PetscInt nmobile_ = 0;
  // State (checkpointed).
  int stage_ = compress;
  bool rest_ = false;
  PetscInt block_steps_ = 0, stage_steps_ = 0, window_ = 0;
  // t_shear_: when shearing began (kept in the checkpoint; lambda itself is summed step by step)
  double t_shear_ = 0, lambda_ = 0, window_begin_ = 0, hsum_ = 0, hsum_all_ = 0, htime_ = 0;
  double block_z0_ = 0, block_t0_ = 0, block_ferr_ = 0, block_vmax_ = 0;
  double last_vp_ = NAN, last_ferr_ = NAN, last_vmax_ = NAN; // for progress lines only
  FieldAccumulator fields_;
};

} // namespace

std::unique_ptr<Case> CaseCreate_split_bottom() { return std::make_unique<CaseSplitBottom>(); }

} // namespace delassus
