#!/usr/bin/python3
"""delassus-fc under mpiexec -n 2 against one rank.

  check_mpi.py load --delassus-fc EXE --mpiexec MPIEXEC P.hdf5 [Q.hdf5 ...]
      W distributed by contact rows: the residual of one given r (an nsgs iterate written by a
      1-rank run) is the same under 1 and 2 ranks (-fc_evaluate_only), and equals numpy's.
  check_mpi.py invariant --solver pjacobi --iterations 50 ... P.hdf5 [Q.hdf5 ...]
      A solver whose iterates do not depend on the partition (Jacobi-type, gradient): after a
      fixed number of iterations from r = 0, the same r and residual under 1 and 2 ranks.
"""
import argparse
import os

import numpy as np

from delassus_tools import fc
import harness
from harness import check

def run(a, files, opts, ranks):
    res, out, err, rc = fc.run.run(a.delassus_fc, files, opts, ranks=ranks, mpiexec=a.mpiexec, check=False)
    if rc != 0 or len(res) != len(files):
        print(out[-2000:], err[-3000:])
        harness.fail(f"delassus-fc on {ranks} rank(s) exited with {rc}")
    return res


def load(a):
    sols = [os.path.join(a.out, os.path.splitext(os.path.basename(f))[0] + ".r.hdf5") for f in a.files]
    run(a, a.files, ["-fc_type", "nsgs", "-fc_max_it", "30", "-fc_rtol", "0", "-fc_on_failure", "continue",
                     "-fc_write_solution", ",".join(sols)], 1)
    ev = ["-fc_guess", "solution", "-fc_evaluate_only", "-fc_residual", "siconos"]
    one, two = run(a, sols, ev, 1), run(a, sols, ev, 2)
    for f, s, j1, j2 in zip(a.files, sols, one, two):
        prob = fc.fclib.read_problem(f)
        r, _ = fc.fclib.read_solution(s)
        sic, _, e, _ = fc.fclib.residuals(prob, r)
        n = prob.name
        check(j2["ranks"] == 2 and j1["ranks"] == 1, f"{n}: ran on 1 and 2 ranks")
        check(abs(j1["residual_siconos"] - j2["residual_siconos"]) <= 1e-12 * sic
              and abs(j1["error"] - j2["error"]) <= 1e-12 * e,
              f"{n}: residual of the same r {j1['residual_siconos']:.15e} (1 rank) vs {j2['residual_siconos']:.15e} (2)")
        check(abs(j2["residual_siconos"] - sic) <= 1e-10 * sic, f"{n}: = numpy's {sic:.15e}")
        check(sic > 1e-6, f"{n}: r is a non-trivial iterate (residual {sic:.2e})")


def invariant(a):
    opts = ["-fc_type", a.solver, "-fc_max_it", str(a.iterations), "-fc_rtol", "0", "-fc_atol", "0",
            "-fc_on_failure", "continue", "-fc_residual", "siconos"]
    out = {}
    for ranks in (1, 2):
        sols = [os.path.join(a.out, f"{a.solver}.{os.path.splitext(os.path.basename(f))[0]}.np{ranks}.hdf5") for f in a.files]
        out[ranks] = (run(a, a.files, opts + ["-fc_write_solution", ",".join(sols)], ranks), sols)
    for k, f in enumerate(a.files):
        n = os.path.splitext(os.path.basename(f))[0]
        j1, j2 = out[1][0][k], out[2][0][k]
        r1, _ = fc.fclib.read_solution(out[1][1][k])
        r2, _ = fc.fclib.read_solution(out[2][1][k])
        dr = np.linalg.norm(r1 - r2) / max(np.linalg.norm(r1), 1e-300)
        check(j1["iterations"] == j2["iterations"] == a.iterations, f"{n}: {a.iterations} iterations on 1 and 2 ranks")
        check(abs(j1["residual_siconos"] - j2["residual_siconos"]) <= 1e-10 * j1["residual_siconos"],
              f"{n}: {a.solver} residual {j1['residual_siconos']:.15e} (1 rank) vs {j2['residual_siconos']:.15e} (2)")
        check(dr <= 1e-10, f"{n}: |r(1 rank) - r(2 ranks)| / |r| = {dr:.2e}")


def options():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["load", "invariant"])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--delassus-fc", required=True)
    ap.add_argument("--mpiexec", default="mpiexec")
    ap.add_argument("--solver")
    ap.add_argument("--iterations", type=int, default=50)
    ap.add_argument("--out", default="mpi")
    return ap


def compare_ranks(a):
    os.makedirs(a.out, exist_ok=True)
    load(a) if a.mode == "load" else invariant(a)


class OneAndTwoRanks(harness.TestCase):
    def test_one_and_two_ranks(self):
        compare_ranks(self.args)


if __name__ == "__main__":
    harness.main(options())
