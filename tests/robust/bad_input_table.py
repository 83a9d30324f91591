#!/usr/bin/python3
"""Bad input to delassus, delassus-fc and the tools, each answered by one line
"<program>: error: <cause>" naming the file/dataset or option and what was expected, a
non-zero exit status, and nothing half-written (no run file, no partial file, no .tmp slot;
files that were there before are left as they were).

CASES below is the documentation: every bad input tried, with the words its answer must hold.
Damaged FCLIB files are made here with h5py from the shared problems ($DELASSUS_FCLIB_DIR) in a
temporary directory; with --valgrind the cases in VALGRIND also run under valgrind, which must report
no error (libfclib must never read past a short array)."""
import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("DELASSUS_BINARY_DIR", os.path.join(SRC, "build"))
FCLIB = os.environ.get("DELASSUS_FCLIB_DIR", os.path.join(SRC, "..", "shared", "fclib"))
COLLISION = os.path.join(SRC, "cases", "verification", "collision.yaml")
DEFAULT = os.path.join(SRC, "cases", "default.yaml")
TINY = os.path.join(SRC, "tests", "split_bottom", "tiny.yaml")
PROBLEM = "NESpheres_30_1.hdf5"  # 44 contacts, W in compressed rows with 1302 entries
# Under --valgrind (8 s of CPU each): the damages that libfclib used to read past.
VALGRIND = ("W/x cut to half", "W/i cut to half")


# --- makers of bad input files (in the case's temporary directory) --------------------------

def fclib_copy(tmp, edit, name="bad.hdf5"):
    """The shared problem copied, then changed by edit(h5py.File)."""
    dst = os.path.join(tmp, name)
    shutil.copy(os.path.join(FCLIB, PROBLEM), dst)
    os.chmod(dst, 0o644)
    if edit:
        with h5py.File(dst, "r+") as f:
            edit(f)
    return dst


def replace(f, path, data):
    del f[path]
    f[path] = data


