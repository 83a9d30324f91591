#!/usr/bin/python3
"""nsgs across ranks on a dense shear step: the tiny split-bottom cell (tests/split_bottom,
~190 grains, the light piston on every rank) sheared for 3 steps from its prepared checkpoint,
on one rank and on N (-fc_max_it 20000: the third step needs 2141 sweeps on one rank). Every
N-rank step converges to the case's tolerance (rtol 1e-5); the contacts, the force on the
piston and the piston's height agree with the one-rank run's to that tolerance (1e-4 relative,
1e-7 m; on one rank a reversed contact order moves them by ~3e-5 and ~3e-8 m); the sweeps
over the 3 steps stay within 1.5x the one-rank count. Measured (fixture prepared with Anderson
nsgs): one rank 432 + 295 + 2141 = 2868 sweeps; with the two colours per slab (each slab's
halves swept one after the other, an exchange between: Gauss–Seidel across ranks) 2 ranks
429 + 339 + 491 (0.44x), 3 ranks 601 + 950 + 518 (0.72x); the one-colour hybrid
(-assemble_colours 1, Jacobi across ranks) took 703 + 329 + 4854 (2.05x) and 713 + 731 + 5630
(2.47x), outside the bound."""
import os
import shutil
import subprocess
import sys

import numpy as np

import harness
from harness import check

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "split_bottom"))
from sbtest import PREP, TINY, timeseries  # noqa: E402

ap = harness.mpi_parser()
STEPS = 3
OPTS = ["-options_file_yaml", TINY, "-checkpoint_restart", f"{PREP}/ckpt", "-sb_stop_after", "preshear",
        "-sb_preshear_lambda", "0.02", "-fc_type", "nsgs", "-fc_max_it", "20000", "-output_dir", "out"]  # 3 steps of lambda 0.0067


def shear(where, ranks):
    a = harness.TestCase.args
    shutil.rmtree(where, ignore_errors=True)
    os.makedirs(where)
    mpi = [a.mpiexec, "-q", "-n", str(ranks)] if ranks > 1 else []
    p = subprocess.run(mpi + [a.delassus, *OPTS], cwd=where, capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        harness.fail("delassus failed (%d) in %s:\n%s" % (p.returncode, where, p.stderr + p.stdout))
    ts = timeseries(f"{where}/out/run.h5")
    sh = ts["stage"] >= 3
    check(sh.sum() == STEPS, f"{ranks} rank(s): {sh.sum()} shear steps")
    return {k: v[sh] for k, v in ts.items()}


class NSGSAcrossRanks(harness.TestCase):
    def test_nsgs(self):
        a = self.args
        one = shear(f"{a.out}/one", 1)
        many = shear(f"{a.out}/many", a.ranks)
        n = a.ranks
        check(np.all(many["fc_reason"] <= 3) and np.all(one["fc_reason"] <= 3),
              f"every step converged on 1 and {n} ranks (reasons {one['fc_reason']}, {many['fc_reason']})")
        s1, sn = int(one["fc_iterations"].sum()), int(many["fc_iterations"].sum())
        check(sn <= 1.5 * s1, f"sweeps over {STEPS} steps: {s1} on one rank, {sn} on {n} (<= 1.5x)")
        check(np.array_equal(many["n_contacts"], one["n_contacts"]), f"the same contacts on {n} ranks: {many['n_contacts']}")
        err = np.abs(many["piston_force"] - one["piston_force"]).max() / np.abs(one["piston_force"]).max()
        check(err < 1e-4, f"force on the piston on {n} ranks within {err:.2g} (relative) of the one-rank run's (< 1e-4)")
        dz = np.abs(many["piston_z"] - one["piston_z"]).max()
        check(dz < 1e-7, f"piston height on {n} ranks within {dz:.2g} m of the one-rank run's (< 1e-7 m)")


if __name__ == "__main__":
    harness.main(ap)
