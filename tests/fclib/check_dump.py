#!/usr/bin/python3
"""A simulation step dumped as FCLIB and re-solved by delassus-fc.

Runs cases/verification/fc-dump.yaml (steps 15 and every 10th dumped into the output dir),
then checks with numpy, independently of the C++ code:
- exactly step_10, step_15, step_20 exist, each with as many contacts as /timeseries/n_contacts;
- W = H M^-1 H^T is symmetric positive semi-definite;
- the stored solution's Siconos residual, recomputed, equals /timeseries/fc_residual and is
  below the case's rtol;
- delassus-fc from the stored warm-start guess repeats the simulation's solve exactly (same r,
  same iteration count as /timeseries/fc_iterations);
- delassus-fc from r = 0 converges (recomputed residual <= rtol) to the stored solution: u
  within 1e-5 and r within 1e-4 (relative). u = W r + q is unique here; r need not be in
  general (W is singular: 3 rows per contact outnumber the grains' 6 dofs), so step 15 is
  one where it is well determined (measured 1e-6).
"""
import os
import shutil
import subprocess

import h5py
import numpy as np

from delassus_tools import fc
import harness
from harness import fail

RTOL = 1e-8
STEP = 15


def dump_and_resolve(args):
    shutil.rmtree(args.out, ignore_errors=True)
    env = dict(os.environ, **fc.run.MPI_ENV)
    p = subprocess.run([args.delassus, "-options_file_yaml", args.case, "-output_dir", args.out],
                       capture_output=True, text=True, env=env, timeout=200)
    print(p.stdout[-2000:])
    if p.returncode:
        fail(f"delassus failed:\n{p.stderr[-3000:]}")
    dumped = sorted(f for f in os.listdir(args.out) if f.startswith("step_"))
    if dumped != ["step_10.hdf5", "step_15.hdf5", "step_20.hdf5"]:
        fail(f"dumped files {dumped}, expected steps 10, 15, 20 (-fc_dump_steps 15 -fc_dump_every 10)")
    with h5py.File(os.path.join(args.out, "run.h5"), "r") as f:
        ts = {k: f["timeseries"][k][:] for k in ("step", "n_contacts", "fc_iterations", "fc_residual")}

    for name in dumped:
        n = int(name[5:-5])
        k = int(np.nonzero(ts["step"] == n)[0][0])
        path = os.path.join(args.out, name)
        prob = fc.fclib.read_problem(path)
        if prob.contacts != ts["n_contacts"][k]:
            fail(f"{name}: {prob.contacts} contacts, the timeseries says {ts['n_contacts'][k]}")
        D = prob.dense()
        if np.abs(D - D.T).max() > 1e-12 * np.abs(D).max():
            fail(f"{name}: W is not symmetric")
        ev = np.linalg.eigvalsh((D + D.T) / 2)
        if ev[0] < -1e-12 * ev[-1]:
            fail(f"{name}: W is not positive semi-definite (eigenvalue {ev[0]:.3e}, max {ev[-1]:.3e})")
        r, u = fc.fclib.read_solution(path)
        siconos, _, _, u_re = fc.fclib.residuals(prob, r)
        print(f"{name}: {prob.contacts} contacts, stored residual {siconos:.3e} (timeseries {ts['fc_residual'][k]:.3e})")
        if abs(siconos - ts["fc_residual"][k]) > 1e-6 * siconos or siconos > RTOL:
            fail(f"{name}: stored solution's residual {siconos:.6e}, timeseries {ts['fc_residual'][k]:.6e}, rtol {RTOL}")
        if np.linalg.norm(u - u_re) > 1e-12 * np.linalg.norm(u_re):
            fail(f"{name}: stored u is not W r + q")

    path = os.path.join(args.out, f"step_{STEP}.hdf5")
    prob = fc.fclib.read_problem(path)
    r_stored, u_stored = fc.fclib.read_solution(path)
    k = int(np.nonzero(ts["step"] == STEP)[0][0])
    common = ["-fc_type", "nsgs", "-fc_rtol", str(RTOL), "-fc_residual", "siconos", "-fc_max_it", "20000"]

    sol = os.path.join(args.out, "resolved_guess.hdf5")
    res, out, err, rc = fc.run.run(args.delassus_fc, [path], common + ["-fc_guess", "guess", "-fc_write_solution", sol],
                                   check=False)
    if rc:
        fail(f"delassus-fc from the guess failed:\n{err}")
    r, _ = fc.fclib.read_solution(sol)
    print(f"from the guess: {res[0]['iterations']} iterations (simulation {ts['fc_iterations'][k]}), "
          f"|r - r_stored| / |r_stored| = {np.linalg.norm(r - r_stored) / np.linalg.norm(r_stored):.3e}")
    if res[0]["iterations"] != ts["fc_iterations"][k] or np.linalg.norm(r - r_stored) > 1e-13 * np.linalg.norm(r_stored):
        fail("the re-solve from the stored guess does not repeat the simulation's solve")

    sol = os.path.join(args.out, "resolved_zero.hdf5")
    res, out, err, rc = fc.run.run(args.delassus_fc, [path], common + ["-fc_write_solution", sol], check=False)
    if rc:
        fail(f"delassus-fc from r = 0 failed:\n{err}")
    r, _ = fc.fclib.read_solution(sol)
    siconos, _, _, u = fc.fclib.residuals(prob, r)
    dr = np.linalg.norm(r - r_stored) / np.linalg.norm(r_stored)
    du = np.linalg.norm(u - u_stored) / np.linalg.norm(u_stored)
    print(f"from r = 0: {res[0]['iterations']} iterations, recomputed residual {siconos:.3e}, "
          f"|r - r_stored|/|r_stored| = {dr:.3e}, |u - u_stored|/|u_stored| = {du:.3e}")
    if siconos > RTOL or not res[0]["converged"]:
        fail(f"re-solve from r = 0 did not converge: {siconos:.3e}")
    if du > 1e-5 or dr > 1e-4:
        fail("re-solved solution differs from the stored one")
    print("OK")


class DumpAndResolve(harness.TestCase):
    def test_dump_and_resolve(self):
        dump_and_resolve(self.args)


if __name__ == "__main__":
    harness.main(harness.paths_parser("--delassus", "--delassus-fc", "--case", "--out"))
