#include "engine/step.hpp"

#include "engine/detect.hpp"
#include "engine/guard.hpp"

#include <cmath>

namespace delassus {

PetscLogEvent Stepper::ev_detect = 0, Stepper::ev_assemble = 0, Stepper::ev_solve = 0,
              Stepper::ev_update = 0, Stepper::ev_measure = 0, Stepper::ev_output = 0,
              Stepper::ev_migrate = 0;

PetscErrorCode Stepper::RegisterEvents() {
  PetscFunctionBeginUser;
  if (ev_detect) PetscFunctionReturn(PETSC_SUCCESS);
  PetscClassId id;
  PetscCall(PetscClassIdRegister("Delassus", &id));
  PetscCall(PetscLogEventRegister("Detect", id, &ev_detect));
  PetscCall(PetscLogEventRegister("Assemble", id, &ev_assemble));
  PetscCall(PetscLogEventRegister("Solve", id, &ev_solve));
  PetscCall(PetscLogEventRegister("Update", id, &ev_update));
  PetscCall(PetscLogEventRegister("Measure", id, &ev_measure));
  PetscCall(PetscLogEventRegister("Output", id, &ev_output));
  PetscCall(PetscLogEventRegister("Migrate", id, &ev_migrate));
  PetscFunctionReturn(PETSC_SUCCESS);
}

Stepper::~Stepper() {
  (void)VecDestroy(&r_);
  (void)VecDestroy(&u_);
  (void)FCProblemDestroy(&asm_.fc);
}

PetscErrorCode Stepper::setUp() {
  PetscFunctionBeginUser;
  PetscCall(RegisterEvents());
  PetscCall(FCSolverCreateFromOptions(dec_ ? dec_->comm() : PETSC_COMM_SELF, "fc_", &solver_));
  PetscOptionsBegin(PETSC_COMM_WORLD, "assemble_", "Assembly of W", "Stepper");
  PetscCall(PetscOptionsInt("-lowrank_min_contacts",
                            "The piston goes into W as a low-rank term U C U^T when it has at least this many "
                            "contacts (-1: never)",
                            "AssembleProblem", asm_.lowrank_min_contacts, &asm_.lowrank_min_contacts, nullptr));
  PetscCall(PetscOptionsRangeInt("-colours",
                                 "On several ranks: nsgs sweeps each slab's halves one after the other, an exchange "
                                 "between (2), or all its contacts between two exchanges (1)",
                                 "AssembleProblemDecomposed", asm_.colours, &asm_.colours, nullptr, 1, 2));
  const char *orders[] = {"rows", "top_down", "bottom_up"};
  PetscInt so = (PetscInt)asm_.sweep_order;
  PetscCall(PetscOptionsEList("-sweep_order",
                              "Order of nsgs' sweep: the contacts' rows, or by the height of the contact point",
                              "ContactSweepOrder", orders, 3, orders[so], &so, nullptr));
  asm_.sweep_order = (Assembly::SweepOrder)so;
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Stepper::checkFinite() const {
  PetscFunctionBeginUser;
  const Spheres &s = w_->s;
  for (PetscInt b = 0; b < s.size(); b++)
    PetscCheck(s.x.col(b).allFinite() && s.v.col(b).allFinite() && s.w.col(b).allFinite(),
               PETSC_COMM_SELF, PETSC_ERR_FP,
               "step %" PetscInt_FMT " (t = %g s): sphere %" PetscInt_FMT
               " has a non-finite position or velocity (x = %g %g %g, v = %g %g %g)",
               w_->step, w_->t, b, s.x(0, b), s.x(1, b), s.x(2, b), s.v(0, b), s.v(1, b), s.v(2, b));
  PetscCheck(std::isfinite(w_->piston.z) && std::isfinite(w_->piston.vz), PETSC_COMM_SELF, PETSC_ERR_FP,
             "step %" PetscInt_FMT ": the piston has a non-finite position or velocity", w_->step);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// 1. Free velocities: mobile bodies under gravity (and the piston under its load), driven
// bodies at their prescribed velocity. A ghost's are its owner's: the same arithmetic on the
// state migrate() or distribute() just copied.
void Stepper::freeVelocities() {
  World &w = *w_;
  const Spheres &s = w.s;
  const double dt = w.par.dt;
  vfree_ = s.v;
  wfree_ = s.w;
  for (PetscInt b = 0; b < s.size(); b++) {
    if (s.kind[b] == BodyKind::mobile) vfree_.col(b) += dt * w.par.gravity;
    else vfree_.col(b) = s.v_drive.col(b);
  }
  vzfree_ = w.piston.vz;
  if (w.piston.active) vzfree_ += dt * (w.par.gravity.z() - w.piston.force / w.piston.mass);
}

// 3-4. H, W and q; r starts from last step's world impulse seen in this step's frame.
PetscErrorCode Stepper::assemble() {
  PetscFunctionBeginUser;
  if (dec_) PetscCall(AssembleProblemDecomposed(*w_, *dec_, vfree_, wfree_, vzfree_, &asm_));
  else PetscCall(AssembleProblem(*w_, vfree_, wfree_, vzfree_, &asm_));
  const Contacts &c = w_->c;
  PetscCall(VecDestroy(&r_));
  PetscCall(VecDestroy(&u_));
  PetscCall(MatCreateVecs(FCProblemSparse(asm_.fc), &r_, &u_));
  PetscScalar *ra;
  PetscCall(VecGetArray(r_, &ra));
  for (PetscInt k = 0; k < c.size(); k++) {
    const Vec3 R = c.r_world.col(k);
    ra[3 * k] = std::max(0.0, R.dot(c.n.col(k)));
    ra[3 * k + 1] = R.dot(c.t1.col(k));
    ra[3 * k + 2] = R.dot(c.t2.col(k));
  }
  PetscCall(VecRestoreArray(r_, &ra));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// 5. The frictional-contact problem. The observers see it before and after, outside the timed
// stage (a shadow solver's time is not the step's).
PetscErrorCode Stepper::solve(FCResult *res) {
  PetscFunctionBeginUser;
  PetscCall(solver_->solve(asm_.fc, r_, u_, res));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// 6. Velocities from the impulses (v+ = v_free + M^-1 H^T r), then positions; each contact's
// impulse is kept in world coordinates for the next step's warm start. Decomposed, the changes
// a rank's contacts make to ghosts are summed into their owners (and the piston's over all
// ranks); step() migrates the spheres that left their slab once the step is measured.
PetscErrorCode Stepper::update() {
  World &w = *w_;
  Spheres &s = w.s;
  const Contacts &c = w.c;
  const double dt = w.par.dt;
  const PetscInt n = s.size(), nown = dec_ ? dec_->owned() : n;
  PetscFunctionBeginUser;
  s.v = vfree_;
  s.w = wfree_;
  w.piston.vz = vzfree_;
  Points dv_all, dw_all;
  double dvz = 0;
  if (dec_) dv_all.setZero(3, n), dw_all.setZero(3, n);
  Points &tv = dec_ ? dv_all : s.v, &tw = dec_ ? dw_all : s.w;
  double &tvz = dec_ ? dvz : w.piston.vz;
  const PetscScalar *ra;
  PetscCall(VecGetArrayRead(r_, &ra));
  for (PetscInt k = 0; k < c.size(); k++) {
    const Eigen::Map<const Vec3> r(ra + 3 * k);
    Jac Ji, Jj;
    ContactJacobian(w, k, &Ji, &Jj);
    for (auto [b, J] : {std::pair{c.i[k], &Ji}, std::pair{c.j[k], &Jj}}) {
      if (!BodyHasDofs(w, b)) continue;
      const Vec6 dv = BodyInvMass(w, b).cwiseProduct(J->transpose() * r);
      if (b < n) {
        tv.col(b) += dv.head<3>();
        tw.col(b) += dv.tail<3>();
      } else {
        tvz += dv(2);
      }
    }
    Mat3 F;
    F << c.n.col(k), c.t1.col(k), c.t2.col(k);
    w.c.r_world.col(k) = F * r;
  }
  PetscCall(VecRestoreArrayRead(r_, &ra));
  if (dec_) {
    PetscCall(dec_->addGhostsToOwners(&dv_all));
    PetscCall(dec_->addGhostsToOwners(&dw_all));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &dvz, 1, MPI_DOUBLE, MPI_SUM, dec_->comm()));
    s.v += dv_all;
    s.w += dw_all;
    w.piston.vz += dvz;
  }
  for (PetscInt b = 0; b < nown; b++) {
    if (s.kind[b] != BodyKind::mobile) s.v.col(b) = s.v_drive.col(b);
    s.x.col(b) += dt * s.v.col(b);
    if (w.par.periodic_y) {
      const double L = w.ly();
      s.x(1, b) -= L * std::floor((s.x(1, b) - w.par.y_lo) / L);
    }
  }
  for (Plane &p : w.planes) p.point += dt * p.velocity;
  if (w.piston.active) w.piston.z += dt * w.piston.vz;
  w.t += dt;
  w.step++;
  PetscCall(checkFinite());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// 7. The step's record: forces on the planes and the piston, closed contacts, kinetic energy.
PetscErrorCode Stepper::measure(const FCResult &res, StepRecord *rec) const {
  const World &w = *w_;
  const Spheres &s = w.s;
  const Contacts &c = w.c;
  const PetscInt n = dec_ ? dec_->owned() : s.size();
  PetscFunctionBeginUser;
  rec->step = w.step;
  rec->t = w.t;
  rec->piston_z = w.piston.z;
  rec->piston_vz = w.piston.vz;
  rec->n_contacts = c.size();
  rec->fc_iterations = res.iterations;
  rec->fc_residual = res.residual;
  rec->fc_reason = (int)res.reason;
  rec->plane_force.assign(3 * w.planes.size(), 0.0);
  rec->piston_force = 0;
  rec->n_closed = 0;
  const PetscScalar *ra;
  PetscCall(VecGetArrayRead(r_, &ra));
  for (PetscInt k = 0; k < c.size(); k++) {
    const Vec3 R = c.r_world.col(k);
    const double rn = ra[3 * k];
    if (rn > 0) rec->n_closed++;
    const PetscInt i = c.i[k], ns = s.size();
    if (i >= ns && i < w.pistonId())
      for (int d = 0; d < 3; d++) rec->plane_force[3 * (i - ns) + d] -= R(d) / w.par.dt;
    if (i == w.pistonId()) rec->piston_force += rn / w.par.dt;
  }
  PetscCall(VecRestoreArrayRead(r_, &ra));
  double ke = 0;
  for (PetscInt b = 0; b < n; b++)
    if (s.kind[b] == BodyKind::mobile)
      ke += 0.5 * s.v.col(b).squaredNorm() / s.invm(b) +
            (s.invI(b) > 0 ? 0.5 * s.w.col(b).squaredNorm() / s.invI(b) : 0.0);
  if (dec_) { // sums over the ranks' own contacts and spheres
    const MPI_Comm comm = dec_->comm();
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, rec->plane_force.data(), (PetscMPIInt)rec->plane_force.size(), MPI_DOUBLE,
                               MPI_SUM, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &rec->piston_force, 1, MPI_DOUBLE, MPI_SUM, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &ke, 1, MPI_DOUBLE, MPI_SUM, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &rec->n_closed, 1, MPIU_INT, MPI_SUM, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &rec->n_contacts, 1, MPIU_INT, MPI_SUM, comm));
  }
  if (w.piston.active) ke += 0.5 * w.piston.mass * w.piston.vz * w.piston.vz;
  rec->kinetic = ke;
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {
// Runs one stage inside its log event; *seconds gets its wall time.
template <class F>
PetscErrorCode Stage(PetscLogEvent ev, double *seconds, F &&f) {
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  PetscCall(PetscLogEventBegin(ev, 0, 0, 0, 0));
  PetscCall(f());
  PetscCall(PetscLogEventEnd(ev, 0, 0, 0, 0));
  *seconds = MPI_Wtime() - t0;
  PetscFunctionReturn(PETSC_SUCCESS);
}
} // namespace

// The seven stages of DESIGN.md section 1, each timed and logged; the guard stops a step
// that would move a body past the alert distance before anything is detected.
PetscErrorCode Stepper::step(StepRecord *rec) {
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  FCResult res;
  double seconds_measure;
  PetscCall(GuardStep(*w_));
  freeVelocities();
  PetscCall(Stage(ev_detect, &rec->seconds_detect, [&] { return DetectContacts(w_, &detect_, dec_); }));
  PetscCall(Stage(ev_assemble, &rec->seconds_assemble, [&] { return assemble(); }));
  asm_.fc.name = "step " + std::to_string(w_->step + 1); // the number it will have, as in /timeseries/step and the dump file name
  double t_obs = MPI_Wtime();
  for (StepObserver *o : observers_) PetscCall(o->beforeSolve(w_->step + 1, asm_.fc, r_));
  t_obs = MPI_Wtime() - t_obs;
  PetscCall(Stage(ev_solve, &rec->seconds_solve, [&] { return solve(&res); }));
  const double t_after = MPI_Wtime();
  for (StepObserver *o : observers_) PetscCall(o->afterSolve(w_->step + 1, asm_.fc, r_, u_, res));
  t_obs += MPI_Wtime() - t_after;
  PetscCall(Stage(ev_update, &rec->seconds_update, [&] { return update(); }));
  rec->seconds_total = MPI_Wtime() - t0 - t_obs;
  PetscCall(Stage(ev_measure, &seconds_measure, [&] { return measure(res, rec); }));
  if (dec_) {
    double seconds_migrate = 0;
    PetscCall(Stage(ev_migrate, &seconds_migrate, [&] { return dec_->migrate(w_); }));
    rec->seconds_update += seconds_migrate;
    rec->seconds_total += seconds_migrate;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
