#!/usr/bin/python3
"""nsgs across ranks on dense shear steps: the tiny split-bottom cell (tests/split_bottom,
~190 grains, the light piston on every rank) sheared for 10 steps from its prepared checkpoint,
on one rank and on N (-fc_max_it 20000: single steps need up to ~2400 sweeps). Every N-rank
step converges to the case's tolerance (rtol 1e-5); over the first 3 steps the contacts, the
force on the piston and the piston's height agree with the one-rank run's to that tolerance (1e-4 relative, 1e-7 m; on
one rank a reversed contact order moves them by ~3e-5 and ~3e-8 m); the median sweeps per step
stay within 1.5x the one-rank median. The median, because after the first step each rank count
follows its own trajectory (other rounding) and single hard steps (~2000 sweeps) fall on
different steps: the sum over 3 steps moved from 0.72x to 2.5x on 3 ranks when the fixture's
rounding changed (fcd611f). Measured (fixture of fcd611f): medians one rank 186 sweeps, two
colours per slab (Gauss-Seidel across ranks) 250 on 2 ranks (1.34x), 237 on 3 (1.27x); the
one-colour hybrid (-assemble_colours 1, Jacobi across ranks) 321 (1.72x) and 369 (1.98x),
outside the bound; sums 3412, 4059, 6131, 5439, 8192."""
import os
import shutil
import subprocess
import sys

import numpy as np

import harness
from harness import check

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "split_bottom"))
from sbtest import PREP_OPTS, TINY, run, timeseries  # noqa: E402

ap = harness.mpi_parser()
STEPS = 10
SAME = 3  # steps over which the N-rank run must follow the one-rank run to the tolerance
OPTS = ["-options_file_yaml", TINY, "-sb_stop_after", "preshear",
        "-sb_preshear_lambda", "0.067", "-fc_type", "nsgs", "-fc_max_it", "20000", "-output_dir", "out"]  # 10 steps of lambda 0.0067


def shear(where, ranks, prep):
    a = harness.TestCase.args
    shutil.rmtree(where, ignore_errors=True)
    os.makedirs(where)
    mpi = [a.mpiexec, "-q", "-n", str(ranks)] if ranks > 1 else []
    p = subprocess.run(mpi + [a.delassus, *OPTS, "-checkpoint_restart", f"{prep}/ckpt"], cwd=where, capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        harness.fail("delassus failed (%d) in %s:\n%s" % (p.returncode, where, p.stderr + p.stdout))
    ts = timeseries(f"{where}/out/run.h5")
    sh = ts["stage"] >= 3
    check(sh.sum() == STEPS, f"{ranks} rank(s): {sh.sum()} shear steps")
    return {k: v[sh] for k, v in ts.items()}


class NSGSAcrossRanks(harness.TestCase):
    def test_nsgs(self):
        a = self.args
        # The tiny cell prepared here, as split_bottom.prepare does (the same state, ~3 s): a
        # fixture of that system test would put it into `ctest -L mpi`.
        prep = f"{a.out}/prep"
        shutil.rmtree(prep, ignore_errors=True)
        run(prep, PREP_OPTS)
        one = shear(f"{a.out}/one", 1, prep)
        many = shear(f"{a.out}/many", a.ranks, prep)
        n = a.ranks
        check(np.all(many["fc_reason"] <= 3) and np.all(one["fc_reason"] <= 3),
              f"every step converged on 1 and {n} ranks (reasons {one['fc_reason']}, {many['fc_reason']})")
        m1, mn = np.median(one["fc_iterations"]), np.median(many["fc_iterations"])
        check(mn <= 1.5 * m1, f"median sweeps per step over {STEPS} steps: {m1:g} on one rank, {mn:g} on {n} (<= 1.5x;"
              f" sums {int(one['fc_iterations'].sum())}, {int(many['fc_iterations'].sum())})")
        k = SAME  # the rank counts' trajectories part by their rounding; compare the first steps
        check(np.array_equal(many["n_contacts"][:k], one["n_contacts"][:k]),
              f"the same contacts on {n} ranks over the first {k} steps: {many['n_contacts'][:k]}")
        err = np.abs(many["piston_force"][:k] - one["piston_force"][:k]).max() / np.abs(one["piston_force"][:k]).max()
        check(err < 1e-4, f"force on the piston on {n} ranks within {err:.2g} (relative) of the one-rank run's (< 1e-4)")
        dz = np.abs(many["piston_z"][:k] - one["piston_z"][:k]).max()
        check(dz < 1e-7, f"piston height on {n} ranks within {dz:.2g} m of the one-rank run's (< 1e-7 m)")


if __name__ == "__main__":
    harness.main(ap)
