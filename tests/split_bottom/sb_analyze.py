#!/usr/bin/python3
"""tools/sb-analyze on a real run: the sheared tiny cell of sb_shear (fixture sb_sheared), not a
synthetic file. Its numbers against the run file read independently here: the cell's dimensions
and load from /fields' attributes, every window used with its lambda range, the packing fraction
of the coarse mass field against the simulator's own (/timeseries/packing_fraction, a geometric
count) and its total against the grains', sigma_zz against the piston pressure, W_top within the
cell, the cost (steps, seconds, sweeps) summed from the per-step records, and the commit and
solver of the runs that made it in the report."""
import json
import math
import os
import re
import shutil
import subprocess

import h5py
import numpy as np

import harness
from harness import check
from sbtest import BIN, SRC, WORK


class AnalyzeShearedCell(harness.TestCase):
    def test_analyze_real_run(self):
        run = os.path.join(WORK, "shear", "out", "run.h5")
        out = os.path.join(WORK, "analysis")
        shutil.rmtree(out, ignore_errors=True)
        p = subprocess.run([os.path.join(SRC, "tools", "sb-analyze"), run, "-o", out, "--figures", "none"],
                           capture_output=True, text=True, timeout=240)
        print(p.stdout[-2000:], p.stderr[-2000:])
        self.assertEqual(p.returncode, 0, "sb-analyze on the sheared tiny cell")
        with open(os.path.join(out, "results.json")) as f:
            r = json.load(f)["runs"][0]
        with h5py.File(run, "r") as f:
            a = dict(f["fields"].attrs)
            windows = sorted(k for k in f["fields"] if k.startswith("window_"))
            w = [dict(f["fields"][k].attrs) for k in windows]
            ts = f["timeseries"]
            shear = ts["stage"][:] >= 3
            phi = float(ts["packing_fraction"][:][shear].mean())
            sec, sweeps, reason = ts["seconds_total"][:], ts["fc_iterations"][:], ts["fc_reason"][:]
            lam_end = float(ts["lambda"][:][shear].max())
        par, R = r["parameters"], a["r_max"]
        check(math.isclose(par["lx"], a["lx"] / R) and math.isclose(par["ly"], a["ly"] / R),
              f"cell {par['lx']} x {par['ly']} R_max = /fields lx, ly over r_max")
        check(math.isclose(par["H"], np.mean([x["H"] for x in w]) / R), f"H {par['H']:.4f} R_max from the windows")
        check(par["pressure_Pa"] == a["pressure"] and par["v_shear_m_per_s"] == a["v_shear"], "pressure and v_shear")
        check(r["windows_used"] == windows and r["lambda_range"] == [w[0]["lambda_begin"], w[-1]["lambda_end"]],
              f"windows {r['windows_used']} over lambda {r['lambda_range']}")
        # The mass field against the grains, counted here from the last snapshot: conserved
        # (every centre on the grid), exact to round-off; the bulk rows' packing fraction
        # against the simulator's within 3 counting errors (~190 grains: the tiny cell's rows
        # differ by their layering, 0.33-0.75, so a few central cells say nothing).
        with h5py.File(run, "r") as f:
            snap = max(f["snapshots"].values(), key=lambda g: g.attrs["t"])
            mobile = snap["kind"][...] == 0
            grains = float(np.sum(a["density"] * 4 / 3 * np.pi * snap["radius"][...][mobile] ** 3))
        mf = r["mass_field"]
        check(abs(mf["field_kg"] / grains - 1) < 1e-9,
              f"mass field summed {mf['field_kg']:.10g} kg = the {mobile.sum()} grains' {grains:.10g} kg")
        check(abs(mf["ratio"] - 1) < 1e-9 and mf["n_grains"] == mobile.sum(), f"results.json: ratio {mf['ratio']:.12f}")
        b = mf["bulk"]
        check(b["n_grains"] > 100 and abs(b["packing_fraction"] - phi) < 3 * b["count_err"],
              f"packing fraction of the mass field in rows {b['z_range']} R_max {b['packing_fraction']:.4f} "
              f"vs the simulator's {phi:.4f} within 3 x {b['count_err']:.4f} ({b['n_grains']:.0f} grains)")
        # The central columns of the tiny cell hold a few grains per row: the band is 3 standard
        # errors of the rows' own scatter (rows taken as independent), at least 10%. Realizations
        # of this cell read 441-586 Pa. The stress normalisation itself is checked tightly by
        # split_bottom.shear (volume mean against the bottom and piston forces).
        sz = r["sigma_zz"]
        s, n = sz["mean"], sz["fit"]["n"]
        tol = max(0.1, 3 * sz["rel_std"] / math.sqrt(n))
        check(abs(s / a["pressure"] - 1) < tol, f"sigma_zz in the central columns {s:.1f} Pa vs the piston's "
              f"{a['pressure']} Pa within {100 * tol:.0f}% (rows' scatter {100 * sz['rel_std']:.0f}%, {n} rows)")
        # The cost: the steps of each stage and their recorded seconds, summed here.
        c = r["cost"]
        check(c["shear_steps"] == shear.sum() and c["prepare_steps"] == (~shear).sum(),
              f"cost: {c['prepare_steps']} preparation + {c['shear_steps']} shear steps")
        check(math.isclose(c["shear_seconds"], sec[shear].sum()) and math.isclose(c["prepare_seconds"], sec[~shear].sum())
              and math.isclose(c["seconds_per_lambda"], sec[shear].sum() / lam_end),
              f"cost: {c['shear_seconds']:.3g} s of shear = the steps' seconds, {c['seconds_per_lambda']:.3g} s per unit lambda")
        check(math.isclose(c["sweeps_per_step_mean"], sweeps[shear].mean()) and c["sweeps_per_step_max"] == sweeps[shear].max()
              and c["shear_steps_unconverged"] == (reason[shear] > 3).sum(),
              f"cost: {c['sweeps_per_step_mean']:.4g} sweeps per shear step (max {c['sweeps_per_step_max']}), "
              f"{c['shear_steps_unconverged']} unconverged")
        check("Cost (wall seconds" in open(os.path.join(out, "report.md")).read(), "report.md states the cost")
        wt = r["top"]["W_top"]
        check(0 < wt < par["lx"] / 2, f"W_top {wt:.3f} R_max inside the half cell")
        with open(os.path.join(out, "report.md")) as f:
            report = f.read()
        check(run in report, "report.md names the run file")
        with open(os.path.join(BIN, "generated", "app", "build_info.hpp")) as f:
            commit = re.search(r'DELASSUS_GIT_COMMIT "(.*)"', f.read()).group(1)
        made = [l for l in report.splitlines() if l.startswith("- run_")]
        check(len(made) == 2 and all(f"commit `{commit}`" in l and "nsgs rtol 1e-05" in l for l in made),
              f"report.md: made by two runs (preparation, shear) at commit {commit} with nsgs: {made}")
        check(f"commit {commit}, solver nsgs" in p.stdout, "sb-analyze prints the commit and solver")


if __name__ == "__main__":
    harness.main()
