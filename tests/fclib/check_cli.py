#!/usr/bin/python3
"""delassus-fc's command line: several files (repeated option, several values, comma list),
the -fc_json lines (last lines, one per solve, all keys), -fc_write_solution with {name},
-fc_history_file, -fc_evaluate_only, and clear errors (one line "delassus-fc: error: ...") for
missing/unreadable/wrong files and unused options. Malformed FCLIB files are made here with h5py."""
import csv
import os
import shutil
import subprocess

import h5py
import numpy as np

from delassus_tools import fc
import harness
from harness import check

KEYS = {"file", "type", "contacts", "iterations", "residual", "residual_siconos", "reason", "converged", "seconds", "cpu_seconds"}
def run(exe, args):
    env = dict(os.environ, **fc.run.MPI_ENV, OMPI_MCA_ess_singleton_isolated="1")
    return subprocess.run([exe] + args, capture_output=True, text=True, env=env, timeout=120)


def expect_error(exe, args, text, what):
    p = run(exe, args)
    lines = [l for l in p.stderr.splitlines() if l.strip()]
    one = len(lines) == 1 and lines[0].startswith("delassus-fc: error: ")
    check(p.returncode != 0 and one and text in lines[0],
          f"{what}: exit {p.returncode}, one line 'delassus-fc: error: ...' with {text!r}")
    if not one or text not in lines[0]:
        print((p.stdout + p.stderr)[-1500:])


def copy_problem(src, dst, edit):
    """An FCLIB file copied from src with h5py, then changed by edit(h5py.File)."""
    shutil.copy(src, dst)
    os.chmod(dst, 0o644)
    with h5py.File(dst, "r+") as f:
        edit(f)


