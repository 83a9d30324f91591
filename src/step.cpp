#include "step.hpp"

#include "detect.hpp"

#include <cmath>

namespace delassus {

PetscLogEvent Stepper::ev_detect = 0, Stepper::ev_assemble = 0, Stepper::ev_solve = 0,
              Stepper::ev_update = 0, Stepper::ev_measure = 0, Stepper::ev_output = 0;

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
  PetscCall(FCSolverCreateFromOptions(PETSC_COMM_SELF, "fc_", &solver_));
  PetscCall(dump_.setFromOptions());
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

PetscErrorCode Stepper::step(StepRecord *rec) {
  PetscFunctionBeginUser;
  World &w = *w_;
  Spheres &s = w.s;
  const double dt = w.par.dt, t0 = MPI_Wtime();
  const PetscInt n = s.size();

  // 1. Free velocities.
  vfree_ = s.v;
  wfree_ = s.w;
  for (PetscInt b = 0; b < n; b++) {
    if (s.kind[b] == BodyKind::mobile) vfree_.col(b) += dt * w.par.gravity;
    else vfree_.col(b) = s.v_drive.col(b);
  }
  double vzfree = w.piston.vz;
  if (w.piston.active) vzfree += dt * (w.par.gravity.z() - w.piston.force / w.piston.mass);

  // 2. Contacts.
  PetscCall(PetscLogEventBegin(ev_detect, 0, 0, 0, 0));
  PetscCall(DetectContacts(&w, &detect_));
  PetscCall(PetscLogEventEnd(ev_detect, 0, 0, 0, 0));
  const double t1 = MPI_Wtime();

  // 3-4. H, W, q.
  PetscCall(PetscLogEventBegin(ev_assemble, 0, 0, 0, 0));
  PetscCall(AssembleProblem(w, vfree_, wfree_, vzfree, &asm_));
  const Contacts &c = w.c;
  const PetscInt nc = c.size();
  PetscCall(VecDestroy(&r_));
  PetscCall(VecDestroy(&u_));
  PetscCall(MatCreateVecs(asm_.fc.W, &r_, &u_));
  { // Warm start: last step's world impulse in this step's frame.
    PetscScalar *ra;
    PetscCall(VecGetArray(r_, &ra));
    for (PetscInt k = 0; k < nc; k++) {
      const Vec3 R = c.r_world.col(k);
      ra[3 * k] = std::max(0.0, R.dot(c.n.col(k)));
      ra[3 * k + 1] = R.dot(c.t1.col(k));
      ra[3 * k + 2] = R.dot(c.t2.col(k));
    }
    PetscCall(VecRestoreArray(r_, &ra));
  }
  PetscCall(PetscLogEventEnd(ev_assemble, 0, 0, 0, 0));
  const double t2 = MPI_Wtime();

  // 5. Frictional-contact problem.
  PetscCall(PetscLogEventBegin(ev_solve, 0, 0, 0, 0));
  FCResult res;
  asm_.fc.name = "step " + std::to_string(w.step);
  PetscCall(dump_.beforeSolve(w.step + 1, r_));
  PetscCall(solver_->solve(asm_.fc, r_, u_, &res));
  PetscCall(dump_.afterSolve(asm_.fc, w.step + 1, r_, u_));
  PetscCall(PetscLogEventEnd(ev_solve, 0, 0, 0, 0));
  const double t3 = MPI_Wtime();

  // 6. Velocities from the impulses, then positions.
  PetscCall(PetscLogEventBegin(ev_update, 0, 0, 0, 0));
  s.v = vfree_;
  s.w = wfree_;
  w.piston.vz = vzfree;
  rec->plane_force.assign(3 * w.planes.size(), 0.0);
  rec->piston_force = 0;
  rec->n_closed = 0;
  {
    const PetscScalar *ra;
    PetscCall(VecGetArrayRead(r_, &ra));
    for (PetscInt k = 0; k < nc; k++) {
      const Eigen::Map<const Vec3> r(ra + 3 * k);
      Jac Ji, Jj;
      ContactJacobian(w, k, &Ji, &Jj);
      for (auto [b, J] : {std::pair{c.i[k], &Ji}, std::pair{c.j[k], &Jj}}) {
        if (!BodyHasDofs(w, b)) continue;
        const Vec6 dv = BodyInvMass(w, b).cwiseProduct(J->transpose() * r);
        if (b < n) {
          s.v.col(b) += dv.head<3>();
          s.w.col(b) += dv.tail<3>();
        } else {
          w.piston.vz += dv(2);
        }
      }
      Mat3 F;
      F << c.n.col(k), c.t1.col(k), c.t2.col(k);
      w.c.r_world.col(k) = F * r;
      if (r(0) > 0) rec->n_closed++;
      const PetscInt i = c.i[k];
      if (i >= n && i < w.pistonId())
        for (int d = 0; d < 3; d++) rec->plane_force[3 * (i - n) + d] -= w.c.r_world(d, k) / dt;
      if (i == w.pistonId()) rec->piston_force += r(0) / dt;
    }
    PetscCall(VecRestoreArrayRead(r_, &ra));
  }
  for (PetscInt b = 0; b < n; b++) {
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
  PetscCall(PetscLogEventEnd(ev_update, 0, 0, 0, 0));
  const double t4 = MPI_Wtime();

  rec->step = w.step;
  rec->t = w.t;
  rec->piston_z = w.piston.z;
  rec->piston_vz = w.piston.vz;
  rec->n_contacts = nc;
  rec->fc_iterations = res.iterations;
  rec->fc_residual = res.residual;
  rec->fc_reason = (int)res.reason;
  rec->seconds_detect = t1 - t0;
  rec->seconds_assemble = t2 - t1;
  rec->seconds_solve = t3 - t2;
  rec->seconds_update = t4 - t3;
  rec->seconds_total = t4 - t0;
  double ke = 0;
  for (PetscInt b = 0; b < n; b++)
    if (s.kind[b] == BodyKind::mobile)
      ke += 0.5 * s.v.col(b).squaredNorm() / s.invm(b) +
            (s.invI(b) > 0 ? 0.5 * s.w.col(b).squaredNorm() / s.invI(b) : 0.0);
  if (w.piston.active) ke += 0.5 * w.piston.mass * w.piston.vz * w.piston.vz;
  rec->kinetic = ke;
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
