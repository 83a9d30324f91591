#!/usr/bin/python3
"""Prepares the tiny cell (gas -> compression until at rest) for the other split-bottom tests and
checks the static force balance: at rest the grains push on the bottom and the side walls with
exactly the piston's load, p lx ly (no gravity), to the solver's accuracy."""
import shutil

import harness
from harness import check
from sbtest import PREP, PREP_OPTS, run, timeseries


class Prepare(harness.TestCase):
    def test_prepared_cell_at_rest(self):
        shutil.rmtree(PREP, ignore_errors=True)
        _, out = run(PREP, PREP_OPTS)
        ts = timeseries(f"{PREP}/out/run.h5")
        F = 500 * 0.016 * 0.006
        last = slice(-50, None)
        check((ts["stage"] == 1).all(), "the run stopped in the compression stage (-sb_stop_after prepared)")
        z = ts["piston_z"][last]
        check(abs(z[-1] - z[0]) < 1e-3 * 1e-3, f"piston at rest: moved {abs(z[-1] - z[0]):.3g} m in the last 50 steps")
        check(abs(ts["piston_force"][last].mean() / F - 1) < 0.01,
              f"contact force on the piston {ts['piston_force'][last].mean():.5g} N = its load {F:.5g} N within 1%")
        total = (ts["bottom_force"] + ts["side_force_z"])[last].mean()
        check(abs(total / F - 1) < 0.01, f"bottom + side walls carry {total:.5g} N = F_pist {F:.5g} N within 1%")
        phi = ts["packing_fraction"][-1]
        check(0.55 < phi < 0.66, f"packing fraction after compression {phi:.3f} in (0.55, 0.66)")


if __name__ == "__main__":
    harness.main()
