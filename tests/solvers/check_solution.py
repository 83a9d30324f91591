#!/usr/bin/python3
"""One solver-matrix row: run delassus-fc on an FCLIB problem, then check the r it wrote
independently of the C++ code (tools/lib/delassus_tools/fc/fclib.py, numpy + h5py): u = W r + q
from the *original* file's W, q, mu, and Siconos' residual e/max(||q||,||r||,||u||) with
e = ||r - P_K(r - (u + [mu||u_T||,0,0]))||, asserted against the expected outcome.

  check_solution.py --delassus-fc EXE --problem P.hdf5 --solver nsgs --rtol 1e-8 --max-it 3000 \
      --expect converges|fails:RESIDUAL [--ranks 2 --mpiexec mpiexec] [--options "-fc_nsgs_omega 1.2"] --out DIR
  check_solution.py --coverage --table expected.csv --fclib-dir DIR [--generated P1,P2] --delassus-fc EXE
      (every registered solver x every problem has a row; --generated: problems made at test time)
"""
import argparse
import glob
import os
import shlex

import numpy as np

from delassus_tools import fc
import harness
from harness import fail
from matrix_table import read_table

# A fails row records the residual the solver reaches in max_it iterations; it may end up to
# this factor above it (rounding moves where a stalled iteration ends) before the row fails.
FAILS_SLACK = 1.5


def same_operator(a, b, rng):
    """W, q, mu of two problems agree (W compared through products with random vectors)."""
    if a.n != b.n:
        return False
    for _ in range(3):
        x = rng.standard_normal(a.n)
        wa, wb = a.matvec(x), b.matvec(x)
        if np.linalg.norm(wa - wb) > 1e-13 * max(1.0, np.linalg.norm(wa)):
            return False
    return np.array_equal(a.q, b.q) and np.array_equal(a.mu, b.mu)


def check_row(args):
    prob = fc.fclib.read_problem(args.problem)
    os.makedirs(args.out, exist_ok=True)
    tag = f"{args.solver}.{prob.name}.np{args.ranks}"
    if args.options:
        tag += "." + "".join(c if c.isalnum() else "_" for c in args.options)[:60]
    sol = os.path.join(args.out, tag + ".sol.hdf5")
    if os.path.exists(sol):
        os.remove(sol)
    opts = ["-fc_type", args.solver, "-fc_rtol", str(args.rtol), "-fc_max_it", str(args.max_it),
            "-fc_residual", "siconos", "-fc_on_failure", "continue", "-fc_write_solution", sol]
    opts += shlex.split(args.options or "")
    res, out, err, rc = fc.run.run(args.delassus_fc, [args.problem], opts, ranks=args.ranks, mpiexec=args.mpiexec,
                                   check=False, timeout=args.timeout)
    print(out[-3000:])
    if rc != 0:
        fail(f"delassus-fc exited with {rc}:\n{err[-3000:]}")
    if len(res) != 1:
        fail(f"expected one -fc_json line, got {len(res)}")
    j = res[0]
    if j["contacts"] != prob.contacts or j["type"] != args.solver or j["ranks"] != args.ranks:
        fail(f"JSON does not describe this run: {j}")

    # The independent check, from the original problem and the written r.
    written = fc.fclib.read_problem(sol)
    if not same_operator(prob, written, np.random.default_rng(1)):
        fail(f"{sol}: W, q or mu differ from {args.problem}")
    r, u_file = fc.fclib.read_solution(sol)
    if not np.all(np.isfinite(r)):
        fail("r has NaN/Inf entries")
    siconos, plain, e, u = fc.fclib.residuals(prob, r)
    if np.linalg.norm(u - u_file) > 1e-10 * max(1.0, np.linalg.norm(u)):
        fail(f"written u differs from W r + q by {np.linalg.norm(u - u_file):.3e}")
    print(f"independent: residual_siconos {siconos:.6e} (delassus {j['residual_siconos']:.6e}), "
          f"e {e:.6e}, iterations {j['iterations']}, {j['reason']}, expected: {args.expect}")
    if abs(siconos - j["residual_siconos"]) > 1e-6 * siconos + 1e-15:
        fail(f"delassus' residual {j['residual_siconos']:.10e} differs from the recomputed {siconos:.10e}")
    if args.expect == "converges":
        if not (siconos <= args.rtol * (1 + 1e-9)):
            fail(f"expected convergence to {args.rtol:g}: recomputed residual {siconos:.3e}")
        if not j["converged"] or j["iterations"] > args.max_it:
            fail(f"expected convergence within {args.max_it} iterations: {j['reason']} after {j['iterations']}")
    elif args.expect.startswith("fails:"):
        if siconos <= args.rtol or j["converged"]:
            fail(f"expected no convergence within {args.max_it} iterations, but it reached {siconos:.3e} "
                 f"({j['reason']}, {j['iterations']} it): update tests/solvers/expected.csv")
        reached = float(args.expect[len("fails:"):])
        if not siconos <= FAILS_SLACK * reached:
            fail(f"got worse: residual {siconos:.3e} after {j['iterations']} iterations, the row records "
                 f"{reached:.3e} (at most {FAILS_SLACK:g}x that passes)")
    else:
        fail(f"unknown expectation {args.expect!r}")
    print("OK")


def check_coverage(args):
    rows = read_table(args.table)
    have = {(r["solver"], r["problem"]) for r in rows if r["ranks"] == "1"}
    res, out, err, rc = fc.run.run(args.delassus_fc, [], ["-fc_list_types"], check=False)
    import json
    types = json.loads([l for l in out.splitlines() if l.startswith("{")][-1])["types"]
    problems = sorted(os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(args.fclib_dir, "*.hdf5")))
    if not problems:
        fail(f"no FCLIB problems in {args.fclib_dir}")
    problems += [p for p in args.generated.split(",") if p]   # made at test time, covered alike
    missing = [f"{s} x {p}" for s in types for p in problems if (s, p) not in have]
    unknown = sorted({r["problem"] for r in rows} - set(problems)) + sorted({r["solver"] for r in rows} - set(types))
    print(f"{len(types)} registered solvers x {len(problems)} problems, {len(rows)} rows")
    if unknown:
        fail(f"rows name unknown problems/solvers: {unknown}")
    if missing:
        fail(f"{len(missing)} solver x problem pairs have no 1-rank row in {args.table}:\n  " + "\n  ".join(missing))
    print("OK")


def options():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--delassus-fc", required=True)
    ap.add_argument("--problem")
    ap.add_argument("--solver")
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--max-it", type=int, default=10000)
    ap.add_argument("--expect", default="converges")
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--mpiexec", default="mpiexec")
    ap.add_argument("--options", default="")
    ap.add_argument("--out", default="solver-matrix")
    ap.add_argument("--timeout", type=float, default=240)
    ap.add_argument("--coverage", action="store_true")
    ap.add_argument("--table")
    ap.add_argument("--fclib-dir")
    ap.add_argument("--generated", default="", help="names of the problems generated at test time (comma list)")
    return ap


def matrix(args):
    if args.coverage:
        check_coverage(args)
    else:
        check_row(args)


class SolverMatrix(harness.TestCase):
    def test_expected_outcome(self):
        matrix(self.args)


if __name__ == "__main__":
    harness.main(options())
