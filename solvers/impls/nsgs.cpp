// nsgs: nonsmooth (projected) Gauss–Seidel over contacts with 3x3 local solves.
//
// A sweep visits the contacts in the chosen order (-fc_nsgs_order natural|reverse|shuffle);
// for contact i it forms c_i = q_i + Σ_{j≠i} W_ij r_j from the current r, solves the local
// Coulomb problem (-fc_nsgs_local analytic|projection|newton_ac|hybrid, see fc_local.hpp) and
// relaxes r_i ← ω r_i^local + (1 − ω) r_i (-fc_nsgs_omega; projected back onto K when ω > 1).
// The sweep reads W's blocks in place (block CSR from MatGetRowIJ + MatSeqBAIJGetArray), so a
// sweep with the analytic local solver costs about one MatMult; its block-row products use
// AVX2/FMA where the CPU has them (-fc_nsgs_simd, nsgs_rows.hpp: half the sweep's instructions). With the low-rank form of W
// (fc.hpp: the piston) it reads the sparse part and carries s = U^T r, so a contact of the
// piston costs O(k) more instead of a dense row of blocks.
//
// The convergence test costs a MatMult (u = W r + q and the natural map), so it runs every k
// sweeps (-fc_nsgs_check_every k) or, by default (k = 0), on an adaptive schedule: the next
// check is placed at half the number of sweeps the observed linear rate predicts, capped at a
// fraction of the sweeps done (1/8, or 1/4 with the prediction below). With -fc_monitor and
// k = 0 every sweep is checked. Iterations count sweeps.
// On shear steps the residual falls sublinearly in the tail, so the rate model overshoots; but
// the ratio of the sweep's change ‖Δr‖ (free in the sweep) to the natural-map residual stays
// nearly constant there. So, by default (-fc_nsgs_check_predict, adaptive schedule only), a
// check also runs whenever the last check's residuals, scaled by this sweep's ‖Δr‖ over that of
// the checked sweep, fall below the tolerance. Convergence is still decided by the true
// residual, so the answer meets the same tolerance; only the stopping sweep moves (earlier).
//
// -fc_nsgs_anderson_m m > 0 accelerates the sweep map (fc_anderson.hpp): every
// -fc_nsgs_anderson_every k sweeps form one application of G, and the iterate is mixed from
// the last m ones. The slow mode of a sheared column (its normal impulses scaling together
// with the piston's load: Gauss–Seidel moves it one contact per sweep) is nearly linear, which
// is what Anderson's secant model captures. Default m = 5 (deeper measured alike), every
// sweep; -fc_nsgs_anderson_m 0 gives plain nsgs. Measurements of these defaults and of the
// measures tried and not kept: docs/fc-tools.md ("nsgs on shear steps").
//
// Under MPI (MATMPIBAIJ) nsgs is a hybrid: Gauss–Seidel on the rank's contacts, Jacobi on the
// coupling to other ranks' contacts, exchanged before every sweep, the bodies that several
// ranks touch split among them (nsgs_ranks.hpp). With the engine's colours (FCProblem::colour:
// the halves of each rank's slab) a sweep is two half-sweeps, each from an exchange, and the
// Jacobi part is left to the piston (and to grains of thin slabs): on the small split-bottom
// cell, 18 shear steps, 2 ranks take about the one-rank sweep count instead of 1.4x it
// (docs/parallel.md). The residual is the global one of the same r, identical in meaning for
// any number of ranks. Without colours (an FCLIB file on several ranks) the Jacobi part
// converges more slowly (GranularFCC-6x6x6: 4829 sweeps on 2 ranks, 2332 on one) and does not
// tolerate over-relaxation: keep ω ≤ 1 under MPI.
#include "solvers/fc.hpp"
#include "solvers/fc_anderson.hpp"
#include "solvers/fc_cone.hpp"
#include "solvers/fc_lowrank.hpp"
#include "solvers/impls/nsgs_ranks.hpp"
#include "solvers/impls/nsgs_rows.hpp"
#include "solvers/local/fc_local.hpp"