def command_line(a):
    exe, d, out = a.delassus_fc, a.fclib_dir, a.out
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    P = [os.path.join(d, n + ".hdf5") for n in ("Rover9770", "NESpheres_10_1", "OneObject-i1028-138")]

    # Several files three ways; JSON lines last, one per file, in order, with every key.
    for how, args in (("repeated", ["-fc_file", P[0], "-fc_file", P[1], "-fc_file", P[2]]),
                      ("values", ["-fc_file", P[0], P[1], P[2]]),
                      ("comma", ["-fc_file", ",".join(P)])):
        p = run(exe, args + ["-fc_json", "-fc_rtol", "1e-8", "-fc_residual", "siconos", "-fc_monitor"])
        lines = p.stdout.strip().splitlines()
        js = fc.run.parse_json_lines("\n".join(lines[-3:]))
        check(p.returncode == 0 and len(js) == 3 and [j["file"] for j in js] == P,
              f"-fc_file {how}: 3 solves, JSON as the last 3 lines in order")
        check(all(KEYS <= set(j) for j in js), f"-fc_file {how}: JSON has {sorted(KEYS)}")
        check(len(fc.run.parse_json_lines(p.stdout)) == 3, f"-fc_file {how}: no other JSON lines")
    check(all(j["converged"] and j["residual_siconos"] <= 1e-8 for j in js), "the three converge at 1e-8")
    check([j["contacts"] for j in js] == [fc.fclib.read_problem(f).contacts for f in P], "contacts as in the files")

    # -fc_write_solution with {name}, -fc_history_file with {name}; history consistent with JSON.
    p = run(exe, ["-fc_file", ",".join(P[:2]), "-fc_json", "-fc_rtol", "1e-9", "-fc_residual", "siconos",
                  "-fc_write_solution", os.path.join(out, "{name}.sol.hdf5"),
                  "-fc_history_file", os.path.join(out, "{name}.csv")])
    js = fc.run.parse_json_lines(p.stdout)
    for f, j in zip(P[:2], js):
        n = os.path.splitext(os.path.basename(f))[0]
        sol = os.path.join(out, n + ".sol.hdf5")
        check(os.path.exists(sol), f"{n}: solution written via {{name}}")
        r, u = fc.fclib.read_solution(sol)
        s, _, _, _ = fc.fclib.residuals(fc.fclib.read_problem(f), r)
        check(abs(s - j["residual_siconos"]) <= 1e-6 * s + 1e-16, f"{n}: recomputed residual {s:.3e} = JSON's")
        with open(os.path.join(out, n + ".csv")) as fh:
            rows = list(csv.DictReader(fh))
        its = [int(x["iteration"]) for x in rows]
        check(its and its[-1] == j["iterations"] and all(b > a for a, b in zip(its, its[1:])),
              f"{n}: history iterations increase to the last one ({len(rows)} checks)")
        check(abs(float(rows[-1]["residual"]) - j["residual"]) <= 1e-9 * j["residual"] + 1e-18,
              f"{n}: last history residual = JSON residual")
        secs = [float(x["seconds"]) for x in rows]
        check(all(b >= a for a, b in zip(secs, secs[1:])), f"{n}: history seconds increase")

    # -fc_evaluate_only on a written solution: residual of that r, no iterations.
    sol = os.path.join(out, "Rover9770.sol.hdf5")
    p = run(exe, ["-fc_file", sol, "-fc_guess", "solution", "-fc_evaluate_only", "-fc_json"])
    j = fc.run.parse_json_lines(p.stdout)[-1]
    r, _ = fc.fclib.read_solution(sol)
    s, _, _, _ = fc.fclib.residuals(fc.fclib.read_problem(sol), r)
    check(p.returncode == 0 and j["iterations"] == 0 and abs(j["residual_siconos"] - s) <= 1e-6 * s + 1e-16,
          f"-fc_evaluate_only: residual {j['residual_siconos']:.3e} of the stored r (numpy {s:.3e})")

    # Errors.
    expect_error(exe, [], "no problem given", "no -fc_file")
    expect_error(exe, ["-fc_file", os.path.join(out, "missing.hdf5")], "cannot open", "missing file")
    expect_error(exe, ["-fc_file", out], "is a directory", "a directory")
    txt = os.path.join(out, "text.hdf5")
    with open(txt, "w") as f:
        f.write("not hdf5\n")
    expect_error(exe, ["-fc_file", txt], "not an HDF5 file", "a text file")
    other = os.path.join(out, "other.hdf5")
    with h5py.File(other, "w") as f:
        f["x"] = np.zeros(3)
    expect_error(exe, ["-fc_file", other], "not an FCLIB local problem", "HDF5 without /fclib_local")
    glob_ = os.path.join(out, "global.hdf5")
    with h5py.File(glob_, "w") as f:
        f.create_group("fclib_global")["spacedim"] = np.array([3], dtype=np.int32)
    expect_error(exe, ["-fc_file", glob_], "global problem", "a global problem")

    def spacedim2(f):
        f["fclib_local/spacedim"][0] = 2
    copy_problem(P[0], os.path.join(out, "dim2.hdf5"), spacedim2)
    expect_error(exe, ["-fc_file", os.path.join(out, "dim2.hdf5")], "not a 3D problem", "spacedim 2")

    def rows_not3(f):
        for k in ("m", "n"):
            f["fclib_local/W/" + k][0] = 14
    copy_problem(P[0], os.path.join(out, "rows14.hdf5"), rows_not3)
    expect_error(exe, ["-fc_file", os.path.join(out, "rows14.hdf5")], "not a positive multiple of 3", "14 rows")

    def no_mu(f):
        del f["fclib_local/vectors/mu"]
    copy_problem(P[0], os.path.join(out, "nomu.hdf5"), no_mu)
    expect_error(exe, ["-fc_file", os.path.join(out, "nomu.hdf5")], "/fclib_local/vectors/mu is missing", "no mu")
    expect_error(exe, ["-fc_file", P[0], "-fc_guess", "solution"], "/solution/r is missing", "no /solution to start from")
    expect_error(exe, ["-fc_file", P[0], "-fc_nsgs_omeg", "1.2"], "unused option(s): -fc_nsgs_omeg", "misspelled option")
    expect_error(exe, ["-fc_file", ",".join(P[:2]), "-fc_write_solution", os.path.join(out, "one.hdf5")],
                 "one path per -fc_file", "one -fc_write_solution path for two files")
    expect_error(exe, ["-fc_file", P[0], "-fc_type", "nosuch"], "unknown frictional-contact solver type", "unknown type")


class DelassusFcCommandLine(harness.TestCase):
    def test_command_line(self):
        command_line(self.args)


if __name__ == "__main__":
    harness.main(harness.paths_parser("--delassus-fc", "--fclib-dir", "--out"))
