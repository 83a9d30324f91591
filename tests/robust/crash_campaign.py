#!/usr/bin/python3
"""The crash campaign: a short run killed with SIGKILL at several points (between two steps,
inside a step, half-way through a checkpoint write, half-way through a snapshot, during the
final write of the run file) and restarted with -checkpoint_restart ends with a run file
identical bit for bit (except the wall-clock /timeseries/seconds_*) to an uninterrupted run's,
with no .tmp slot left. Then the slots: a corrupt or truncated newest slot and a flipped bit in
a slot header fall back to the other slot with a warning, a missing newest slot is a warning,
both slots bad is one clear error; and an output directory holding a finished run is refused
unless -output_overwrite."""
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "split_bottom"))
from h5compare import compare  # noqa: E402

SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("DELASSUS_BINARY_DIR", os.path.join(SRC, "build"))
# The packing case: 150 grains compressed by the piston, contacts from the first steps.
CASE = os.path.join(SRC, "cases", "verification", "packing.yaml")
STEPS, EVERY = 160, 40
ROOT = tempfile.mkdtemp(prefix="delassus-crash-")
failures = []


def check(ok, what):
    print("%-4s %s" % ("ok" if ok else "FAIL", what))
    if not ok:
        failures.append(what)


def run(d, *extra, expect=0):
    """A run in directory d (relative paths, so that every run's /options are the same)."""
    os.makedirs(d, exist_ok=True)
    cmd = [os.path.join(BIN, "delassus"), "-options_file_yaml", CASE, "-run_steps", str(STEPS), "-run_until_rest", "0",
           "-output_dir", "out", "-output_snapshot_every", "10", "-checkpoint_dir", "ckpt",
           "-checkpoint_every", str(EVERY), "-run_progress_seconds", "0", *extra]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=d)
    if expect is not None and (p.returncode == 0) != (expect == 0):
        sys.exit("unexpected exit %d: %s\n%s" % (p.returncode, " ".join(cmd), p.stdout + p.stderr))
    return p.returncode, p.stdout + p.stderr


def slot_steps(d):
    steps = []
    for k in (0, 1):
        with open(os.path.join(d, "ckpt", "slot-%d.ckpt" % k), "rb") as f:
            steps.append(int(np.frombuffer(f.read(32)[24:32], dtype="<i8")[0]))  # header: step at byte 24
    return steps


def same(d, what):
    diffs = compare(REF, os.path.join(d, "out", "run.h5"))
    check(not diffs, what + ("" if not diffs else ": " + "; ".join(diffs[:5])))
    tmp = [n for n in os.listdir(os.path.join(d, "ckpt")) if n.endswith(".tmp")]
    check(not tmp, what + ": no .tmp slot left" + ("" if not tmp else " (%s)" % tmp))


run(os.path.join(ROOT, "ref"))
REF = os.path.join(ROOT, "ref", "out", "run.h5")

