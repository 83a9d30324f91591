#!/usr/bin/python3
"""Checkpoint/restart: a run killed (SIGKILL, -checkpoint_kill_at_step) and restarted with
-checkpoint_restart ends with a file identical, dataset for dataset and bit for bit (except the
wall-clock /timeseries/seconds_*), to one that never stopped; likewise when the newest
checkpoint slot is corrupt: the restart warns and falls back to the older slot. Covers a kill in
the measurement stage (field accumulators, window bookkeeping) and one in the compression stage
(restart from the gas: the sb_prepare run is the uninterrupted reference). The killed run's partial
file holds the windows closed before the kill with /fields' attributes (analysable while a run runs)."""
import os
import shutil

import h5py
import numpy as np

from h5compare import compare
import harness
from harness import check
from sbtest import PREP, PREP_OPTS, TINY, WORK, run, timeseries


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

        # The comparison itself must see a one-ulp change.
        shutil.copy(ref, f"{root}/mutated.h5")
        with h5py.File(f"{root}/mutated.h5", "r+") as f:
            z = f["timeseries/piston_z"]
            z[len(z) // 2] = np.nextafter(z[len(z) // 2], 1.0)
        diffs = compare(ref, f"{root}/mutated.h5")
        check(len(diffs) == 1 and diffs[0].startswith("timeseries/piston_z:"), f"comparison detects a one-ulp change: {diffs}")


if __name__ == "__main__":
    harness.main()
