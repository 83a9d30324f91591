#!/usr/bin/python3
"""Checkpoints of a run on N ranks (the world gathered by global id, written as one rank writes
it): killed (SIGKILL, -checkpoint_kill_at_step) and restarted on the same N ranks, the run file
equals the uninterrupted one's bit for bit (every dataset but the wall-clock series and the
provenance); restarted on one rank it continues validly (the same state, rounded differently
from there on)."""
import os
import shutil
import subprocess
import sys

import numpy as np

import harness
from harness import check

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "split_bottom"))
from h5compare import compare  # noqa: E402

ap = harness.mpi_parser()
SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
# A gas of 60 grains falling onto the bottom under the piston: contacts across the slab faces
# and the periodic boundary, the piston's low-rank term, migrations.
OPTS = ["-options_file_yaml", os.path.join(SRC, "cases", "verification", "packing.yaml"), "-packing_n", "60",
        "-packing_height", "1.2e-2", "-world_gravity", "0,0,-9.81", "-run_until_rest", "0", "-run_steps", "160",
        "-output_dir", "out", "-checkpoint_dir", "ckpt", "-checkpoint_every", "40", "-output_snapshot_every", "40",
        "-run_progress_seconds", "0", "-fc_type", "apgd"]


def run(where, ranks, *extra, expect_ok=True):
    a = harness.TestCase.args
    os.makedirs(where, exist_ok=True)
    mpi = [a.mpiexec, "-q", "-n", str(ranks)] if ranks > 1 else []
    p = subprocess.run(mpi + [a.delassus, *OPTS, *extra], cwd=where, capture_output=True, text=True, timeout=600)
    if expect_ok and p.returncode != 0:
        harness.fail("delassus failed (%d) in %s:\n%s" % (p.returncode, where, p.stderr + p.stdout))
    return p.returncode, p.stdout


def timeseries(path):
    import h5py
    with h5py.File(path, "r") as f:
        return {k: f["timeseries"][k][:] for k in f["timeseries"] if not k.startswith("seconds_")}


class Restart(harness.TestCase):
    def test_restart(self):
        a = self.args
        n = a.ranks
        shutil.rmtree(a.out, ignore_errors=True)
        run(f"{a.out}/A", n)
        ref = f"{a.out}/A/out/run.h5"
        ts = timeseries(ref)
        check(ts["n_contacts"][-1] > 20, f"reference on {n} ranks: {len(ts['step'])} steps, "
              f"{ts['n_contacts'][-1]} contacts at the end")

        rc, _ = run(f"{a.out}/B", n, "-checkpoint_kill_at_step", "100", expect_ok=False)
        check(rc != 0 and not os.path.exists(f"{a.out}/B/out/run.h5"), f"killed at step 100: exit status {rc}")
        shutil.copytree(f"{a.out}/B", f"{a.out}/C")
        _, out = run(f"{a.out}/B", n, "-checkpoint_restart")
        check("restarted from ckpt at step 80" in out, "restart on %d ranks took the newest slot (step 80)" % n)
        diffs = compare(ref, f"{a.out}/B/out/run.h5")
        check(not diffs, "killed + restarted on %d ranks == uninterrupted%s" % (n, "" if not diffs else ": " + "; ".join(diffs[:5])))

        # The same checkpoint restarted on one rank: the same run, rounded differently.
        run(f"{a.out}/C", 1, "-checkpoint_restart")
        one = timeseries(f"{a.out}/C/out/run.h5")
        check(np.array_equal(one["step"], ts["step"]), "restart on one rank: the same steps")
        later = ts["step"] > 80
        check(np.array_equal(one["step"][~later], ts["step"][~later]) and
              np.array_equal(one["n_contacts"][~later], ts["n_contacts"][~later]), "before the restart: identical")
        # Collisions in the gas make single steps' forces sensitive to rounding: compare the
        # impulses summed over the steps after the restart, the kinetic energy and the piston.
        for name, got, want, tol in [
                ("bottom impulse since the restart", one["plane_force"][later, 0, 2].sum(), ts["plane_force"][later, 0, 2].sum(), 1e-3),
                ("piston impulse since the restart", one["piston_force"][later].sum(), ts["piston_force"][later].sum(), 1e-3),
                ("kinetic energy", one["kinetic_energy"][later], ts["kinetic_energy"][later], 1e-2)]:
            err = np.abs(got - want).max() / np.abs(want).max()
            check(err < tol, "restart on one rank: %s within %.2g (relative) of the %d-rank run's" % (name, err, n))
        dz = np.abs(one["piston_z"][later] - ts["piston_z"][later]).max()
        check(dz < 1e-7, "restart on one rank: piston height within %.2g m" % dz)

if __name__ == "__main__":
    harness.main(ap)
