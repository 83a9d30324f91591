#!/usr/bin/python3
"""Shadow solvers (-fc_shadow_types): a continuation of the prepared tiny cell with shadows
nsgs, newton_ac and apgd is bit for bit the run without them (every dataset and attribute but
the wall-clock series, /options and /timeseries/shadow), and the shadow records exist: one
entry per step of iterations, residual, reason and seconds. The nsgs shadow, the same method
as the primary from the same warm start with the same tolerances, repeats the primary's
iterations and residual exactly; the others report finite residuals within their tolerance
wherever they report convergence."""
import csv
import os
import subprocess
import sys

import h5py
import numpy as np

from h5compare import compare
import harness
from harness import check
from sbtest import PREP, SRC, TINY, WORK, run, timeseries

SHADOWS = ["nsgs", "newton_ac", "apgd"]
CONVERGED = (1, 2, 3)  # FCReason converged_rtol, converged_atol, converged_trivial (solvers/fc.hpp)


class Shadow(harness.TestCase):
    def test_shadow(self):
        root = os.path.join(WORK, "shadow")
        s_prep = int(timeseries(f"{PREP}/out/run.h5")["step"][-1])  # -run_steps counts from step 0
        opts = ["-options_file_yaml", TINY, "-checkpoint_restart", f"{PREP}/ckpt", "-run_steps", str(s_prep + 25),
                "-sb_stop_after", "preshear", "-output_dir", "out", "-output_snapshot_every", "10"]
        run(f"{root}/plain", opts)
        # Newton takes ~35 ms a step here and does not converge within 30 on these steps: 5 keep
        # the test short (the records are what is tested, not Newton).
        run(f"{root}/shadow", opts + ["-fc_shadow_types", ",".join(SHADOWS), "-fc_shadow_apgd_max_it", "300",
                                      "-fc_shadow_newton_ac_max_it", "5"])
        a, b = f"{root}/plain/out/run.h5", f"{root}/shadow/out/run.h5"

        diffs = compare(a, b)
        primary = [d for d in diffs if not d.startswith(("options", "timeseries/shadow"))]
        check(not primary, "primary trajectory identical with and without shadows"
              + ("" if not primary else ": " + "; ".join(primary[:5])))
        with h5py.File(a, "r") as f:
            check(len(f["snapshots"]) >= 2, f"{len(f['snapshots'])} snapshots compared")

        # The file holds the prepared cell's steps too (restart): the shadows ran in the last 25.
        ts = timeseries(b)
        n, new = len(ts["step"]), slice(-25, None)
        check(n == s_prep + 25, f"{n} steps: {s_prep} restored + 25 new")
        ts = {k: v[new] for k, v in ts.items()}
        check(ts["n_contacts"].min() > 100, f"25 new steps of {n}, {ts['n_contacts'].min()}+ contacts each")
        with h5py.File(b, "r") as f:
            for s in SHADOWS:
                g = f"timeseries/shadow/{s}"
                have = {k: np.asarray(f[g][k][...]) for k in ("iterations", "residual", "reason", "seconds")} if g in f else {}
                check(len(have) == 4 and all(len(v) == n for v in have.values()),
                      f"{s}: iterations, residual, reason, seconds with {n} entries")
                if len(have) < 4:
                    continue
                check(all(np.all(np.isnan(v[:-25])) for v in have.values()), f"{s}: NaN for the {n - 25} restored steps")
                it, res, reason, sec = (have[k][new] for k in ("iterations", "residual", "reason", "seconds"))
                check(np.all(np.isfinite(res)) and np.all(res >= 0) and np.all(sec > 0) and np.all(it >= 1),
                      f"{s}: finite residuals ({res.max():.2e} max), positive seconds, >= 1 iteration")
                conv = np.isin(reason, CONVERGED)
                check(np.all(res[conv] <= 1e-5), f"{s}: {conv.sum()}/25 converged, each within rtol 1e-5")
                if s == "nsgs":
                    check(np.array_equal(it, ts["fc_iterations"]) and np.array_equal(res, ts["fc_residual"]),
                          "nsgs shadow == primary nsgs: same iterations and residual every step")
            check(np.all(f["timeseries/shadow/newton_ac/iterations"][-25:] <= 5), "newton_ac: its own -fc_shadow_newton_ac_max_it 5")
            ts_b_apgd = f["timeseries/shadow/apgd/iterations"][-25:]

        # fc-compare reads the run file: one row per solver x step, the records as written.
        out = f"{root}/cmp"
        p = subprocess.run([sys.executable, os.path.join(SRC, "tools", "fc-compare"), "--run", b, "--out", out],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        check(p.returncode == 0, "fc-compare --run: exit 0" + ("" if p.returncode == 0 else ": " + p.stdout[-500:]))
        if p.returncode == 0:
            with open(out + ".csv") as fh:
                rows = list(csv.DictReader(fh))
            by = {}
            for r in rows:
                by.setdefault(r["solver"], []).append(r)
            check(sorted(by) == sorted(["nsgs (primary)"] + SHADOWS) and all(len(v) == 25 for v in by.values()),
                  f"fc-compare: 25 steps of {sorted(by)}")
            check([int(r["iterations"]) for r in by.get("apgd", [])] == ts_b_apgd.astype(int).tolist(),
                  "fc-compare: apgd's iterations as recorded")
            with open(out + ".md") as fh:
                check("| nsgs (primary) |" in fh.read(), "fc-compare: the summary table")

        # fc-history --run: the same records against the step (plot and CSV).
        p = subprocess.run([sys.executable, os.path.join(SRC, "tools", "fc-history"), "--run", b, "--out",
                            f"{root}/hist.png", "--csv", f"{root}/hist.csv"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        check(p.returncode == 0 and os.path.getsize(f"{root}/hist.png") > 0,
              "fc-history --run: exit 0 and a plot" + ("" if p.returncode == 0 else ": " + p.stdout[-500:]))
        if p.returncode == 0:
            with open(f"{root}/hist.csv") as fh:
                rows = [r for r in csv.DictReader(fh) if r["solver"] == "apgd"]
            check([int(r["iterations"]) for r in rows] == ts_b_apgd.astype(int).tolist(),
                  "fc-history --run: apgd's iterations per step as recorded")


if __name__ == "__main__":
    harness.main()