# Kills at five points, each restarted from the newest valid slot.
for point, step, newest in (("after_step", 97, 80), ("step", 61, 40), ("checkpoint", 120, 80), ("output", 110, 80),
                            ("close", 0, STEPS)):
    d = os.path.join(ROOT, "kill-" + point)
    rc, _ = run(d, "-checkpoint_kill_at_step", str(step or 1), "-checkpoint_kill_in", point, expect=None)
    out = os.path.join(d, "out")
    check(rc == -9 and not os.path.exists(os.path.join(out, "run.h5")) and os.path.exists(os.path.join(out, "run.h5.part")),
          "killed in %s: SIGKILL, partial file left, no run.h5" % point)
    if point == "checkpoint":
        check(os.path.exists(os.path.join(d, "ckpt", "slot-%d.ckpt.tmp" % ((step // EVERY) % 2))),
              "killed in checkpoint: a half-written .tmp slot is left")
    _, log = run(d, "-checkpoint_restart")
    check("at step %d " % newest in log, "killed in %s at step %d: restarted from step %d" % (point, step, newest))
    same(d, "killed in %s + restarted == uninterrupted" % point)

# A killed run whose newest slot is then damaged: corrupt, truncated, header bit flipped, removed.
def damaged(name, damage, words):
    d = os.path.join(ROOT, name)
    run(d, "-checkpoint_kill_at_step", "130", expect=None)  # slots at steps 120 (newest) and 80
    steps = slot_steps(d)
    newest = os.path.join(d, "ckpt", "slot-%d.ckpt" % int(np.argmax(steps)))
    check(sorted(steps) == [80, 120], "%s: slots at steps %s" % (name, steps))
    damage(newest)
    _, log = run(d, "-checkpoint_restart")
    check(all(w in log for w in words) and "at step 80 " in log, "%s: warned (%s) and fell back to step 80" % (name, words))
    same(d, "%s: fallback restart == uninterrupted" % name)


def flip_payload(p):
    with open(p, "r+b") as f:
        f.seek(os.path.getsize(p) // 2)
        b = f.read(1)
        f.seek(-1, 1)
        f.write(bytes([b[0] ^ 0x5A]))


def flip_sequence(p):  # header: sequence number at bytes 16..23; a higher one must not win
    with open(p, "r+b") as f:
        f.seek(16)
        f.write(bytes([0x7F]))


damaged("corrupt", flip_payload, ["WARNING checkpoint:", "corrupt (checksum mismatch)"])
damaged("truncated", lambda p: os.truncate(p, os.path.getsize(p) // 3), ["WARNING checkpoint:", "corrupt (payload size"])
# Flip the sequence number of the *older* slot: before the header was checksummed it won.
d = os.path.join(ROOT, "header")
run(d, "-checkpoint_kill_at_step", "130", expect=None)
steps = slot_steps(d)
older = os.path.join(d, "ckpt", "slot-%d.ckpt" % int(np.argmin(steps)))
with open(older, "r+b") as f:
    f.seek(23)
    f.write(bytes([0x40]))  # sequence += 2^62
_, log = run(d, "-checkpoint_restart")
check("corrupt (checksum mismatch)" in log and "at step 120 " in log,
      "older slot's sequence number flipped: detected, restarted from the true newest (step 120)")
same(d, "header flip: restart == uninterrupted")
damaged("missing", os.remove, ["WARNING checkpoint:", "is missing though the run wrote both slots"])

# Both slots bad: one clear error, and nothing written.
d = os.path.join(ROOT, "both")
run(d, "-checkpoint_kill_at_step", "130", expect=None)
for k in (0, 1):
    flip_payload(os.path.join(d, "ckpt", "slot-%d.ckpt" % k))
p = subprocess.run([os.path.join(BIN, "delassus"), "-options_file_yaml", CASE, "-output_dir", os.path.join(d, "out"),
                    "-checkpoint_restart", os.path.join(d, "ckpt")], capture_output=True, text=True)
err = p.stderr.strip().splitlines()
check(p.returncode != 0 and len(err) == 1 and err[0].startswith("delassus: error: checkpoint: no valid slot") and
      err[0].count("checksum mismatch") == 2, "both slots corrupt: %s" % (err[-1] if err else "(no message)"))

# A finished run's directory: refused, untouched; with -output_overwrite replaced by an equal run.
d = os.path.join(ROOT, "ref")
before = os.stat(REF).st_mtime_ns
rc, log = run(d, expect=1)
check("holds another run's files" in log and os.stat(REF).st_mtime_ns == before,
      "a second run into a finished run's directory is refused and leaves it as it was")
shutil.copy(REF, os.path.join(ROOT, "ref.h5"))
run(d, "-output_overwrite")
diffs = [x for x in compare(os.path.join(ROOT, "ref.h5"), REF) if not x.startswith("options")]
check(not diffs and not os.path.exists(REF + ".part"), "-output_overwrite: the new run replaces it (equal files)")

# The comparison itself sees a one-ulp change.
import h5py  # noqa: E402
shutil.copy(REF, os.path.join(ROOT, "mutated.h5"))
with h5py.File(os.path.join(ROOT, "mutated.h5"), "r+") as f:
    x = f["snapshots/3/x"]
    a = x[()]
    a.flat[5] = np.nextafter(a.flat[5], 1.0)
    x[...] = a
check(compare(REF, os.path.join(ROOT, "mutated.h5")) != [], "the comparison detects a one-ulp change")

shutil.rmtree(ROOT, ignore_errors=True)
if failures:
    sys.exit("FAILED: " + "; ".join(failures))
print("crash campaign passed")