#include <petscmat.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <random>

namespace delassus {

namespace {

PetscLogEvent FC_NSGS_Sweep = 0, FC_NSGS_Anderson = 0;

struct SweepData {
  FCBlockCSR A;                 // diagonal part (all of W on one rank)
  const PetscInt *diag;         // diagonal block index per row
  const FCLocalBlock *blk;      // local-solver data per contact
  const PetscScalar *cbase;     // q (+ off-rank coupling) per contact
  const PetscScalar *mu;
  const PetscInt *order;        // the rows to sweep, in order
  PetscInt norder;
  FCLocalKind kind;
  FCLocalParams prm;
  PetscReal omega;
  // Low-rank term U diag(C) U^T (k = 0: none): s = U^T r, carried through the sweep.
  PetscInt k = 0;
  const PetscInt *slot = nullptr; // per contact: row block of U in u, or -1
  const PetscScalar *u = nullptr, *C = nullptr;
  PetscScalar *s = nullptr;
};

// One Gauss–Seidel sweep in place on r; returns the number of failed local solves. With
// Estimate, *est2 = ‖Δr‖², the squared change of r the sweep made (a residual estimate at no
// MatMult: on shear steps its ratio to the natural-map residual stays within ~1% over hundreds
// of sweeps).
template <bool Relax, bool Estimate, class Row>
__attribute__((always_inline)) inline PetscInt SweepWith(const SweepData &d, PetscScalar *r, PetscReal *est2) {
  const PetscInt *ia = d.A.ia, *ja = d.A.ja;
  const PetscScalar *wa = d.A.a;
  const bool closed_form = d.kind == FCLocalKind::analytic || d.kind == FCLocalKind::hybrid;
  PetscInt failed = 0;
  PetscReal e2 = 0;
  for (PetscInt n = 0; n < d.norder; n++) {
    const PetscInt i = d.order[n];
    PetscReal c[3] = {d.cbase[3 * i], d.cbase[3 * i + 1], d.cbase[3 * i + 2]};
    Row::add(ja, wa, ia[i], d.diag[i], ia[i + 1], r, c);
    PetscScalar *ri = r + 3 * i;
    const PetscInt e = d.k ? d.slot[i] : -1;
    const PetscScalar *ue = e >= 0 ? d.u + 3 * d.k * e : nullptr;
    const PetscReal r_old[3] = {ri[0], ri[1], ri[2]};
    if (ue) // the other contacts' share of U_i C U^T r: U_i C (s - U_i^T r_i)
      for (PetscInt j = 0; j < d.k; j++) {
        const PetscScalar *uj = ue + j;
        const PetscReal t = d.C[j] * (d.s[j] - (uj[0] * ri[0] + uj[d.k] * ri[1] + uj[2 * d.k] * ri[2]));
        c[0] += uj[0] * t, c[1] += uj[d.k] * t, c[2] += uj[2 * d.k] * t;
      }
    const FCLocalBlock &b = d.blk[i];
    PetscReal rl[3] = {ri[0], ri[1], ri[2]};
    if (closed_form && b.sphere) FCLocalAnalyticInv(d.mu[i], b.ia, b.ib, c, rl);
    else if (!FCLocalSolve(d.kind, d.mu[i], b, c, rl, d.prm)) failed++;
    if (Relax) {
      for (int j = 0; j < 3; j++) ri[j] = d.omega * rl[j] + (1 - d.omega) * ri[j];
      if (d.omega > 1) FCProjectCone(d.mu[i], ri);
    } else {
      ri[0] = rl[0], ri[1] = rl[1], ri[2] = rl[2];
    }
    if (Estimate) {
      const PetscReal d0 = ri[0] - r_old[0], d1 = ri[1] - r_old[1], d2 = ri[2] - r_old[2];
      e2 += d0 * d0 + d1 * d1 + d2 * d2;
    }
    if (ue)
      for (PetscInt j = 0; j < d.k; j++) {
        const PetscScalar *uj = ue + j;
        d.s[j] += uj[0] * (ri[0] - r_old[0]) + uj[d.k] * (ri[1] - r_old[1]) + uj[2 * d.k] * (ri[2] - r_old[2]);
      }
  }
  if (Estimate) *est2 = e2;
  return failed;
}

template <bool Relax, bool Estimate> PetscInt Sweep(const SweepData &d, PetscScalar *r, PetscReal *est2) {
  return SweepWith<Relax, Estimate, NSGSRowScalar>(d, r, est2);
}
#ifdef DELASSUS_NSGS_AVX2
template <bool Relax, bool Estimate> DELASSUS_AVX2 PetscInt SweepAVX2(const SweepData &d, PetscScalar *r, PetscReal *est2) {
  return SweepWith<Relax, Estimate, NSGSRowAVX2>(d, r, est2);
}
#endif

// One sweep with the chosen variant (relaxation, estimate, kernel).
PetscInt SweepOnce(const SweepData &d, bool avx2, bool estimate, PetscScalar *r, PetscReal *est2) {
  const bool relax = d.omega != 1;
#ifdef DELASSUS_NSGS_AVX2
  if (avx2) {
    if (estimate) return relax ? SweepAVX2<true, true>(d, r, est2) : SweepAVX2<false, true>(d, r, est2);
    return relax ? SweepAVX2<true, false>(d, r, est2) : SweepAVX2<false, false>(d, r, est2);
  }
#else
  (void)avx2;
#endif
  if (estimate) return relax ? Sweep<true, true>(d, r, est2) : Sweep<false, true>(d, r, est2);
  return relax ? Sweep<true, false>(d, r, est2) : Sweep<false, false>(d, r, est2);
}

// When to test convergence next (see the header comment). The rate is measured on the scaled
// residual and aimed at whichever of the relative (on it) and absolute (on e) tolerances is
// nearer; with an absolute tolerance alone (the split-bottom cases) it used to fall back to
// the 1/8 cap.
class CheckSchedule {
public:
  CheckSchedule(PetscInt every, bool monitor, bool predict, PetscReal rtol, PetscReal atol, PetscInt max_it)
      : every_(every > 0 ? every : (monitor ? 1 : 0)), predict_(predict && !every_), cap_div_(predict_ ? 4 : 8),
        rtol_(rtol), atol_(atol), max_it_(max_it), next_(std::max<PetscInt>(every_, 1)) {}
  bool due(PetscInt it) const { return it >= next_ || it >= max_it_; }
  // The sweep's residual estimate est (‖Δr‖, Sweep<., true>) scales the residuals of the last
  // check: true when they predict convergence. est is not a residual (not even its units), but
  // its ratio to one stays steady, and the ratio of estimates cancels it.
  bool predictsConverged(PetscReal est) const {
    if (predict_ && last_est_ > 0) {
      const PetscReal f = est / last_est_;
      return (rtol_ > 0 && f * last_res_ <= rtol_) || (atol_ > 0 && f * last_e_ <= atol_);
    }
    return false;
  }
  void checked(PetscInt it, PetscReal scaled, PetscReal e, PetscReal est) {
    last_e_ = e, last_est_ = est;
    PetscInt step = every_;
    if (!every_) {
      step = std::max<PetscInt>(1, it / cap_div_);
      if (last_it_ > 0 && scaled > 0 && last_res_ > 0 && scaled < last_res_ && (rtol_ > 0 || (atol_ > 0 && e > 0))) {
        const PetscReal rate = (std::log(scaled) - std::log(last_res_)) / (PetscReal)(it - last_it_);
        PetscReal gap = -PETSC_MAX_REAL; // log of the nearer tolerance over the residual (< 0)
        if (rtol_ > 0) gap = std::max(gap, std::log(rtol_) - std::log(scaled));
        if (atol_ > 0 && e > 0) gap = std::max(gap, std::log(atol_) - std::log(e));
        step = std::clamp<PetscInt>((PetscInt)(0.5 * gap / rate), 1, step);
      }
    }
    last_it_ = it;
    last_res_ = scaled;
    next_ = it + step;
  }

private:
  PetscInt every_;
  bool predict_;
  PetscInt cap_div_; // checks at least every 1/cap_div_ of the sweeps done
  PetscReal rtol_, atol_;
  PetscInt max_it_, next_, last_it_ = 0;
  PetscReal last_res_ = 0, last_e_ = 0, last_est_ = 0;
};

class FCNSGS : public FCSolver {
public:
  using FCSolver::FCSolver;

protected:
  PetscErrorCode setFromOptionsImpl(PetscOptionItems *PetscOptionsObject) override {
    const char *orders[] = {"natural", "reverse", "shuffle"};
    PetscInt io = order_;
    PetscFunctionBeginUser;
    PetscOptionsHeadBegin(PetscOptionsObject, "NSGS options");
    PetscCall(FCLocalOptions(PetscOptionsObject, "nsgs", &local_, &prm_));
    PetscCall(PetscOptionsReal("-nsgs_omega", "Relaxation factor", "FCNSGS", omega_, &omega_,
                               nullptr));
    PetscCall(PetscOptionsEList("-nsgs_order", "Contact ordering", "FCNSGS", orders, 3,
                                orders[io], &io, nullptr));
    PetscCall(PetscOptionsInt("-nsgs_seed", "Seed of the shuffled ordering", "FCNSGS", seed_,
                              &seed_, nullptr));
    PetscCall(PetscOptionsInt("-nsgs_check_every",
                              "Test convergence every k sweeps (0: adaptive schedule)", "FCNSGS",
                              check_every_, &check_every_, nullptr));
    PetscCall(PetscOptionsBool("-nsgs_check_predict",
                               "Adaptive schedule: also test when the sweep's own residual estimate predicts convergence",
                               "FCNSGS", predict_, &predict_, nullptr));
    PetscCall(PetscOptionsBool("-nsgs_simd", "Block-row products with AVX2/FMA when the CPU has them (nsgs_rows.hpp)",
                               "FCNSGS", simd_, &simd_, nullptr));
    PetscCall(PetscOptionsInt("-nsgs_anderson_m", "Anderson acceleration depth (0: none)", "FCNSGS",
                              aa_m_, &aa_m_, nullptr));
    PetscCall(PetscOptionsInt("-nsgs_anderson_every", "Sweeps per Anderson-mixed application of the sweep map",
                              "FCNSGS", aa_every_, &aa_every_, nullptr));
    PetscCall(PetscOptionsReal("-nsgs_anderson_safeguard",
                               "Restart Anderson when the sweep change grows by more than this factor after a mix",
                               "FCNSGS", aa_safeguard_, &aa_safeguard_, nullptr));
    PetscCall(PetscOptionsInt("-nsgs_anderson_stall",
                              "Stop mixing when the residual fell by < 1% over this many sweeps (0: never)",
                              "FCNSGS", aa_stall_, &aa_stall_, nullptr));
    PetscCall(PetscOptionsEnum("-nsgs_split", "Across ranks: bodies several ranks touch split among them (nsgs_ranks.hpp)",
                               "FCNSGS", NSGSSplitNames, (PetscEnum)split_, (PetscEnum *)&split_, nullptr));
    PetscOptionsHeadEnd();
    PetscCheck(aa_m_ >= 0 && aa_every_ >= 1 && aa_safeguard_ > 0 && aa_stall_ >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%snsgs_anderson_m must be >= 0, _every >= 1, _safeguard > 0, _stall >= 0; got %" PetscInt_FMT
               ", %" PetscInt_FMT ", %g, %" PetscInt_FMT,
               prefix_.c_str(), aa_m_, aa_every_, (double)aa_safeguard_, aa_stall_);
    PetscCheck(omega_ > 0 && omega_ < 2, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%snsgs_omega must lie in (0, 2), got %g", prefix_.c_str(), (double)omega_);
    PetscCheck(check_every_ >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%snsgs_check_every must be >= 0, got %" PetscInt_FMT, prefix_.c_str(),
               check_every_);
    order_ = (int)io;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode viewImpl(PetscViewer v) const override {
    const char *orders[] = {"natural", "reverse", "shuffle"};
    PetscFunctionBeginUser;
    PetscCall(PetscViewerASCIIPrintf(
        v, "local solver %s (tol %g, max_it %" PetscInt_FMT "), omega %g, order %s, check every %s\n",
        FCLocalKindNames[(int)local_], (double)prm_.tol, prm_.max_it, (double)omega_, orders[order_],
        check_every_ ? std::to_string(check_every_).c_str()
                     : (predict_ ? "adaptive, and when the sweep's estimate predicts convergence" : "adaptive")));
    PetscCall(PetscViewerASCIIPrintf(v, "block-row products: %s\n",
                                     simd_ && NSGSHaveAVX2() ? "AVX2/FMA" : (simd_ ? "scalar (no AVX2/FMA on this CPU)" : "scalar")));
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(comm_, &size));
    if (size > 1) PetscCall(PetscViewerASCIIPrintf(v, "across ranks: split of shared bodies %s\n", NSGSSplitNames[(int)split_]));
    if (aa_m_)
      PetscCall(PetscViewerASCIIPrintf(v, "Anderson acceleration: depth %" PetscInt_FMT ", every %" PetscInt_FMT
                                          " sweeps, restart when the sweep change grows by > %g, stall after %" PetscInt_FMT
                                          " sweeps\n",
                                       aa_m_, aa_every_, (double)aa_safeguard_, aa_stall_));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  PetscErrorCode solveImpl(const FCProblem &p, Vec r, Vec u, FCResult *res) override {
    PetscFunctionBeginUser;
    if (!FC_NSGS_Sweep) {
      PetscCall(PetscLogEventRegister("FCNSGSSweep", MAT_CLASSID, &FC_NSGS_Sweep));
      PetscCall(PetscLogEventRegister("FCNSGSAnderson", MAT_CLASSID, &FC_NSGS_Anderson));
    }
    const char *name = p.name.c_str();
    const std::string opt = "-" + prefix_ + "nsgs_local";
    PetscBool mpi;
    Mat Ad = FCProblemSparse(p), Ao = nullptr;
    const PetscInt *colmap = nullptr;
    PetscCall(PetscObjectTypeCompare((PetscObject)Ad, MATMPIBAIJ, &mpi));
    if (mpi) PetscCall(MatMPIBAIJGetSeqBAIJ(FCProblemSparse(p), &Ad, &Ao, &colmap));

    SweepData d;
    std::vector<PetscInt> diag, order;
    std::vector<FCLocalBlock> blocks;
    FCLowRankRows lr;
    std::vector<PetscScalar> s;
    PetscCall(FCLowRankRowsGet(p, &lr));
    const bool avx2 = simd_ && NSGSHaveAVX2();
    NSGSRanks ranks; // under MPI: the exchange, and the sweep's operator Ad + the split
    if (Ao) PetscCall(ranks.setUp(p, Ad, Ao, colmap, split_, avx2, &lr, &Ad));
    PetscCall(FCLocalBlocksFromProblem(p, local_, opt.c_str(), &blocks, Ao ? Ad : nullptr, ranks.lowRankSplit()));
    if (lr.k) {
      s.resize(lr.k);
      d.k = lr.k, d.slot = lr.slot.data(), d.u = lr.u.data(), d.C = lr.c.data(), d.s = s.data();
    }
    PetscCall(FCBlockCSRGet(Ad, name, &d.A));
    PetscCall(FCBlockCSRDiagonal(d.A, name, &diag));
    const PetscInt n = d.A.n;
    // The order within each colour (across ranks: nsgs_ranks.hpp), colour after colour.
    const PetscInt ncolours = Ao ? p.colours : 1;
    PetscCheck(ncolours == 1 || (PetscInt)p.colour.size() == n, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
               "%s: %" PetscInt_FMT " colours but %zu row colours for %" PetscInt_FMT " rows", name, ncolours,
               p.colour.size(), n);
    std::vector<PetscInt> cstart(ncolours + 1, 0);
    PetscCheck(p.order.empty() || (PetscInt)p.order.size() == n, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
               "%s: the problem's sweep order has %zu rows, W %" PetscInt_FMT, name, p.order.size(), n);
    if (p.order.empty()) {
      order.resize(n);
      std::iota(order.begin(), order.end(), 0);
    } else order = p.order; // natural = the problem's order, reverse its reverse
    if (ncolours > 1) {
      std::stable_sort(order.begin(), order.end(), [&](PetscInt a, PetscInt b) { return p.colour[a] < p.colour[b]; });
      for (PetscInt i = 0; i < n; i++) cstart[p.colour[i] + 1]++;
      std::partial_sum(cstart.begin(), cstart.end(), cstart.begin());
    } else cstart[1] = n;
    if (order_ == 1)
      for (PetscInt col = 0; col < ncolours; col++) std::reverse(order.begin() + cstart[col], order.begin() + cstart[col + 1]);
    std::optional<std::mt19937_64> rng; // seeding costs ~1 us: only when shuffling
    if (order_ == 2) rng.emplace(seed_);
    d.diag = diag.data();
    d.blk = blocks.data();
    d.kind = local_;
    d.prm = prm_;
    d.omega = omega_;

    std::vector<PetscScalar> cbase(Ao ? 3 * n : 0); // q + the coupling to other ranks, per sweep

    const PetscScalar *qa, *mua;
    PetscScalar *ra;
    PetscCall(VecGetArrayRead(p.q, &qa));
    PetscCall(VecGetArrayRead(p.mu, &mua));
    d.cbase = Ao ? cbase.data() : qa;
    d.mu = mua;
    FCReason reason = FCReason::iterating;
    const bool predict = predict_ && !check_every_ && !monitor_;
    CheckSchedule schedule(check_every_, monitor_, predict, rtol_, atol_, max_it_);
    PetscInt it = 0, failed = 0;
    if (max_it_ == 0) { // no sweep at all: just the test of the given r
      PetscReal scaled, e;
      PetscCall(FCResidual(p, r, u, residual_kind_, &scaled, &e));
      reason = checkConvergence(0, scaled, e, res);
    }
    std::optional<FCAnderson> aa;
    bool mixing = aa_m_ > 0;
    PetscInt stalled_at = 0;
    Vec x_aa = nullptr; // the point the current application of the sweep map started from
    if (aa_m_) {
      aa.emplace();
      PetscCall(aa->setUp(r, aa_m_, aa_safeguard_, aa_stall_));
      PetscCall(VecDuplicate(r, &x_aa));
    }
    while (reason == FCReason::iterating) {
      // mixed every sweep, the mix itself leaves the next start in x_aa
      if (mixing && it % aa_every_ == 0 && (aa_every_ > 1 || it == 0)) PetscCall(VecCopy(r, x_aa));
      PetscReal est2 = 0;
      for (PetscInt col = 0; col < ncolours; col++) {
        d.order = order.data() + cstart[col], d.norder = cstart[col + 1] - cstart[col];
        if (rng) std::shuffle(order.begin() + cstart[col], order.begin() + cstart[col + 1], *rng);
        if (Ao) PetscCall(ranks.coupling(r, qa, d.order, d.norder, col, cbase.data()));
        PetscCall(PetscLogEventBegin(FC_NSGS_Sweep, 0, 0, 0, 0));
        PetscCall(VecGetArray(r, &ra));
        if (d.k) PetscCall(lowRankProduct(lr, ra, ranks.lowRankSplit(), d.s));
        PetscReal e2 = 0;
        failed += SweepOnce(d, avx2, predict, ra, &e2);
        est2 += e2;
        PetscCall(VecRestoreArray(r, &ra));
        PetscCall(PetscLogEventEnd(FC_NSGS_Sweep, 0, 0, 0, 0));
      }
      if (predict && mpi) PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &est2, 1, MPIU_REAL, MPIU_SUM, comm_));
      const PetscReal est = std::sqrt(est2);
      it++;
      if (mixing && it % aa_every_ == 0) {
        PetscCall(PetscLogEventBegin(FC_NSGS_Anderson, 0, 0, 0, 0));
        PetscCall(aa->mix(p, x_aa, r, aa_every_ == 1 ? x_aa : nullptr));
        PetscCall(PetscLogEventEnd(FC_NSGS_Anderson, 0, 0, 0, 0));
      }
      if (!schedule.due(it) && !schedule.predictsConverged(est)) continue;
      PetscReal scaled, e;
      PetscCall(FCResidual(p, r, u, residual_kind_, &scaled, &e));
      reason = checkConvergence(it, scaled, e, res);
      schedule.checked(it, scaled, e, est);
      if (mixing && aa->stalled(it, scaled)) mixing = false, stalled_at = it;
      if (reason == FCReason::diverged_max_it) {
        PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPIU_INT, MPI_SUM, comm_));
        if (failed) reason = FCReason::diverged_local;
      }
      failed = 0;
    }
    if (aa && monitor_)
      PetscCall(PetscPrintf(comm_, "  %s nsgs: Anderson %" PetscInt_FMT " mixes, %" PetscInt_FMT " restarts%s\n",
                            name, aa->mixes(), aa->restarts(),
                            stalled_at ? (", stalled at sweep " + std::to_string(stalled_at)).c_str() : ""));
    PetscCall(VecDestroy(&x_aa));
    PetscCall(VecRestoreArrayRead(p.mu, &mua));
    PetscCall(VecRestoreArrayRead(p.q, &qa));
    PetscCall(FCBlockCSRRestore(&d.A));
    PetscCall(ranks.reset());
    res->iterations = it;
    res->reason = reason;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

private:
  // s = U^T r / split (one reduction under MPI: every rank's contacts add to it). Recomputed
  // before each sweep; within a sweep a rank updates it for its own contacts only (Jacobi
  // across ranks), on its share of the body (C scaled by split, nsgs_ranks.hpp).
  PetscErrorCode lowRankProduct(const FCLowRankRows &lr, const PetscScalar *r, PetscReal split, PetscScalar *s) const {
    PetscFunctionBeginUser;
    std::fill(s, s + lr.k, 0.0);
    for (size_t e = 0; e < lr.contact.size(); e++) {
      const PetscScalar *ue = lr.u.data() + 3 * lr.k * e, *ri = r + 3 * lr.contact[e];
      for (PetscInt j = 0; j < lr.k; j++) s[j] += ue[j] * ri[0] + ue[lr.k + j] * ri[1] + ue[2 * lr.k + j] * ri[2];
    }
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, s, (PetscMPIInt)lr.k, MPIU_SCALAR, MPIU_SUM, comm_));
    if (split != 1)
      for (PetscInt j = 0; j < lr.k; j++) s[j] /= split;
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  FCLocalKind local_ = FCLocalKind::hybrid;
  FCLocalParams prm_;
  PetscReal omega_ = 1.0;
  PetscInt seed_ = 0, check_every_ = 0;
  PetscBool predict_ = PETSC_TRUE, simd_ = PETSC_TRUE;
  PetscInt aa_m_ = 5, aa_every_ = 1, aa_stall_ = 100;
  PetscReal aa_safeguard_ = 1.0;
  int order_ = 0;
  NSGSSplit split_ = NSGSSplit::all;
};

} // namespace

std::unique_ptr<FCSolver> FCCreate_nsgs(MPI_Comm comm) { return std::make_unique<FCNSGS>(comm); }

} // namespace delassus
