#!/usr/bin/python3
"""A full disk: a 256 KiB tmpfs as the output directory (needs root for mount; the test is
skipped, exit 0 with a SKIP line, when mount is not permitted). The run file's writes fail at
the first snapshot flush past the space: one line naming "no space left on device" and the
path, a non-zero exit that is no crash (every HDF5 handle closed), and nothing left in the
directory. With checkpoints in the same space, the free-space check refuses the slot before
writing it and no .tmp is left."""
import os
import subprocess
import sys
import tempfile

SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("DELASSUS_BINARY_DIR", os.path.join(SRC, "build"))
CASE = os.path.join(SRC, "cases", "verification", "collision.yaml")
failures = []


def check(ok, what):
    print("%-4s %s" % ("ok" if ok else "FAIL", what))
    if not ok:
        failures.append(what)


def run(*args):
    p = subprocess.run([os.path.join(BIN, "delassus"), "-options_file_yaml", CASE, "-run_progress_seconds", "0", *args],
                       capture_output=True, text=True, timeout=300)
    return p.returncode, p.stderr.strip().splitlines()


mnt = tempfile.mkdtemp(prefix="delassus-full-")
if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", mnt], capture_output=True).returncode != 0:
    os.rmdir(mnt)
    print("SKIP: cannot mount a tmpfs here (needs root)")
    sys.exit(0)
try:
    out = os.path.join(mnt, "out")
    # 300 snapshots of 40 spheres: about 1 MiB, four times the space.
    rc, err = run("-output_dir", out, "-output_snapshot_every", "1", "-spheres_x",
                  ",".join("%g,0,0" % (3e-3 * k) for k in range(40)), "-spheres_v", "0,0,0")
    check(rc == 1 and len(err) == 1 and "no space left on device" in err[0] and out + "/run.h5.part" in err[0],
          "run file on a full disk: exit %d, %s" % (rc, err[-1] if err else "(no message)"))
    left = os.listdir(out) if os.path.isdir(out) else []
    check(not left, "nothing left in the output directory (%s)" % left)

    ck = os.path.join(mnt, "ckpt")
    with open(os.path.join(mnt, "ballast"), "wb") as f:  # leave less room than one slot needs
        f.write(b"\0" * (200 << 10))
    elsewhere = tempfile.mkdtemp(prefix="delassus-full-out-")  # the run file has room, the slots not
    rc, err = run("-output_dir", elsewhere, "-output_snapshot_every", "0", "-checkpoint_dir", ck,
                  "-checkpoint_every", "10", "-spheres_x", ",".join("%g,0,0" % (3e-3 * k) for k in range(2000)),
                  "-spheres_v", "0,0,0")
    check(rc == 1 and len(err) == 1 and "no space left on device" in err[0] and ck in err[0] and "bytes" in err[0],
          "checkpoint on a full disk: exit %d, %s" % (rc, err[-1] if err else "(no message)"))
    left = [n for n in os.listdir(ck)] if os.path.isdir(ck) else []
    check(not [n for n in left if n.endswith(".tmp")], "no .tmp slot left (%s)" % left)
    check(not os.listdir(elsewhere), "nothing left in the output directory")
    os.rmdir(elsewhere)
finally:
    subprocess.run(["umount", mnt])
    os.rmdir(mnt)
if failures:
    sys.exit("FAILED: " + "; ".join(failures))
print("disk-full checks passed")
