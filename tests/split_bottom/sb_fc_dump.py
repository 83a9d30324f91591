#!/usr/bin/python3
"""tools/fc-dump-shear on the prepared tiny cell (fixture sb_prepared): pre-shear lambda 0.2, then
two shear steps 3 apart as FCLIB files sb-tiny-shear-{1,2}.hdf5 (the solver matrix reads two such
files kept in tests/solvers/shear-steps/, dumped the same way). Checks:
  - problems.csv lists the steps the run dumped, with the run's own /timeseries numbers;
  - each file is the step's problem with its warm start: delassus-fc with the case's solver settings
    from /guesses/1 repeats the run's solve (the same r as the file's /solution, bit for bit; the
    same iterations and residual as the run's /timeseries), and the stored /solution evaluates to
    the run's residual;
  - tools/fc-compare runs the set (--dir) and reports every problem."""
import csv
import json
import os
import subprocess
import sys

import h5py
import numpy as np

import harness
from harness import check, fail
from sbtest import BIN, PREP, SRC, TINY, WORK, timeseries

OUT = os.path.join(WORK, "fcdump")
FC = os.path.join(BIN, "delassus-fc")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def fc_json(opts):
    p = subprocess.run([FC, "-fc_json"] + opts, capture_output=True, text=True, env=ENV)
    if p.returncode:
        fail(f"delassus-fc {' '.join(opts)}: exit {p.returncode}: {p.stderr[-2000:]}")
    return [json.loads(l) for l in p.stdout.splitlines() if l.startswith("{")]


class FCDumpShear(harness.TestCase):
    def test_dump(self):
        tool = os.path.join(SRC, "tools", "fc-dump-shear")
        p = subprocess.run([sys.executable, tool, TINY, "--checkpoint", os.path.join(PREP, "ckpt"), "--out", OUT,
                            "--lambda", "0.2", "--steps", "2", "--every", "3", "--prefix", "sb-tiny-shear",
                            "--build", BIN], capture_output=True, text=True, env=ENV)
        print(p.stdout)
        if p.returncode:
            fail(f"fc-dump-shear: exit {p.returncode}: {p.stderr[-3000:]}")
        with open(os.path.join(OUT, "problems.csv")) as f:
            rows = list(csv.DictReader(f))
        check([r["file"] for r in rows] == ["sb-tiny-shear-1.hdf5", "sb-tiny-shear-2.hdf5"], "two problems listed")
        steps = [int(r["step"]) for r in rows]
        check(steps[1] - steps[0] == 3, f"dumped steps {steps}, 3 apart")
        ts = timeseries(os.path.join(OUT, "run", "run.h5"))
        for r, s in zip(rows, steps):
            k = int(np.flatnonzero(ts["step"] == s)[0])
            check(ts["stage"][k] == 3 and float(r["lambda"]) > 0.2, f"step {s} sheared (lambda {r['lambda']})")
            check(int(r["contacts"]) == ts["n_contacts"][k] > 0, f"step {s}: {r['contacts']} contacts")
            path = os.path.join(OUT, r["file"])
            # The tiny case's solver: nsgs, -fc_rtol 1e-5 (plain residual), -fc_max_it 2000.
            sol_file = os.path.join(OUT, f"resolved-{k}.sol")
            again = fc_json(["-fc_file", path, "-fc_type", "nsgs", "-fc_rtol", "1e-5", "-fc_max_it", "2000",
                             "-fc_guess", "guess", "-fc_on_failure", "continue", "-fc_write_solution", sol_file])[-1]
            with h5py.File(sol_file, "r") as a, h5py.File(path, "r") as b:
                ra, rb = np.asarray(a["solution/r"]), np.asarray(b["solution/r"])
            check(ra.shape == rb.shape and np.array_equal(ra, rb),
                  f"{r['file']}: re-solved from its guess, r equals the run's bit for bit (|r| {np.abs(rb).max():.3e})")
            res_run = float(ts["fc_residual"][k])
            check(again["contacts"] == int(r["contacts"]), f"{r['file']}: {again['contacts']} contacts in the file")
            check(again["iterations"] == int(ts["fc_iterations"][k]),
                  f"{r['file']}: from its guess, {again['iterations']} sweeps as in the run ({ts['fc_iterations'][k]})")
            check(abs(again["residual"] - res_run) <= 1e-9 * res_run,
                  f"{r['file']}: residual {again['residual']:.9e}, the run's {res_run:.9e}")
            sol = fc_json(["-fc_file", path, "-fc_type", "nsgs", "-fc_rtol", "1e-5", "-fc_guess", "solution",
                           "-fc_evaluate_only"])[-1]
            check(abs(sol["residual"] - res_run) <= 1e-9 * res_run,
                  f"{r['file']}: the stored solution's residual {sol['residual']:.9e}")
        study = os.path.join(WORK, "fcdump-study", "nsgs")
        p = subprocess.run([sys.executable, os.path.join(SRC, "tools", "fc-compare"), "--solver", "nsgs", "--dir", OUT,
                            "--rtol", "1e-4", "--max-it", "3000", "--delassus-fc", FC, "--out", study],
                           capture_output=True, text=True, env=ENV)
        if p.returncode:
            fail(f"fc-compare --dir on the set: exit {p.returncode}: {p.stderr[-2000:]}")
        md = open(study + ".md").read()
        check(all(f"sb-tiny-shear-{k}" in md for k in (1, 2)), "fc-compare's table has both problems")


if __name__ == "__main__":
    harness.main()
