#!/usr/bin/python3
"""Checkpoint/restart: a run killed (SIGKILL, -checkpoint_kill_at_step) and restarted with
-checkpoint_restart ends with a file identical, dataset for dataset and bit for bit (except the
wall-clock /timeseries/seconds_*), to one that never stopped; likewise when the newest
checkpoint slot is corrupt: the restart warns and falls back to the older slot. Covers a kill in
the measurement stage (field accumulators, window bookkeeping) and one in the compression stage
(restart from the gas: the sb_prepare run is the uninterrupted reference), and a finished run
continued with more windows at another shear speed (lambda goes on at the new rate). The killed run's partial
file holds the windows closed before the kill with /fields' attributes (analysable while a run runs)."""
import json
import os
import shutil
import subprocess

import h5py
import numpy as np

from h5compare import compare
import harness
from harness import check
from sbtest import PREP, PREP_OPTS, SRC, TINY, WORK, run, timeseries


class Restart(harness.TestCase):
    def test_restart(self):
        root = os.path.join(WORK, "restart")
        shutil.rmtree(root, ignore_errors=True)
        every = 40
        opts = ["-options_file_yaml", TINY, "-fc_rtol", "1e-4", "-sb_window_lambda", "0.5", "-sb_windows", "2", "-output_dir", "out",
                "-checkpoint_dir", "ckpt", "-checkpoint_every", str(every), "-output_snapshot_every", "50"]
        from_prep = ["-checkpoint_restart", f"{PREP}/ckpt"]
        s_prep = int(timeseries(f"{PREP}/out/run.h5")["step"][-1])

        # A: uninterrupted (itself continuing the prepared cell).
        run(f"{root}/A", opts + from_prep)
        ref = f"{root}/A/out/run.h5"
        ts = timeseries(ref)
        s_end = int(ts["step"][-1])
        measure = ts["step"][ts["stage"] == 4]
        kill = int(measure[len(measure) * 2 // 3])     # in the second window
        check(len(measure) > 2 * every, f"reference: steps {s_prep + 1}..{s_end}, measuring from {measure[0]}; kill at {kill}")

        # B: killed in the measurement window, restarted from its own newest slot.
        rc, _ = run(f"{root}/B", opts + from_prep + ["-checkpoint_kill_at_step", str(kill)], expect_rc=None)
        check(rc != 0 and os.path.exists(f"{root}/B/out/run.h5.part") and not os.path.exists(f"{root}/B/out/run.h5"),
              f"killed run: exit status {rc}, partial file left, no final file")
        with h5py.File(f"{root}/B/out/run.h5.part", "r") as f:
            a = f["fields"].attrs
            check(int(a["windows"]) == 1 and "window_0" in f["fields"] and "window_1" not in f["fields"]
                  and float(a["lx"]) == 0.016 and float(a["H"]) > 0,
                  f"partial file: {int(a['windows'])} window closed, /fields attributes written (lx {a['lx']}, H {a['H']:.4g})")
        _, out = run(f"{root}/B", opts + ["-checkpoint_restart"])
        check(f"restarted from ckpt at step {kill - kill % every}" in out, "restart took the newest slot")
        diffs = compare(ref, f"{root}/B/out/run.h5")
        check(not diffs, "killed + restarted == uninterrupted" + ("" if not diffs else ": " + "; ".join(diffs[:5])))

        # C: killed, then the newest slot is corrupted (one byte of its payload flipped).
        kill_c = kill + every // 2
        run(f"{root}/C", opts + from_prep + ["-checkpoint_kill_at_step", str(kill_c)], expect_rc=None)
        newest_step = kill_c - kill_c % every
        slots = [f"{root}/C/ckpt/slot-{k}.ckpt" for k in (0, 1)]
        steps = []
        for sl in slots:
            with open(sl, "rb") as fh:
                steps.append(int(np.frombuffer(fh.read(32)[24:32], dtype="<i8")[0]))  # header: step at byte 24
        newest = slots[int(np.argmax(steps))]
        check(max(steps) == newest_step and min(steps) == newest_step - every, f"slot steps {steps}")
        with open(newest, "r+b") as fh:
            fh.seek(os.path.getsize(newest) // 2)
            b = fh.read(1)
            fh.seek(-1, 1)
            fh.write(bytes([b[0] ^ 0x5A]))
        _, out = run(f"{root}/C", opts + ["-checkpoint_restart"])
        check("WARNING checkpoint:" in out and "corrupt (checksum mismatch)" in out and "falling back" in out,
              "restart warned about the corrupt newest slot")
        check(f"restarted from ckpt at step {newest_step - every}" in out, "restart fell back to the older slot")
        diffs = compare(ref, f"{root}/C/out/run.h5")
        check(not diffs, "fallback restart == uninterrupted" + ("" if not diffs else ": " + "; ".join(diffs[:5])))

        # D: killed while compressing the gas; the prepared run is the reference.
        kill_d = 3 * 200 + 77
        check(kill_d < s_prep, f"compression kill at step {kill_d} < end of preparation {s_prep}")
        run(f"{root}/D", PREP_OPTS + ["-checkpoint_kill_at_step", str(kill_d)], expect_rc=None)
        run(f"{root}/D", PREP_OPTS + ["-checkpoint_restart"])
        diffs = compare(f"{PREP}/out/run.h5", f"{root}/D/out/run.h5")
        check(not diffs, "compression killed + restarted == uninterrupted" + ("" if not diffs else ": " + "; ".join(diffs[:5])))

        # E: the finished run A continued with one more window at half the shear speed (a rate step):
        # its file holds A's history (windows 0, 1 and A's steps, as any restart's) and window 2,
        # beginning where A's last window ended; lambda goes on from A's end at the new speed's
        # 2 v dt / R_max per step (not 2 v t / R_max, which would jump back).
        ts_a = timeseries(ref)
        with h5py.File(ref, "r") as f:
            a = f["fields"].attrs
            v, dt, r_max = float(a["v_shear"]), float(a["dt"]), float(a["r_max"])
            end_2 = float(a["preshear_lambda"]) + 3 * float(a["window_lambda"])  # window 2's end in A's scheme
            lam_a = float(f["fields/window_1"].attrs["lambda_end"])
        cont = ["-options_file_yaml", TINY, "-fc_rtol", "1e-4", "-sb_window_lambda", "0.5", "-sb_windows", "3",
                "-sb_v_shear", repr(v / 2), "-output_dir", "out", "-checkpoint_dir", "ckpt", "-checkpoint_every", "0",
                "-checkpoint_restart", f"{root}/A/ckpt"]
        _, out = run(f"{root}/E", cont)
        check(f"continuing a finished run, windows 2..2 at v_shear {v / 2:g}" in out, "continuation announced")
        cont_file = f"{root}/E/out/run.h5"
        with h5py.File(cont_file, "r") as f:
            wins = sorted(k for k in f["fields"] if k.startswith("window_"))
            w2 = f["fields/window_2"].attrs if "window_2" in f["fields"] else {}
            b2, e2 = float(w2.get("lambda_begin", np.nan)), float(w2.get("lambda_end", np.nan))
            v_attr = float(f["fields"].attrs["v_shear"])
        check(wins == ["window_0", "window_1", "window_2"] and abs(b2 - lam_a) < 1e-12
              and end_2 - 1e-9 <= e2 < end_2 + 2 * v / 2 * dt / r_max and v_attr == v / 2,
              f"continued file: {wins}, window 2 lambda {b2:.6f}..{e2:.6f} after A's {lam_a:.6f}, v_shear {v_attr}")
        lam, n_a = timeseries(cont_file)["lambda"], len(ts_a["lambda"])
        step = 2 * (v / 2) * dt / r_max
        check(np.array_equal(lam[:n_a], ts_a["lambda"]) and np.allclose(np.diff(lam[n_a - 1:]), step, rtol=1e-9, atol=0),
              f"lambda: A's {n_a} steps, then {lam[n_a]:.6f}..{lam[-1]:.6f} in steps of {step:.3g}")
        # its analysis over each file's last window: window 2 alone
        p = subprocess.run(["/usr/bin/python3", os.path.join(SRC, "tools", "sb-analyze"), cont_file, "--windows", "last:1",
                            "--figures", "none", "-o", f"{root}/E/analysis"], capture_output=True, text=True)
        check(p.returncode == 0, f"sb-analyze --windows last:1 exits {p.returncode}: {p.stderr[-800:]}")
        with open(f"{root}/E/analysis/results.json") as fh:
            ws = json.load(fh)["runs"][0]["windows"]
        check(len(ws) == 1 and abs(ws[0]["lambda_begin"] - lam_a) < 1e-12,
              f"--windows last:1: {len(ws)} window from lambda {ws[0]['lambda_begin']:.6f}")
        # continued with another lambda scheme: the next window would end before it began
        rc, out = run(f"{root}/F", cont[:5] + ["0.1"] + cont[6:], expect_rc=None)
        check(rc != 0 and "continue with the lambda scheme of the run continued" in out and
              not os.path.exists(f"{root}/F/out/run.h5"), f"another window length refused (exit {rc})")

        # The comparison itself must see a one-ulp change.
        shutil.copy(ref, f"{root}/mutated.h5")
        with h5py.File(f"{root}/mutated.h5", "r+") as f:
            z = f["timeseries/piston_z"]
            z[len(z) // 2] = np.nextafter(z[len(z) // 2], 1.0)
        diffs = compare(ref, f"{root}/mutated.h5")
        check(len(diffs) == 1 and diffs[0].startswith("timeseries/piston_z:"), f"comparison detects a one-ulp change: {diffs}")


if __name__ == "__main__":
    harness.main()
