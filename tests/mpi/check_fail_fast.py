#!/usr/bin/python3
"""Under mpiexec -n N: an error raised by every rank, or by one rank while the others wait in a
collective, ends the job promptly with a non-zero status and one line '<program>: error: <cause>'
(the failing rank's); delassus on N ranks refuses what is not decomposed yet (FCLIB dumps) with
one line instead of running N copies."""
import os
import shutil
import subprocess
import time

import harness

ap = harness.mpi_parser("--fail-fast")
SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CASE = os.path.join(SRC, "cases", "verification", "collision.yaml")
# Generous against load on a shared machine, far below "waits forever": a rank failing alone
# aborts the job about 5 s after its error.
PROMPT = 90


def run(label, argv, *needles, status_zero=False, out=None):
    a = harness.TestCase.args
    n = a.ranks
    t0 = time.time()
    # -q: Open MPI's own notices about non-zero exits and MPI_Abort would add lines to stderr.
    try:
        p = subprocess.run([a.mpiexec, "-q", "-n", str(n), *argv], capture_output=True, text=True, timeout=PROMPT)
        rc, err = p.returncode, p.stderr
    except subprocess.TimeoutExpired as e:
        rc, err = None, (e.stderr or b"").decode() if isinstance(e.stderr, bytes) else (e.stderr or "")
    secs = time.time() - t0
    lines = [l for l in err.splitlines() if l.strip()]
    problems = []
    if rc is None:
        problems.append("still running after %d s (a rank left waiting)" % PROMPT)
    elif status_zero and rc != 0:
        problems.append("exit status %d, expected 0" % rc)
    elif not status_zero and rc == 0:
        problems.append("exit status 0")
    if status_zero:
        if lines:
            problems.append("unexpected stderr: %r" % lines)
    else:
        if len(lines) != 1 or ": error: " not in lines[0]:
            problems.append("expected one '<program>: error: ...' line on stderr, got %r" % lines)
        problems += ["message lacks %r" % s for s in needles if not lines or s not in lines[0]]
    if out and os.path.isdir(out) and os.listdir(out):
        problems.append("left files behind in %s: %s" % (out, os.listdir(out)))
    harness.check(not problems, "-n %d %s (%.1f s, exit %s) -> %s%s" % (
        n, label, secs, rc, lines[0] if lines else "(no message)", "".join("\n       " + q for q in problems)))


class FailFast(harness.TestCase):
    def test_fail_fast(self):
        a = self.args
        n = a.ranks
        shutil.rmtree(a.out, ignore_errors=True)
        os.makedirs(a.out)
        run("no error", [a.fail_fast, "ok"], status_zero=True)
        run("the same error on every rank", [a.fail_fast, "collective"], "fail_fast: error: collective failure on %d ranks" % n)
        for r in sorted({0, n - 1}):
            run("an error on rank %d alone, the others in a barrier" % r, [a.fail_fast, "local", str(r)],
                "fail_fast: error: local failure on rank %d" % r)
        out = os.path.join(a.out, "run")
        run("delassus with a misspelled option", [a.delassus, "-options_file_yaml", CASE, "-fc_rtoll", "1e-8",
                                                  "-output_dir", out], "delassus: error: unused option", "-fc_rtoll", out=out)
        run("delassus with a missing case file", [a.delassus, "-options_file_yaml", os.path.join(a.out, "nope.yaml"),
                                                  "-output_dir", out], "delassus: error: cannot open case file", out=out)
        run("delassus with FCLIB dumps on %d ranks" % n, [a.delassus, "-options_file_yaml", CASE, "-fc_type", "apgd", "-fc_dump_every", "1",
                                                          "-output_dir", out],
            "delassus: error: on %d ranks: FCLIB dumps (-fc_dump_*) are not decomposed over ranks yet" % n, out=out)


if __name__ == "__main__":
    harness.main(ap)
