#!/usr/bin/python3
"""tools/sb-analyze on synthetic split-bottom files with known fields (sb_synthetic.py): the
recovered numbers against the true ones, and the error cases.

  /usr/bin/python3 tests/analysis/test_sb_analyze.py [Recovery|Series|Transient|Errors]
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

import harness
import sb_synthetic

HERE = os.path.dirname(os.path.abspath(__file__))

SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.normpath(os.path.join(HERE, "..", "..")))
TOOL = os.path.join(SRC, "tools", "sb-analyze")


def analyze(*args, expect=0):
    p = subprocess.run(["/usr/bin/python3", TOOL, *args], capture_output=True, text=True)
    if p.returncode != expect:
        raise AssertionError(f"sb-analyze {' '.join(args)} returned {p.returncode}, expected "
                             f"{expect}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}")
    return p


def summary(title, rows):
    """Prints recovered against true numbers (visible with ctest -V)."""
    print(f"\n{title}", file=sys.stderr)
    for name, got, true in rows:
        print(f"  {name:42s} recovered {got:12.6g}   true {true:12.6g}", file=sys.stderr)


def results(outdir):
    with open(os.path.join(outdir, "results.json")) as f:
        return json.load(f)


class Recovery(unittest.TestCase):
    """One run without gravity (8 windows) and one with gravity (4 windows), equal H."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        cls.t0 = sb_synthetic.write_run(os.path.join(d, "nog.h5"), W_top=6.0, xc=40.3, seed=11)
        cls.t1 = sb_synthetic.write_run(os.path.join(d, "grav.h5"), W_top=5.0, xc=39.8,
                                        gravity=True, n_windows=4, alpha_deg=-8.0,
                                        ratio_vu=0.85, ratio_yu=0.97, seed=12)
        # figures for one run only (they take most of the time), numbers for both
        cls.out = os.path.join(d, "out")
        cls.files = {"nog": os.path.join(d, "nog.h5")}
        analyze(os.path.join(d, "nog.h5"), "-o", cls.out)
        cls.fig_res = results(cls.out)
        analyze(os.path.join(d, "nog.h5"), os.path.join(d, "grav.h5"), "-o",
                os.path.join(d, "out2"), "--figures", "none")
        cls.res = results(os.path.join(d, "out2"))
        cls.r0, cls.r1 = cls.res["runs"]
        for r, t, n in ((cls.r0, cls.t0, "no gravity"), (cls.r1, cls.t1, "gravity")):
            st = r["stress"]
            summary(f"Recovery, {n}:", [
                ("W_top [R_max]", r["top"]["W_top"], t["W_top"]),
                ("W_top, second moment [R_max]", r["top"]["W_top_moment"], t["W_top"]),
                ("mean x_c - Lx/2 [R_max]", r["xc"]["mean_dev"], t["xc"] - 40.0),
                ("quarter-circle rms", r["top"]["qc_rms"], 0.0),
                ("max orthogonal velocity, merged", r["orthogonal"]["merged"]["max"],
                 abs(t["ortho_amps"].mean())),
                ("d sigma_zz/dz [Pa/m]", r["sigma_zz"]["slope_Pa_per_m"],
                 t["sigma_zz_slope_Pa_per_m"]),
                ("sigma_zz(H) [Pa]", r["sigma_zz"]["at_H"], t["sigma_zz_at_H"]),
                ("sigma_v'v'/sigma_u'u' (median)", st["ratio_vu"]["median"], t["ratio_vu"]),
                ("sigma_yy/sigma_u'u' (median)", st["ratio_yu"]["median"], t["ratio_yu"]),
                ("alpha [deg] (median)", st["alpha_deg"]["median"], t["alpha_deg"])])
        summary("Recovery, gravity ratio:",
                [("W_top(no g)/W_top(g)", cls.res["series"]["gravity_ratio"]["pairs"][0]["ratio"],
                  1.2)])

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_top_width_and_centre(self):
        for r, t in ((self.r0, self.t0), (self.r1, self.t1)):
            top = r["top"]
            # the top row's centre is at z/H = 25.5/25.6, where the circle is 1 - 8e-6
            self.assertAlmostEqual(top["z_top"], 25.5)
            self.assertLess(abs(top["W_top"] / t["W_top"] - 1), 0.01, top)
            self.assertLess(top["W_top_err"], 0.01 * t["W_top"])
            self.assertLess(abs(top["W_top_moment"] / t["W_top"] - 1), 0.03, top)
            self.assertLess(abs(top["W_top_circle_fit"] / t["W_top"] - 1), 0.005, top)
            self.assertEqual(top["n_heights"], 26)                 # every occupied height
            self.assertLess(abs(r["xc"]["mean_dev"] - (t["xc"] - 40.0)), 0.02)
            self.assertLess(abs(r["xc"]["max_abs_dev_from_lx_half"] - abs(t["xc"] - 40.0)), 0.05)
            for h in r["heights"]:
                self.assertLess(abs(h["xc"] - t["xc"]), 0.05, h)

    def test_widths_per_height(self):
        for h in self.r0["heights"]:
            W = sb_synthetic.width_profile(h["z"], 25.6, 6.0)
            self.assertLess(abs(h["W"] / W - 1), 0.02, h)
            self.assertLess(abs(h["W_moment"] / W - 1), 0.06, h)

    def test_quarter_circle(self):
        for r in (self.r0, self.r1):
            self.assertLess(r["top"]["qc_rms"], 0.006)
            self.assertLess(r["top"]["qc_rms_moment"], 0.03)

    def test_deviation_is_the_noise(self):
        # merged noise: 0.003 / sqrt(windows); the fit removes 2 of 80 degrees of freedom
        for r, n in ((self.r0, 8), (self.r1, 4)):
            sigma = 0.003 / math.sqrt(n) * math.sqrt(1 - 2 / 80)
            self.assertLess(abs(r["deviation"]["top_layer_rms"] / sigma - 1), 0.25)
            self.assertLess(r["deviation"]["max_abs_over_v_shear"], 5.5 * sigma)
            self.assertGreater(r["deviation"]["max_abs_over_v_shear"], 2.5 * sigma)

    def test_orthogonal_velocities(self):
        for r, t in ((self.r0, self.t0), (self.r1, self.t1)):
            a = np.abs(t["ortho_amps"])
            got = [w["ortho_max"] for w in r["windows"]]
            np.testing.assert_allclose(got, a, rtol=1e-9)
            amps = t["ortho_amps"]
            self.assertAlmostEqual(r["orthogonal"]["merged"]["max"], abs(amps.mean()), delta=1e-12)
            self.assertAlmostEqual(r["orthogonal"]["merged"]["x_at_max"], 39.5)
            self.assertAlmostEqual(r["orthogonal"]["merged"]["z_at_max"], 12.5)
            groups = r["orthogonal"]["fall"]["groups"]
            self.assertEqual([g["group"] for g in groups], [2 ** k for k in range(len(groups))])
            for g in groups:
                m = g["group"]
                want = np.mean([abs(amps[i * m:(i + 1) * m].mean()) for i in range(len(amps) // m)])
                self.assertAlmostEqual(g["max_mean"], want, delta=1e-12)
                self.assertAlmostEqual(g["dlambda"], 20.0 * m)

    def test_sigma_zz_constant_without_gravity(self):
        s = self.r0["sigma_zz"]
        self.assertLess(abs(s["mean"] / 500.0 - 1), 1e-3)
        self.assertLess(abs(s["rel_change_over_H"]), 3e-3)
        self.assertLess(abs(s["slope_Pa_per_m"]), 4 * s["slope_err_Pa_per_m"] + 1.0)
        self.assertLess(abs(s["at_H"] - 500.0), 1.0)
        self.assertLess(abs(s["rho_bulk_mass_field"] / 1440.0 - 1), 1e-9)

    def test_sigma_zz_linear_with_gravity(self):
        s = self.r1["sigma_zz"]
        rho = 0.6 * 2400.0
        self.assertLess(abs(s["slope_Pa_per_m"] / (-rho * 9.81) - 1), 0.01, s)
        self.assertLess(abs(s["rho_bulk_from_slope"] / rho - 1), 0.01)
        self.assertLess(abs(s["packing_fraction_from_slope"] - 0.6), 0.006)
        self.assertLess(abs(s["at_H"] - 25.0), 2.0)

    def test_inertial_number(self):
        """I = gamma_dot d / sqrt(P / rho_s) from the truth's W(z) and sigma_zz(z) at the heights the
        analysis reports (d = 1.8 R_max, radii 0.8-1 R_max)."""
        for r, t in ((self.r0, self.t0), (self.r1, self.t1)):
            inert = r["inertial"]
            self.assertGreater(inert["heights"], 10)
            self.assertAlmostEqual(inert["d_mean_m"], 1.8 * sb_synthetic.R, places=12)
            for z, I in ((inert["z_mid"], inert["I_mid"]), (inert["z_top"], inert["I_top"])):
                W = sb_synthetic.width_profile(z, t["H"], t["W_top"]) * sb_synthetic.R
                P = t["pressure"] - t["sigma_zz_slope_Pa_per_m"] * (t["H"] - z) * sb_synthetic.R
                want = sb_synthetic.VS * math.sqrt(2 / math.pi) / W * 1.8 * sb_synthetic.R / math.sqrt(P / 2400.0)
                self.assertLess(abs(I / want - 1), 0.03, (z, I, want))
            self.assertLessEqual(inert["I_min"], min(inert["I_mid"], inert["I_top"]))
            self.assertGreaterEqual(inert["I_max"], max(inert["I_mid"], inert["I_top"]))
            self.assertLess(abs(inert["z_mid"] - 0.5 * t["H"]), 1.0)
        # with gravity the top is at the piston's 25 Pa, without at 500: I there differs by ~sqrt(20)
        self.assertGreater(self.r1["inertial"]["I_top"] / self.r0["inertial"]["I_top"], 4.0)

    def test_stress_ratio_and_angle(self):
        for r, t in ((self.r0, self.t0), (self.r1, self.t1)):
            st = r["stress"]
            self.assertGreater(st["n_cells"], 100)
            # sigma_v'v'/sigma_u'u' needs only the stress, so it is exact; alpha needs grad v_y
            # from the noisy velocity field
            self.assertAlmostEqual(st["ratio_vu"]["median"], t["ratio_vu"], delta=1e-6)
            self.assertAlmostEqual(st["ratio_yu"]["median"], t["ratio_yu"], delta=1e-6)
            self.assertAlmostEqual(st["shear_ratio"]["median"], 0.35, delta=1e-6)
            self.assertAlmostEqual(st["remaining_uv"]["median"], 0.0, delta=1e-9)
            self.assertAlmostEqual(st["alpha_deg"]["median"], t["alpha_deg"], delta=0.5)
            self.assertAlmostEqual(st["alpha_deg"]["mass_mean"], t["alpha_deg"], delta=1.0)
            big = [b for b in st["vs_gamma"] if b["gamma"] >= 4]
            self.assertTrue(big)
            for b in big:
                self.assertAlmostEqual(b["alpha_deg"], t["alpha_deg"], delta=1.5, msg=b)

    def test_gravity_ratio(self):
        gr = self.res["series"]["gravity_ratio"]
        self.assertEqual(len(gr["pairs"]), 1)
        self.assertAlmostEqual(gr["pairs"][0]["ratio"], 1.2, delta=0.015)

    def test_report_and_figures(self):
        with open(os.path.join(self.out, "report.md")) as f:
            md = f.read()
        self.assertIn("units of the largest grain radius R_max", md)
        figs = self.fig_res["figures"]
        self.assertEqual(self.fig_res["runs"], [self.r0])       # the same numbers either way
        names = list(figs["runs"]["nog"].values())
        self.assertEqual(len(figs["runs"]["nog"]), 9)
        for n in names:
            p = os.path.join(self.out, "figures", n)
            self.assertGreater(os.path.getsize(p), 10000, p)
            self.assertIn(f"(figures/{n})", md)
        self.assertIn(f"{self.r0['top']['W_top']:.4g}", md)

    def test_fields_xdmf(self):
        """One grid per window; every HDF reference names a dataset of the run with the shape given."""
        import xml.etree.ElementTree as ET
        import h5py
        root = ET.parse(os.path.join(self.out, "nog_fields.xdmf")).getroot()
        grids = root.findall("./Domain/Grid/Grid")
        with h5py.File(self.files["nog"], "r") as f:
            wins = [k for k in f["fields"] if k.startswith("window_")]
            self.assertEqual(len(grids), len(wins))
            nz, nx = len(f["fields/z"]), len(f["fields/x"])
            for g in grids:
                self.assertEqual(g.find("Topology").get("Dimensions"), f"{nz + 1} {nx + 1}")
                for item in g.findall("./Attribute/DataItem"):
                    path, ds = item.text.split(":")
                    self.assertEqual(os.path.normpath(os.path.join(self.out, path)), os.path.normpath(self.files["nog"]))
                    self.assertEqual(" ".join(map(str, f[ds].shape)), item.get("Dimensions"))


class Series(unittest.TestCase):
    """W_top = c H^(2/3) across heights; with gravity W_top / 1.2 at two of them."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        c = 6.0 / 25.6 ** (2 / 3)
        files = []
        for i, H in enumerate((12.0, 18.0, 25.6, 36.0)):
            files.append(os.path.join(d, f"nog_H{H:g}.h5"))
            sb_synthetic.write_run(files[-1], H=H, W_top=c * H ** (2 / 3), n_windows=2, seed=20 + i)
        for i, H in enumerate((18.0, 36.0)):
            files.append(os.path.join(d, f"grav_H{H:g}.h5"))
            sb_synthetic.write_run(files[-1], H=H, W_top=c * H ** (2 / 3) / 1.2, gravity=True,
                                   n_windows=2, seed=30 + i)
        cls.out = os.path.join(d, "out")
        analyze(*files, "-o", cls.out, "--figures", "series")
        cls.res = results(cls.out)
        cls.files = files
        f, gr = cls.res["series"]["fits"], cls.res["series"]["gravity_ratio"]
        summary("Series:", [("slope of W_top(H), no gravity", f["no_gravity"]["slope"], 2 / 3),
                            ("slope of W_top(H), gravity", f["gravity"]["slope"], 2 / 3),
                            ("mean ratio W_top(no g)/W_top(g)", gr["mean_ratio"], 1.2)])
        # a width that is a power law in z, not a quarter circle
        cls.pw = os.path.join(d, "power.h5")
        sb_synthetic.write_run(cls.pw, W_top=6.0, width_power=0.4, n_windows=1, seed=40)
        cls.out_pw = os.path.join(d, "out_pw")
        analyze(cls.pw, "-o", cls.out_pw, "--figures", "none")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_slope_two_thirds(self):
        f = self.res["series"]["fits"]
        self.assertAlmostEqual(f["no_gravity"]["slope"], 2 / 3, delta=0.01)
        self.assertEqual(f["no_gravity"]["n"], 4)
        self.assertAlmostEqual(f["gravity"]["slope"], 2 / 3, delta=0.02)
        # W(z) is the quarter circle of amplitude W_top: the amplitude's power law is the same
        amp = self.res["series"]["fits_circle_amplitude"]
        self.assertAlmostEqual(amp["no_gravity"]["slope"], 2 / 3, delta=0.01)
        self.assertAlmostEqual(amp["gravity"]["slope"], 2 / 3, delta=0.02)
        self.assertEqual(amp["no_gravity"]["n"], 4)
        local = f["no_gravity"]["local_slopes"]
        np.testing.assert_allclose([s["H_lo"] for s in local], [12.0, 18.0, 25.6], rtol=1e-12)
        for s in local:   # one run per height: no seed spread to give an error
            self.assertAlmostEqual(s["slope"], 2 / 3, delta=0.05)
            self.assertIsNone(s["slope_err"])

    def test_bootstrap_and_alternative_slopes(self):
        f = self.res["series"]["fits"]["no_gravity"]
        lo, hi = f["slope_bootstrap_range"]
        self.assertLessEqual(lo, 2 / 3 + 0.01)
        self.assertGreaterEqual(hi, 2 / 3 - 0.01)
        self.assertLess(f["slope_bootstrap_err"], 0.02)
        alt = f["fixed_slopes"]
        self.assertLess(alt["2/3 (paper)"]["rms_log_residual"], 0.01)
        # 1/2 over H = 12..36: the log residuals span (2/3 - 1/2) log 3 / 2 = 0.09
        self.assertGreater(alt["1/2 (diffusive zone)"]["rms_log_residual"], 0.03)
        self.assertEqual(len(f["log_residuals"]), 4)

    def test_gravity_ratio(self):
        gr = self.res["series"]["gravity_ratio"]
        self.assertEqual(sorted(p["H"] for p in gr["pairs"]), [18.0, 36.0])
        self.assertAlmostEqual(gr["mean_ratio"], 1.2, delta=0.015)
        self.assertAlmostEqual(gr["ratio_fixed_slope_2_3"], 1.2, delta=0.02)

    def test_series_figures(self):
        figs = self.res["figures"]
        self.assertEqual(figs["runs"], {})
        self.assertEqual(len(figs["series"]), 4)
        for n in figs["series"].values():
            self.assertGreater(os.path.getsize(os.path.join(self.out, "figures", n)), 10000)

    def test_stored_analyses_join_the_series(self):
        """The last three runs given as their own earlier results.json: the same series as from the
        run files (runs made elsewhere combine); refused where the stored numbers would differ."""
        d = self.tmp.name
        stored = []
        for f in self.files[3:]:
            stored.append(os.path.join(d, os.path.basename(f) + ".out", "results.json"))
            analyze(f, "-o", os.path.dirname(stored[-1]), "--figures", "none")
        out = os.path.join(d, "out_stored")
        analyze(*self.files[:3], *stored, "-o", out, "--figures", "series")
        res = results(out)
        for name in ("no_gravity", "gravity"):
            a, b = res["series"]["fits"][name], self.res["series"]["fits"][name]
            self.assertEqual((a["n"], a["slope"], a.get("slope_bootstrap_err")), (b["n"], b["slope"], b.get("slope_bootstrap_err")))
        self.assertEqual(res["series"]["gravity_ratio"], self.res["series"]["gravity_ratio"])
        # the inertial numbers of a stored analysis are those of its run file (made from the numbers)
        self.assertEqual([(q["label"], q["I_mid"], q["I_top"]) for q in res["series"]["points"]],
                         [(q["label"], q["I_mid"], q["I_top"]) for q in self.res["series"]["points"]])
        self.assertTrue(all(q["I_mid"] > 0 for q in res["series"]["points"]))
        self.assertEqual(sorted(r["label"] for r in res["runs"] if r.get("stored_analysis")),
                         sorted(os.path.splitext(os.path.basename(f))[0] for f in self.files[3:]))
        self.assertEqual(len(res["figures"]["series"]), 4)   # the field figures from the run files
        for args, msg in (((*self.files[:3], stored[0], "--mass-frac", "0.3"), "analysed with --mass-frac 0.2"),
                          ((*self.files[:3], stored[0], "--windows", "0"), "analysed over --windows all"),
                          ((*self.files[:3], stored[0], "--lambda-min", "110"), "was analysed from lambda 100"),
                          ((stored[0], stored[0]), "also"),
                          ((os.path.join(d, "absent.json"),), "no such file")):
            p = analyze(*args, "-o", os.path.join(d, "out_refused"), "--figures", "none", expect=2)
            self.assertIn(msg, p.stderr)
        # a run given as its file and inside a stored analysis: analysed from the file, the stored copy left out
        p = analyze(*self.files, stored[0], "-o", os.path.join(d, "out_both"), "--figures", "none")
        self.assertIn("not as stored in", p.stderr)
        both = results(os.path.join(d, "out_both"))
        self.assertEqual([r.get("stored_analysis") for r in both["runs"]], [None] * len(self.files))
        self.assertEqual(both["series"]["fits"], self.res["series"]["fits"])

    def test_power_law_width_is_not_a_circle(self):
        top = results(self.out_pw)["runs"][0]["top"]
        z = np.arange(0.5, 25.6, 1.0)          # the occupied heights; the top one is 25.5
        s = z / 25.6
        want = math.sqrt(np.mean((s ** 0.4 / s[-1] ** 0.4 - np.sqrt(1 - (1 - s) ** 2)) ** 2))
        summary("Power-law width (z/H)^0.4:", [("quarter-circle rms", top["qc_rms"], want)])
        self.assertGreater(want, 0.05)
        self.assertLess(abs(top["qc_rms"] / want - 1), 0.1, (top["qc_rms"], want))


def no_simulator(build):
    """A build folder whose delassus fails: sb-reproduce may analyse, nothing may run."""
    os.makedirs(build)
    with open(os.path.join(build, "delassus"), "w") as f:
        f.write("#!/bin/sh\nexit 1\n")
    os.chmod(os.path.join(build, "delassus"), 0o755)


class StoredSeries(unittest.TestCase):
    """tools/sb-reproduce --results-from: a W_top(H) series whose runs are partly in --out (run
    files) and partly stored analyses (made elsewhere); a stored analysis of a run that is in --out,
    or one that is not a run of the set, stays out."""

    def test_runs_made_elsewhere_join_the_series(self):
        with tempfile.TemporaryDirectory() as d:
            c = 6.0 / 25.6 ** (2 / 3)
            out, stored, build = (os.path.join(d, n) for n in ("out", "stored", "build"))
            no_simulator(build)
            here = os.path.join(out, "ref-height", "H8-s1", "run.h5")
            os.makedirs(os.path.dirname(here))
            sb_synthetic.write_run(here, H=8.0, W_top=c * 8.0 ** (2 / 3), n_windows=2, seed=51)
            # the stored analyses: H15-s1 and ref (a run each), a stale one of H8-s1 (its file is in --out)
            # and ref-stationary (not a seed of ref); either of the last two would repeat a label
            for name, sub, H, W in (("ref-height-H15-s1", "ref-height", 15.0, c * 15.0 ** (2 / 3)),
                                    ("ref-height-H8-s1", "ref-height", 8.0, 2.0), ("ref", "ref", 24.0, c * 24.0 ** (2 / 3))):
                runf = os.path.join(d, "made-elsewhere", name.replace("ref-height-", ""), "run.h5")
                os.makedirs(os.path.dirname(runf))
                sb_synthetic.write_run(runf, H=H, W_top=W, n_windows=2, seed=52)
                analyze(runf, "-o", os.path.join(d, "an", name), "--figures", "none")
                os.makedirs(os.path.join(stored, sub), exist_ok=True)
                shutil.copy(os.path.join(d, "an", name, "results.json"), os.path.join(stored, sub, name + ".json"))
            shutil.copy(os.path.join(stored, "ref", "ref.json"), os.path.join(stored, "ref", "ref-stationary.json"))
            p = subprocess.run(["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--build", build, "--out", out,
                                "--results-from", stored, "--only", "none", "ref-height"], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            res = results(os.path.join(out, "analysis", "ref-height-series"))
            pts = {q["label"]: q for q in res["series"]["points"]}
            self.assertEqual(sorted(pts), ["H15-s1", "H8-s1", "ref"])
            self.assertAlmostEqual(pts["H8-s1"]["W_top"], c * 8.0 ** (2 / 3), delta=0.05)   # the run file's
            src = {r["label"]: r.get("stored_analysis") for r in res["runs"]}
            self.assertEqual(src, {"H8-s1": None, "H15-s1": os.path.join(stored, "ref-height", "ref-height-H15-s1.json"),
                                   "ref": os.path.join(stored, "ref", "ref.json")})
            self.assertAlmostEqual(res["series"]["fits"]["no_gravity"]["slope"], 2 / 3, delta=0.02)
            # without --results-from the series is the run files' alone: one run, no series
            shutil.rmtree(os.path.join(out, "analysis"))
            p = subprocess.run(["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--build", build, "--out", out,
                                "--only", "none", "ref-height"], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertFalse(os.path.exists(os.path.join(out, "analysis", "ref-height-series")))


    def test_both_height_sets_in_one_analysis(self):
        """ref-height and ref-height-gravity name their runs alike (H8-s1 in each): analysed together
        (sb-reproduce's ref-height-ratio) each label gets its set's name, and the gravity ratio comes
        per height. One run given twice is still refused."""
        with tempfile.TemporaryDirectory() as d:
            c = 6.0 / 25.6 ** (2 / 3)
            out, stored, build = (os.path.join(d, n) for n in ("out", "stored", "build"))
            no_simulator(build)
            for k, (sub, H, g) in enumerate([(s, H, s.endswith("gravity")) for s in ("ref-height", "ref-height-gravity")
                                             for H in (8.0, 15.0)]):
                f = os.path.join(out, sub, f"H{H:g}-s1", "run.h5")
                os.makedirs(os.path.dirname(f))
                sb_synthetic.write_run(f, H=H, W_top=c * H ** (2 / 3) / (1.2 if g else 1.0), gravity=g,
                                       n_windows=2, seed=60 + k)
            # H 15 with gravity as a stored analysis of the run, its file moved away from --out
            moved = os.path.join(d, "elsewhere", "ref-height-gravity", "H15-s1", "run.h5")
            os.makedirs(os.path.dirname(moved))
            shutil.move(os.path.join(out, "ref-height-gravity", "H15-s1", "run.h5"), moved)
            analyze(moved, "-o", os.path.join(d, "an"), "--figures", "none")
            os.makedirs(os.path.join(stored, "ref-height"))
            js = os.path.join(stored, "ref-height", "ref-height-gravity-H15-s1.json")
            shutil.copy(os.path.join(d, "an", "results.json"), js)
            p = subprocess.run(["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--build", build, "--out", out,
                                "--results-from", stored, "--only", "none", "ref-height", "ref-height-gravity"],
                               capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            for sub in ("ref-height", "ref-height-gravity"):   # each set alone keeps the run names
                pts = results(os.path.join(out, "analysis", f"{sub}-series"))["series"]["points"]
                self.assertEqual(sorted(q["label"] for q in pts), ["H15-s1", "H8-s1"])
            res = results(os.path.join(out, "analysis", "ref-height-ratio"))
            self.assertEqual(sorted(q["label"] for q in res["series"]["points"]),
                             ["ref-height-H15-s1", "ref-height-H8-s1", "ref-height-gravity-H15-s1", "ref-height-gravity-H8-s1"])
            per = res["series"]["gravity_ratio"]["per_height"]
            self.assertEqual([round(q["H"]) for q in per], [8, 15])
            for q in per:
                self.assertAlmostEqual(q["ratio"], 1.2, delta=0.015)
                self.assertIsNone(q["ratio_err"])          # one seed per height: no spread to give one
            p = analyze(js, js, "-o", os.path.join(d, "twice"), "--figures", "none", expect=2)
            self.assertIn("(one run given twice?)", p.stderr)

    def test_rate_step_beside_the_series(self):
        """<set>/H8-sK-v0.2 (the H 8 run continued at v_shear / 5 from lambda 120) stays out of the
        W_top(H) series; sb-reproduce compares it with the run it continues over the last three
        windows of each (<set>-rate), so the continuation's own first window (its relaxation) and
        the series run's first are left out. --store puts every analysis made where the docs keep it
        (docs/results/ref-height/: runs and series by name, figures with the series' prefix)."""
        with tempfile.TemporaryDirectory() as d:
            out, build = os.path.join(d, "out"), os.path.join(d, "build")
            no_simulator(build)
            def put(name, **kw):
                f = os.path.join(out, "ref-height-gravity", name, "run.h5")
                os.makedirs(os.path.dirname(f))
                sb_synthetic.write_run(f, gravity=True, dlambda=10.0, lambda0=80.0, **kw)
            # the series run's first window 3.4, then 2.8; the continuation relaxes to 2.4 after one window at the slow rate
            put("H8-s1", H=8.0, W_top=2.8, n_windows=4, window_W_top=lambda lam: 3.4 if lam < 90 else 2.8, seed=71)
            put("H15-s1", H=15.0, W_top=2.8 * (15 / 8) ** (2 / 3), n_windows=4, seed=72)
            put("H8-s1-v0.2", H=8.0, W_top=2.8, n_windows=8, seed=73,
                window_W_top=lambda lam: 3.4 if lam < 90 else 2.8 if lam < 130 else 2.4)
            docs = os.path.join(d, "docs")
            p = subprocess.run(["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--build", build, "--out", out,
                                "--store", docs, "--only", "none", "ref-height-gravity"], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            # --store: every analysis made, where the docs keep them, each report's figure links resolving
            stored = os.path.join(docs, "ref-height")
            self.assertEqual(sorted(os.listdir(stored)), sorted(
                ["figures"] + [f"ref-height-gravity-{n}.json" for n in ("H8-s1", "H15-s1", "H8-s1-v0.2", "series", "rate")]
                + [f"ref-height-gravity-{n}-report.md" for n in ("series", "rate")]))
            for series, prefix in (("series", "gravity_series_"), ("rate", "gravity_rate_series_")):
                with open(os.path.join(stored, f"ref-height-gravity-{series}-report.md")) as f:
                    links = re.findall(r"\]\((figures/[^)]+)\)", f.read())
                self.assertTrue(links and all(os.path.basename(l).startswith(prefix) for l in links), links)
                for l in links:
                    self.assertTrue(os.path.isfile(os.path.join(stored, l)), l)
            with open(os.path.join(stored, "ref-height-gravity-rate.json")) as f:
                self.assertEqual(json.load(f), results(os.path.join(out, "analysis", "ref-height-gravity-rate")))
            pts = results(os.path.join(out, "analysis", "ref-height-gravity-series"))["series"]["points"]
            self.assertEqual(sorted(q["label"] for q in pts), ["H15-s1", "H8-s1"])
            res = results(os.path.join(out, "analysis", "ref-height-gravity-rate"))
            got = {r["label"]: (r["lambda_range"], r["top"]["W_top"]) for r in res["runs"]}
            self.assertEqual(sorted(got), ["H8-s1", "H8-s1-v0.2"])
            for label, (lam, W) in (("H8-s1", ((90, 120), 2.8)), ("H8-s1-v0.2", ((130, 160), 2.4))):
                self.assertAlmostEqual(got[label][0][0], lam[0], delta=0.5, msg=label)
                self.assertAlmostEqual(got[label][0][1], lam[1], delta=0.5, msg=label)
                self.assertAlmostEqual(got[label][1], W, delta=0.05, msg=label)


class StoredRobust(unittest.TestCase):
    """tools/sb-reproduce --results-from in the robustness set, whose stored analyses are whole series."""

    def test_robust_series_joins_the_stored_one(self):
        """With --results-from the stored robust series stand in for the runs whose files are not in
        --out: a new run (ly50) joins the whole set, a rerun one (v5) comes from its file, and --store
        puts the whole series where the docs keep it; without --results-from a series of the runs in
        --out alone is not stored."""
        with tempfile.TemporaryDirectory() as d:
            out, stored, build = (os.path.join(d, n) for n in ("out", "stored", "build"))
            no_simulator(build)
            def put(root, name, n_windows=32, **kw):
                f = os.path.join(root, name, "run.h5")
                os.makedirs(os.path.dirname(f))
                sb_synthetic.write_run(f, n_windows=n_windows, dlambda=2.5, lambda0=0.0, **kw)
                return f
            far = os.path.join(d, "made-elsewhere")
            ref = put(far, "ref", n_windows=56, W_top=6.0, seed=81)
            lx40 = put(far, "robust/lx40", lx=40.0, xc=20.3, W_top=6.0, seed=82)
            v5 = put(far, "robust/v5", W_top=8.0, seed=83)
            lx120 = put(far, "robust/lx120-140", n_windows=56, lx=120.0, xc=60.3, W_top=6.2, seed=84)
            os.makedirs(os.path.join(stored, "robust"))
            for name, files, win in (("robust-series", (ref, lx40, v5), "24-31"), ("robust-140-series", (ref, lx120), "24-55")):
                analyze(*files, "--windows", win, "-o", os.path.join(d, "an", name), "--figures", "none")
                shutil.copy(os.path.join(d, "an", name, "results.json"), os.path.join(stored, "robust", name + ".json"))
            put(out, "robust/v5", W_top=7.0, seed=85)                # run again here: its file, not the stored 8.0
            put(out, "robust/ly50", ly=50.0, W_top=6.5, seed=86)
            put(out, "robust/ly50-140", n_windows=56, ly=50.0, W_top=6.4, seed=87)
            docs = os.path.join(d, "docs")
            reproduce = ["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--build", build, "--out", out]
            p = subprocess.run(reproduce + ["--results-from", stored, "--store", docs, "--only", "none", "robust"],
                               capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            for series, want in (("robust-series", {"ref": 6.0, "lx40": 6.0, "v5": 7.0, "ly50": 6.5}),
                                 ("robust-140-series", {"ref": 6.0, "lx120-140": 6.2, "ly50-140": 6.4})):
                res = results(os.path.join(out, "analysis", series))
                got = {q["label"]: q["W_top"] for q in res["series"]["points"]}
                self.assertEqual(sorted(got), sorted(want), series)
                for label, W in want.items():
                    self.assertAlmostEqual(got[label], W, delta=0.1, msg=f"{series} {label}")
                here = {r["label"] for r in res["runs"] if not r.get("stored_analysis")}
                self.assertEqual(here, {"v5", "ly50"} if series == "robust-series" else {"ly50-140"})
                with open(os.path.join(docs, "robust", series + ".json")) as f:
                    self.assertEqual(json.load(f), res)
                with open(os.path.join(docs, "robust", series + "-report.md")) as f:
                    links = re.findall(r"\]\((figures/[^)]+)\)", f.read())
                prefix = "140_series_" if series == "robust-140-series" else "series_"
                self.assertTrue(links and all(os.path.basename(l).startswith(prefix) for l in links), links)
                for l in links:
                    self.assertTrue(os.path.isfile(os.path.join(docs, "robust", l)), l)
            # without --results-from: the runs here alone, the series not stored, the runs' analyses stored
            shutil.rmtree(os.path.join(out, "analysis"))
            docs2 = os.path.join(d, "docs2")
            p = subprocess.run(reproduce + ["--store", docs2, "--only", "none", "robust"], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("analysis/robust-series not stored", p.stdout + p.stderr)
            self.assertEqual(sorted(q["label"] for q in results(os.path.join(out, "analysis", "robust-series"))["series"]["points"]),
                             ["ly50", "v5"])
            self.assertEqual(sorted(os.listdir(os.path.join(docs2, "robust"))),
                             ["figures", "robust-ly50-140.json", "robust-ly50.json", "robust-v5.json"])


class Robust(unittest.TestCase):
    """The robustness set (the paper's Fig. 10): W_top 6.0 at H 25.6 on cells of L_x 40, 80, 120
    and L_y 12.5, 25, 50; each cell's dimensions and W_top recovered, the W_top-against-L_x, L_y
    figure made (Series checks a set that varies only H has none)."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        cls.cells = [(80.0, 25.0), (40.0, 25.0), (120.0, 25.0), (80.0, 12.5), (80.0, 50.0)]
        files = []
        for i, (lx, ly) in enumerate(cls.cells):
            files.append(os.path.join(d, f"lx{lx:g}_ly{ly:g}.h5"))
            sb_synthetic.write_run(files[-1], lx=lx, ly=ly, xc=lx / 2 + 0.3, W_top=6.0, n_windows=2, seed=50 + i)
        cls.out = os.path.join(d, "out")
        analyze(*files, "-o", cls.out, "--figures", "series")
        cls.res = results(cls.out)
        cls.files = files

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_cells_and_widths(self):
        pts = self.res["series"]["points"]
        self.assertEqual([(p["lx"], p["ly"]) for p in pts], self.cells)
        for p in pts:
            self.assertAlmostEqual(p["W_top"], 6.0, delta=0.1, msg=p["label"])
        with open(os.path.join(self.out, "report.md")) as f:
            self.assertIn("| 120 × 25 |", f.read())

    def test_robustness_figure(self):
        name = self.res["figures"]["series"].get("W_top against L_x, L_y, v_shear")
        self.assertEqual(name, "series_robust.png")
        self.assertGreater(os.path.getsize(os.path.join(self.out, "figures", name)), 10000)


class Transient(unittest.TestCase):
    """Three runs windowed from the start of shear whose W_top relaxes as 6 + 2 exp(-lambda/7.7)."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        law = lambda lam: 6.0 + 2.0 * math.exp(-lam / 7.7)
        files = [os.path.join(d, f"run{i}.h5") for i in range(3)]
        for i, p in enumerate(files):
            sb_synthetic.write_run(p, n_windows=16, dlambda=2.5, lambda0=0.0, window_W_top=law, seed=50 + i,
                                   prepare_rows=30)
        cls.out = os.path.join(d, "out")
        analyze(*files, "-o", cls.out, "--figures", "none")
        cls.results = results(cls.out)
        cls.t = cls.results["transient"]["no_gravity"]
        f = cls.t["fit"]
        summary("Transient:", [("W_inf", f["W_inf"], 6.0), ("amplitude", f["amplitude"], 2.0),
                               ("relaxation length", f["length"], 7.7)])

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_ensemble_of_windows(self):
        self.assertEqual(len(self.t["runs"]), 3)
        self.assertEqual(len(self.t["points"]), 16)
        self.assertEqual([p["runs"] for p in self.t["points"]], [3] * 16)
        self.assertAlmostEqual(self.t["points"][0]["lambda_mid"], 1.25)

    def test_window_from_shear_start_excludes_preparation(self):
        # the preparation's rows have lambda 0 too; its piston at 2 H would bias the mean height
        for run in self.results["runs"]:
            self.assertAlmostEqual(run["timeseries"]["H_piston_R_max"], 25.6, places=6)

    def test_relaxation_fit(self):
        f = self.t["fit"]
        self.assertAlmostEqual(f["W_inf"], 6.0, delta=0.1)
        self.assertAlmostEqual(f["amplitude"], 2.0, delta=0.15)
        self.assertLess(abs(f["length"] / 7.7 - 1), 0.08, f)

    def test_two_runs_that_agree_by_chance_do_not_pin_the_fit(self):
        # Two runs, W_top = 6 + 2 exp(-lambda/7.7) + noise 0.5 per window, except that at one late
        # window both read 4.0 (to 1e-4): weighted by that window's own spread, the fit went
        # through it; with the spread pooled over the windows it recovers the law.
        from delassus_tools.sb import analysis
        rng = np.random.default_rng(7)
        lam = np.arange(56) * 2.5
        runs = []
        for i in range(2):
            W = 6.0 + 2.0 * np.exp(-(lam + 1.25) / 7.7) + rng.normal(0, 0.5, lam.size)
            W[40] = 4.0 + 1e-4 * i
            runs.append(dict(parameters=dict(gravity=False), label=f"r{i}",
                             windows=[dict(lambda_begin=float(a), lambda_end=float(a + 2.5), W_top=float(w),
                                           W_top_err=0.1) for a, w in zip(lam, W)]))
        f = analysis.analyze_transient(runs)["no_gravity"]["fit"]
        self.assertAlmostEqual(f["W_inf"], 6.0, delta=0.2, msg=f)
        self.assertLess(abs(f["length"] / 7.7 - 1), 0.5, f)

    def test_lambda_min_keeps_the_stationary_windows(self):
        # 16 windows of 2.5 from lambda 0: --lambda-min 20 keeps window_8.. (begin 20, 22.5, ...),
        # whose W_top is the relaxed 6 + 2 exp(-lambda/7.7) < 6.15; too high a bound is refused.
        out = os.path.join(self.tmp.name, "out_lmin")
        analyze(os.path.join(self.tmp.name, "run0.h5"), "--lambda-min", "20", "-o", out, "--figures", "none")
        r = results(out)["runs"][0]
        self.assertEqual(r["windows_used"], [f"window_{k}" for k in range(8, 16)])
        self.assertAlmostEqual(r["lambda_range"][0], 20.0)
        self.assertLess(abs(r["top"]["W_top"] - 6.05), 0.1)
        p = analyze(os.path.join(self.tmp.name, "run0.h5"), "--lambda-min", "50", "-o", out, expect=2)
        self.assertIn("no selected window begins at lambda >= 50", p.stderr)

    def test_no_transient_without_early_windows(self):
        p = os.path.join(self.tmp.name, "late.h5")
        sb_synthetic.write_run(p, n_windows=6, seed=60)      # windows from lambda 100
        out = os.path.join(self.tmp.name, "out_late")
        analyze(p, "-o", out, "--figures", "none")
        self.assertIsNone(results(out)["transient"])


class Stationarity(unittest.TestCase):
    """The W_top trend over a run's windows: a run whose windows drift as 6 + 0.01 (lambda - 100)
    and a flat one (W_top 6), 32 windows of 2.5 from lambda 60."""

    def trend(self, law, name):
        d = self.tmp.name
        p = os.path.join(d, f"{name}.h5")
        sb_synthetic.write_run(p, n_windows=32, dlambda=2.5, lambda0=60.0, window_W_top=law, seed=70)
        out = os.path.join(d, f"out_{name}")
        analyze(p, "-o", out, "--figures", "none")
        r = results(out)["runs"][0]
        with open(os.path.join(out, "report.md")) as f:
            self.assertIn("W_top trend over the windows", f.read())
        return r["W_top_trend"]

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_drift_is_measured(self):
        t = self.trend(lambda lam: 6.0 + 0.01 * (lam - 100.0), "drift")
        summary("Stationarity (drift):", [("slope per lambda", t["slope"], 0.01), ("change over 80", t["change"], 0.8)])
        self.assertEqual(t["windows"], 32)
        self.assertEqual(t["lambda_span"], [60.0, 140.0])
        self.assertLess(t["slope_err"], 0.002)
        self.assertLess(abs(t["slope"] - 0.01), 3 * t["slope_err"] + 1e-4, t)
        self.assertAlmostEqual(t["change"], 80 * t["slope"], places=12)
        self.assertAlmostEqual(t["change_err"], 80 * t["slope_err"], places=12)

    def test_flat_run_has_no_trend(self):
        t = self.trend(lambda lam: 6.0, "flat")
        summary("Stationarity (flat):", [("slope per lambda", t["slope"], 0.0)])
        self.assertLess(abs(t["slope"]), 3 * t["slope_err"] + 1e-4, t)


class PowerLawShape(unittest.TestCase):
    """Is W_top(H) a power law at all: local slopes between neighbouring heights and the curvature
    of log W against log H, on two seeds per height that differ by a known factor."""

    HEIGHTS = (8.0, 15.0, 24.0, 32.0, 40.0)
    D = 0.02   # the seeds' log W at each height: m - D and m + D

    def series(self, law):
        from delassus_tools.sb import fit
        H = [h for h in self.HEIGHTS for _ in (0, 1)]
        W = [law(h) * math.exp(self.D if k % 2 else -self.D) for k, h in enumerate(H)]
        return fit.power_law(H, W)

    def test_power_law_has_one_slope_and_no_curvature(self):
        f = self.series(lambda h: 0.6 * h ** (2 / 3))
        for s, (lo, hi) in zip(f["local_slopes"], zip(self.HEIGHTS, self.HEIGHTS[1:])):
            self.assertAlmostEqual(s["H_lo"], lo, places=9)
            self.assertAlmostEqual(s["slope"], 2 / 3, places=9)
            # two runs at m -+ D: variance 2 D^2 each height, so sqrt(2 D^2 / 2 * 2) / d log H
            self.assertAlmostEqual(s["slope_err"], math.sqrt(2) * self.D / math.log(hi / lo), places=9)
            self.assertEqual(s["runs"], [2, 2])
        c = f["curvature"]
        self.assertAlmostEqual(c["c"], 0.0, places=9)
        self.assertEqual(c["heights"], 5)
        self.assertAlmostEqual(c["c_err"], self.ols_c_err(), places=9)

    def test_curved_law_drifts_and_shows_its_curvature(self):
        x0 = math.log(20.0)
        f = self.series(lambda h: 0.6 * h ** (2 / 3) * math.exp(0.3 * (math.log(h) - x0) ** 2))
        # d log W / d log H = 2/3 + 0.6 (x - x0): the secant slope between two heights is its value
        # at their mid-point in log H, exactly (the law is quadratic in log H)
        for s in f["local_slopes"]:
            xm = 0.5 * (math.log(s["H_lo"]) + math.log(s["H_hi"]))
            self.assertAlmostEqual(s["slope"], 2 / 3 + 0.6 * (xm - x0), places=9)
        self.assertAlmostEqual(f["curvature"]["c"], 0.3, places=9)
        self.assertAlmostEqual(f["curvature"]["c_err"], self.ols_c_err(), places=9)
        self.assertGreater(f["curvature"]["c"], 3 * f["curvature"]["c_err"])

    def test_amplitude_has_its_own_power_law(self):
        """analyze_series fits the quarter-circle amplitude apart from W_top: W_top ∝ H^0.5 and
        amplitude ∝ H^0.7 give those two slopes."""
        from delassus_tools.sb import analysis
        runs = [dict(label=f"H{h:g}", top=dict(W_top=0.9 * h ** 0.5, W_top_err=0.01, W_top_circle_fit=0.5 * h ** 0.7),
                     parameters=dict(H=h, gravity=False, lx=80.0, ly=25.0, v_shear_m_per_s=0.007, r_max_m=1e-3,
                                     density=2400.0))
                for h in self.HEIGHTS]
        res = analysis.analyze_series(runs, 0.05)
        self.assertAlmostEqual(res["fits"]["no_gravity"]["slope"], 0.5, places=9)
        self.assertAlmostEqual(res["fits_circle_amplitude"]["no_gravity"]["slope"], 0.7, places=9)
        self.assertIsNone(res["fits_circle_amplitude"]["gravity"])

    def ols_c_err(self):
        """c's standard error from ordinary least squares over all ten runs, the noise variance
        known: the two seeds at m -+ D have variance 2 D^2."""
        lh = np.log([h for h in self.HEIGHTS for _ in (0, 1)])
        x = lh - lh.mean()
        A = np.stack([x * x, x, np.ones_like(x)], axis=1)
        return math.sqrt(2 * self.D ** 2 * np.linalg.inv(A.T @ A)[0, 0])


class HeightRatio(unittest.TestCase):
    """The gravity ratio per height from each height's seeds: closed-form geometric means and the
    pooled seed variance of log W, against the pairing of single runs."""

    def points(self, gravity, heights_W):
        return [dict(label=f"{'g' if gravity else 'n'}{k}", H=h, W_top=w, W_top_err=0.01, gravity=gravity)
                for k, (h, w) in enumerate(heights_W)]

    def test_ratio_of_the_seed_means(self):
        from delassus_tools.sb import fit
        nog = self.points(False, [(8.0, 3.0), (8.2, 3.3), (24.0, 6.0), (24.3, 6.6), (40.0, 9.0)])
        yes = self.points(True, [(8.1, 2.5), (8.0, 2.7), (24.2, 5.0), (39.5, 7.0), (39.8, 7.7)])
        per = fit.gravity_ratio(nog + yes, 0.05)["per_height"]
        self.assertEqual([p["runs"] for p in per], [[2, 2], [2, 1], [1, 2]])
        s2n = np.var(np.log([3.0, 3.3]), ddof=1) / 2 + np.var(np.log([6.0, 6.6]), ddof=1) / 2
        s2g = np.var(np.log([2.5, 2.7]), ddof=1) / 2 + np.var(np.log([7.0, 7.7]), ddof=1) / 2
        want = [(math.sqrt(8.0 * 8.2), math.sqrt(8.1 * 8.0), math.sqrt(3.0 * 3.3 / (2.5 * 2.7)), (2, 2)),
                (math.sqrt(24.0 * 24.3), 24.2, math.sqrt(6.0 * 6.6) / 5.0, (2, 1)),
                (40.0, math.sqrt(39.5 * 39.8), 9.0 / math.sqrt(7.0 * 7.7), (1, 2))]
        for p, (h, hg, r, (a, b)) in zip(per, want):
            self.assertAlmostEqual(p["H"], h, places=9)
            self.assertAlmostEqual(p["H_gravity"], hg, places=9)
            self.assertAlmostEqual(p["ratio"], r, places=9)
            self.assertAlmostEqual(p["ratio_err"], r * math.sqrt(s2n / a + s2g / b), places=9)

    def test_heights_without_a_partner_and_without_seeds(self):
        from delassus_tools.sb import fit
        per = fit.gravity_ratio(self.points(False, [(8.0, 3.0), (15.0, 4.5)])
                                + self.points(True, [(8.2, 2.5), (24.0, 5.0)]), 0.05)["per_height"]
        self.assertEqual(len(per), 1)               # 15 has no gravity height within 5 %
        self.assertAlmostEqual(per[0]["ratio"], 1.2, places=12)
        self.assertTrue(math.isnan(per[0]["ratio_err"]))   # no height with two runs: no seed spread


class Report(unittest.TestCase):
    """report.md's fixed-slope columns read each fit's own numbers by name (they came from the
    last fit of the loop, so a fit with its alternatives in another order got the wrong ones)."""

    def test_fixed_slope_columns_per_fit(self):
        from delassus_tools.sb import fit, report
        names = list(fit.ALTERNATIVE_SLOPES)

        def one(slope, rms):  # a power-law fit with the slope fixed at each name: rms
            alts = {n: dict(slope=fit.ALTERNATIVE_SLOPES[n], prefactor=1.0, rms_log_residual=rms[n]) for n in rms}
            return dict(slope=slope, slope_err=0.01, prefactor=1.0, n=3, slope_bootstrap_err=0.02,
                        rms_log_residual=0.001, fixed_slopes=alts)
        a = one(0.66, {names[0]: 0.111, names[1]: 0.222})
        b = one(0.5, {names[1]: 0.444, names[0]: 0.333})  # the other order
        series = dict(points=[], fits=dict(no_gravity=a, gravity=b, partial=one(0.6, {names[0]: 0.555})),
                      gravity_ratio=dict(pairs=[]))
        rows = {ln.split("|")[1].strip(): [c.strip() for c in ln.split("|")[4:-1]]
                for ln in report._series_section(series, None).splitlines() if "± 0.02" in ln}
        self.assertEqual(rows["no gravity"], ["0.111", "0.222"])
        self.assertEqual(rows["gravity"], ["0.333", "0.444"])
        self.assertEqual(rows["partial"], ["0.555", "n/a"])


class Errors(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.d = cls.tmp.name

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.d, name)

    def fails(self, msg, *args):
        p = analyze(*args, "-o", self.path("out"), "--figures", "none", expect=2)
        self.assertIn("sb-analyze: error:", p.stderr)
        self.assertIn(msg, p.stderr)

    def test_missing_file(self):
        self.fails("no such file", self.path("absent.h5"))

    def test_not_hdf5(self):
        with open(self.path("text.h5"), "w") as f:
            f.write("not hdf5\n")
        self.fails("not a readable HDF5 file", self.path("text.h5"))

    def test_no_fields(self):
        sb_synthetic.write_run(self.path("nofields.h5"), with_fields=False)
        self.fails("no /fields group", self.path("nofields.h5"))

    def test_no_windows(self):
        sb_synthetic.write_run(self.path("nowin.h5"), with_windows=False)
        self.fails("no window_<k> groups", self.path("nowin.h5"))

    def test_missing_attribute(self):
        sb_synthetic.write_run(self.path("noattr.h5"), n_windows=1)
        with h5py.File(self.path("noattr.h5"), "a") as h:
            del h["fields"].attrs["v_shear"]
        self.fails("lacks the attribute(s) v_shear", self.path("noattr.h5"))

    def test_incomplete_refused_or_warned(self):
        p = self.path("incomplete.h5")
        sb_synthetic.write_run(p, complete=0, n_windows=1)
        self.fails("complete != 1", p)
        ok = analyze(p, "--allow-incomplete", "-o", self.path("out_inc"), "--figures", "none")
        self.assertIn("warning", ok.stderr)
        self.assertFalse(results(self.path("out_inc"))["runs"][0]["complete"])

    def test_window_selection(self):
        p = self.path("sel.h5")
        sb_synthetic.write_run(p, n_windows=4)
        self.fails("no window_42", p, "--windows", "42")
        analyze(p, "--windows", "1,3", "-o", self.path("out_sel"), "--figures", "none")
        r = results(self.path("out_sel"))["runs"][0]
        self.assertEqual(r["windows_used"], ["window_1", "window_3"])
        self.assertEqual(r["lambda_range"], [120.0, 180.0])
        analyze(p, "--windows", "0,2-3", "-o", self.path("out_rng"), "--figures", "none")
        self.assertEqual(results(self.path("out_rng"))["runs"][0]["windows_used"],
                         ["window_0", "window_2", "window_3"])
        self.fails("no window_4", p, "--windows", "2-4")
        self.fails("range a-b", p, "--windows", "3-1")
        analyze(p, "--windows", "last", "-o", self.path("out_last"), "--figures", "none")
        self.assertEqual(results(self.path("out_last"))["runs"][0]["windows_used"], ["window_3"])

    def test_height_from_windows_or_fields(self):
        p = self.path("height.h5")
        sb_synthetic.write_run(p, n_windows=2, H_attr=30.0)        # the windows say 25.6
        analyze(p, "-o", self.path("out_h"), "--figures", "none")
        r = results(self.path("out_h"))["runs"][0]
        self.assertAlmostEqual(r["parameters"]["H"], 25.6)
        self.assertIn("windows", r["parameters"]["H_source"])
        self.assertEqual(r["file_attributes"]["n_grains"], 1234)
        sb_synthetic.write_run(p, n_windows=2, H_attr=30.0, window_H=False)
        analyze(p, "-o", self.path("out_h"), "--figures", "none")
        r = results(self.path("out_h"))["runs"][0]
        self.assertAlmostEqual(r["parameters"]["H"], 30.0)
        self.assertAlmostEqual(r["top"]["z_top_over_H"], 25.5 / 30.0)

    def test_tension_positive_stress_is_flipped(self):
        p = self.path("tension.h5")
        sb_synthetic.write_run(p, n_windows=1, sigma_sign=-1.0)
        ok = analyze(p, "-o", self.path("out_t"), "--figures", "none")
        self.assertIn("tension-positive", ok.stderr)
        r = results(self.path("out_t"))["runs"][0]
        self.assertTrue(r["sigma_sign_flipped"])
        self.assertLess(abs(r["sigma_zz"]["mean"] / 500.0 - 1), 2e-3)


if __name__ == "__main__":
    harness.main()