def cut_half(path):
    def edit(f):
        replace(f, path, f[path][: f[path].shape[0] // 2])
    return edit


def set_entry(path, k, v):
    def edit(f):
        f[path][k] = v
    return edit


def truncated(tmp):
    p = fclib_copy(tmp, None)
    os.truncate(p, os.path.getsize(p) // 2)
    return p


def empty_problem(f):
    for k in ("m", "n"):
        f["fclib_local/W/" + k][0] = 0


def q_as_rows(f):
    q = f["fclib_local/vectors/q"][:]
    replace(f, "fclib_local/vectors/q", q.reshape(-1, 3))


def p_beyond_nzmax(f):
    f["fclib_local/W/nzmax"][0] = int(f["fclib_local/W/p"][-1]) - 1


def p_decreasing(f):
    f["fclib_local/W/p"][5] = int(f["fclib_local/W/p"][4]) - 1


def case_file(text, name="case.yaml"):
    def make(tmp):
        p = os.path.join(tmp, name)
        with open(p, "w") as f:
            f.write(text)
        return p
    return make


def earlier_run(*files):
    """An output directory that already holds another run's files."""
    def make(tmp):
        out = os.path.join(tmp, "out")
        for rel in files:
            os.makedirs(os.path.dirname(os.path.join(out, rel)), exist_ok=True)
            with open(os.path.join(out, rel), "w") as f:
                f.write("an earlier run's " + rel + "\n")
        return out
    return make


def bad_slots(tmp):
    d = os.path.join(tmp, "ckpt")
    os.makedirs(d)
    with open(os.path.join(d, "slot-0.ckpt"), "wb") as f:
        f.write(b"DLSSCKPT" + b"\0" * 10)
    with open(os.path.join(d, "slot-1.ckpt"), "wb") as f:
        f.write(b"garbage")
    return d


def not_a_run(tmp):
    p = os.path.join(tmp, "x.h5")
    with h5py.File(p, "w") as f:
        f["x"] = np.zeros(3)
        f.attrs["complete"] = 1
    return p


def text_file(tmp):
    p = os.path.join(tmp, "x.h5")
    with open(p, "w") as f:
        f.write("not HDF5\n")
    return p


# --- the table: label, program, arguments (@F: the made file), words of the answer, maker ----

FC = "delassus-fc"
SPHERE = "case_type: spheres\nspheres:\n  x: 0,0,0\n  radius: 1e-3\nrun:\n  steps: 3\n"
CASES = [
    # Option values PETSc cannot parse: the option is named, and where it was set.
    ("value not a number", "delassus", ["-options_file_yaml", COLLISION, "-world_mu", "abc"],
     ["option -world_mu abc", "not a number"], None),
    ("integer option given a real", "delassus", ["-options_file_yaml", COLLISION, "-run_steps", "1.5"],
     ["option -run_steps 1.5", "not an integer"], None),
    ("boolean option given a word", "delassus", ["-options_file_yaml", COLLISION, "-world_periodic_y", "maybe"],
     ["option -world_periodic_y maybe", "not true or false"], None),
    ("bad entry in a list option", "delassus", ["-options_file_yaml", COLLISION, "-world_gravity", "0,x,0"],
     ["option -world_gravity 0,x,0", "not a number"], None),
    ("bad value in the case file", "delassus", ["-options_file_yaml", "@F"],
     ["option -world_dt fast", "case.yaml:8", "not a number"], case_file(SPHERE + "world:\n  dt: fast\n")),
    # Values out of range.
    ("negative grain count", "delassus", ["-options_file_yaml", DEFAULT, "-sb_n", "-5"],
     ["-sb_n must be positive (or 0: from -sb_height), got -5"], None),
    ("negative filling height", "delassus", ["-options_file_yaml", DEFAULT, "-sb_height", "-0.01"],
     ["-sb_height must be positive"], None),
    ("solver with no iterations", "delassus", ["-options_file_yaml", COLLISION, "-fc_max_it", "0"],
     ["-fc_max_it must be at least 1", "got 0"], None),
    ("negative guard fraction", "delassus", ["-options_file_yaml", COLLISION, "-world_guard_fraction", "-1"],
     ["-world_guard_fraction and -world_guard_mobile_fraction must be >= 0"], None),
    ("rest limit of zero steps", "delassus", ["-options_file_yaml", COLLISION, "-run_rest_max_steps", "0"],
     ["-run_rest_max_steps must be positive"], None),
    ("stage rest limit of zero steps", "delassus", ["-options_file_yaml", TINY, "-sb_rest_max_steps", "0"],
     ["-sb_rest_max_steps must be positive"], None),
    # The time-step guard: dt |v| against the alert distance alert x R_min = 0.1 x 1 mm = 1e-4 m.
    # Shear walls at 7 mm/s with dt = 10 s: caught at start-up; safe dt = 8.004e-5 m / 0.007 m/s.
    ("driving speed vs dt at start-up", "delassus", ["-options_file_yaml", DEFAULT, "-world_dt", "10"],
     ["start-up", "shearing walls", "-sb_v_shear", "0.07 m", "largest safe time step is 0.0114 s"], None),
    # A piston set moving at 5 m/s: 5e-4 m per step of 1e-4 s > 4e-4 m; safe dt = 4e-4 / 5.
    ("piston too fast for dt", "delassus", ["-options_file_yaml", "@F"],
     ["step 1", "the piston at 5 m/s", "largest safe time step is 8e-05 s"],
     case_file(SPHERE + "world:\n  dt: 1e-4\npiston:\n  z: 5e-3\n  mass: 1e-3\n  vz: -5\n")),
    # The head-on collision at 0.1 m/s with dt = 1e-2 s: 1e-3 m per step, beyond 4 alert
    # distances (mobile bodies); safe dt = 4e-4 m / 0.1 m/s.
    ("mobile sphere too fast for dt", "delassus", ["-options_file_yaml", COLLISION, "-world_dt", "1e-2"],
     ["step 1", "sphere 0", "0.1 m/s", "more than 4 x the alert distance (0.0001 m)",
      "largest safe time step is 0.004 s", "-world_guard_mobile_fraction"], None),
    ("driven plane too fast for dt", "delassus",
     ["-options_file_yaml", COLLISION, "-planes_point", "0,0,-2e-3", "-planes_normal", "0,0,1",
      "-planes_velocity", "0,0,2"], ["step 1", "plane 0", "2 m/s", "largest safe time step is 5e-05 s"], None),
    # With the guard off, the state's own NaN/Inf check after each step.
    ("non-finite state during the run", "delassus",
     ["-options_file_yaml", COLLISION, "-world_gravity", "0,0,-1e307", "-world_dt", "100", "-world_guard_mobile_fraction", "0"],
     ["non-finite", "sphere 0", "step 1"], None),
    # Rest criteria end in minutes: a collision that never rests by 1e-12 m/s.
    ("never at rest", "delassus",
     ["-options_file_yaml", COLLISION, "-run_steps", "-1", "-run_until_rest", "-run_rest_velocity", "1e-12",
      "-run_rest_max_steps", "30"], ["-run_until_rest: not at rest after 30 steps", "-run_rest_max_steps"], None),
    # A split-bottom stage that never rests names its bounds and the preparation tolerance (the
    # solver's error can hold the grains' speed above the bound).
    ("stage never at rest", "delassus",
     ["-options_file_yaml", TINY, "-sb_rest_grain_velocity", "1e-12", "-sb_rest_max_steps", "202"],
     ["the compress stage did not come to rest within 202 steps", "-sb_rest_grain_velocity 1e-12",
      "-sb_prepare_fc_atol (now "], None),
    # Output directories and checkpoints.
    ("output dir holding a finished run", "delassus", ["-options_file_yaml", COLLISION, "-output_dir", "@F"],
     ["holds another run's files", "run.h5", "-output_overwrite", "-checkpoint_restart"],
     earlier_run("run.h5", "run.xdmf")),
    ("output dir holding a killed run", "delassus", ["-options_file_yaml", COLLISION, "-output_dir", "@F"],
     ["holds another run's files", "run.h5.part", "checkpoint/slot-1.ckpt", "-output_overwrite"],
     earlier_run("run.h5.part", "checkpoint/slot-1.ckpt")),
    ("output dir that is a file", "delassus", ["-options_file_yaml", COLLISION, "-output_dir", "@F"],
     ["cannot create output directory", "x.h5"], text_file),
    ("restart from an empty directory", "delassus",
     ["-options_file_yaml", COLLISION, "-checkpoint_restart", "@TMP/nothing"],
     ["no valid slot", "nothing/slot-0.ckpt: missing", "slot-1.ckpt: missing"], None),
    ("restart with both slots corrupt", "delassus", ["-options_file_yaml", COLLISION, "-checkpoint_restart", "@F"],
     ["no valid slot", "slot-0.ckpt: shorter than its header", "slot-1.ckpt: shorter than its header"], bad_slots),
    # A file-size limit (ulimit -f 64 KiB) fills the "disk" at the first snapshots.
    ("file-size limit on the run file", "delassus",
     ["-options_file_yaml", COLLISION, "-output_snapshot_every", "1", "-run_steps", "300"],
     ["no space left on device", "run.h5.part"], "fsize"),
    ("file-size limit on a checkpoint", "delassus",
     ["-options_file_yaml", COLLISION, "-output_snapshot_every", "0", "-checkpoint_every", "10",
      "-checkpoint_dir", "@TMP/ckpt", "-spheres_x", ",".join(["%g,0,0" % (3e-3 * k) for k in range(400)]),
      "-spheres_v", "0,0,0"], ["checkpoint: cannot write", "slot-0.ckpt.tmp", "no space left on device"], "fsize"),
    # FCLIB files: damaged copies of a shared problem.
    ("FCLIB file cut to half its size", FC, ["-fc_file", "@F"], ["bad.hdf5", "truncated or damaged"], truncated),
    ("W/x cut to half", FC, ["-fc_file", "@F"],
     ["bad.hdf5", "/fclib_local/W/x has 651 entries; expected W/nzmax = 1302"],
     lambda t: fclib_copy(t, cut_half("fclib_local/W/x"))),
    ("W/i cut to half", FC, ["-fc_file", "@F"],
     ["bad.hdf5", "/fclib_local/W/i has 651 entries; expected W/nzmax = 1302"],
     lambda t: fclib_copy(t, cut_half("fclib_local/W/i"))),
    ("W/p cut to half", FC, ["-fc_file", "@F"], ["/fclib_local/W/p has 66 entries; expected W/m + 1 = 133"],
     lambda t: fclib_copy(t, cut_half("fclib_local/W/p"))),
    ("column index out of range", FC, ["-fc_file", "@F"],
     ["/fclib_local/W/i entry 7 is 132; expected an index in [0, 132)"],
     lambda t: fclib_copy(t, set_entry("fclib_local/W/i", 7, 132))),
    ("negative column index", FC, ["-fc_file", "@F"], ["/fclib_local/W/i entry 0 is -1"],
     lambda t: fclib_copy(t, set_entry("fclib_local/W/i", 0, -1))),
    ("row pointers beyond nzmax", FC, ["-fc_file", "@F"], ["/fclib_local/W/p ends at 1302, beyond nzmax = 1301"],
     lambda t: fclib_copy(t, p_beyond_nzmax)),
    ("row pointers decreasing", FC, ["-fc_file", "@F"], ["/fclib_local/W/p decreases at entry 5"],
     lambda t: fclib_copy(t, p_decreasing)),
    ("negative friction coefficient", FC, ["-fc_file", "@F"],
     ["/fclib_local/vectors/mu entry 3 is -0.5", "expected >= 0"],
     lambda t: fclib_copy(t, set_entry("fclib_local/vectors/mu", 3, -0.5))),
    ("NaN friction coefficient", FC, ["-fc_file", "@F"], ["/fclib_local/vectors/mu entry 0 is not finite"],
     lambda t: fclib_copy(t, set_entry("fclib_local/vectors/mu", 0, np.nan))),
    ("NaN in q", FC, ["-fc_file", "@F"], ["bad.hdf5", "/fclib_local/vectors/q entry 4 is not finite"],
     lambda t: fclib_copy(t, set_entry("fclib_local/vectors/q", 4, np.nan))),
    ("Inf in W", FC, ["-fc_file", "@F"], ["/fclib_local/W/x entry 10 is not finite"],
     lambda t: fclib_copy(t, set_entry("fclib_local/W/x", 10, np.inf))),
    ("q stored as (n, 3)", FC, ["-fc_file", "@F"], ["/fclib_local/vectors/q has shape (44, 3)", "one-dimensional"],
     lambda t: fclib_copy(t, q_as_rows)),
    ("mu of the wrong length", FC, ["-fc_file", "@F"], ["/fclib_local/vectors/mu has 22 entries", "44"],
     lambda t: fclib_copy(t, cut_half("fclib_local/vectors/mu"))),
    ("empty problem", FC, ["-fc_file", "@F"], ["W has 0 rows", "not a positive multiple of 3"],
     lambda t: fclib_copy(t, empty_problem)),
    ("W/x missing", FC, ["-fc_file", "@F"], ["dataset /fclib_local/W/x is missing"],
     lambda t: fclib_copy(t, lambda f: f.__delitem__("fclib_local/W/x"))),
    ("solver with no iterations (delassus-fc)", FC, ["-fc_file", os.path.join(FCLIB, PROBLEM), "-fc_max_it", "0"],
     ["-fc_max_it must be at least 1"], None),
    # The tools.
    ("sb-analyze on a text file", "sb-analyze", ["@F"], ["x.h5", "not a readable HDF5 file"], text_file),
    ("sb-analyze on a file that is not a run", "sb-analyze", ["@F", "-o", "@TMP/a"], ["x.h5", "no /fields group"],
     not_a_run),
    ("sb-analyze on a missing file", "sb-analyze", ["@TMP/none.h5"], ["none.h5", "no such file"], None),
]


def command(prog, args):
    if prog in ("delassus", FC):
        return [os.path.join(BIN, prog), *args]
    return [sys.executable, os.path.join(SRC, "tools", prog), *args]


def tree(d):
    """Every file under d with its size and content hash."""
    out = {}
    for root, _, files in os.walk(d):
        for n in files:
            p = os.path.join(root, n)
            with open(p, "rb") as f:
                out[os.path.relpath(p, d)] = hash(f.read())
    return out


def run_case(label, prog, args, needles, maker, valgrind):
    tmp = tempfile.mkdtemp(prefix="delassus-badin-")
    made = maker(tmp) if callable(maker) else None
    args = [a.replace("@F", made or "").replace("@TMP", tmp) for a in args]
    if prog == "delassus":
        args += ["-run_progress_seconds", "0"]
        if "-output_dir" not in args:
            args += ["-output_dir", os.path.join(tmp, "out")]
    before = tree(tmp)
    limit = None
    if maker == "fsize":
        def limit():  # 64 KiB; a write beyond fails with EFBIG (delassus ignores SIGXFSZ)
            resource.setrlimit(resource.RLIMIT_FSIZE, (64 << 10, 64 << 10))
    cmd = command(prog, args)
    valgrind = valgrind and label in VALGRIND
    if valgrind:
        cmd = ["valgrind", "--error-exitcode=99", "--quiet"] + cmd
    env = dict(os.environ, OMPI_MCA_ess_singleton_isolated="1")
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp, preexec_fn=limit, env=env, timeout=300)
    lines = p.stderr.strip().splitlines()
    msg = lines[-1] if lines else ""
    problems = []
    if p.returncode == 0:
        problems.append("exit status 0")
    if valgrind and p.returncode == 99:
        problems.append("valgrind reported errors:\n" + p.stderr[-3000:])
    lines = [x for x in lines if not x.startswith(("hwloc", "May be reenabled", "and reloading them"))]
    msg = lines[-1] if lines else ""
    if len(lines) != 1 or not msg.startswith(prog + ": error: "):
        problems.append("expected one line '%s: error: ...' on stderr, got:\n%s" % (prog, p.stderr[-2000:]))
    problems += ["answer lacks %r" % n for n in needles if n not in msg]
    after = tree(tmp)
    changed = sorted(k for k in before if after.get(k) != before[k])
    added = sorted(k for k in after if k not in before)
    if changed:
        problems.append("changed files that were there before: %s" % changed)
    if added:
        problems.append("left files behind: %s" % added)
    print("%-4s %-40s -> %s" % ("FAIL" if problems else "ok", label, msg or "(no message)"))
    for q in problems:
        print("       " + q)
    shutil.rmtree(tmp, ignore_errors=True)
    return not problems


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--valgrind", action="store_true", help="only the cases in VALGRIND, under valgrind")
    ap.add_argument("-k", default="", help="only the cases whose label contains this")
    a = ap.parse_args()
    if not os.path.isfile(os.path.join(FCLIB, PROBLEM)):
        sys.exit("bad_input_table: %s not found (DELASSUS_FCLIB_DIR)" % os.path.join(FCLIB, PROBLEM))
    cases = [c for c in CASES if a.k in c[0] and (not a.valgrind or c[0] in VALGRIND)]
    failed = [c[0] for c in cases if not run_case(*c, valgrind=a.valgrind)]
    print("%d bad inputs, %d answered as expected" % (len(cases), len(cases) - len(failed)))
    if failed:
        sys.exit("FAILED: " + "; ".join(failed))


if __name__ == "__main__":
    main()
