#!/usr/bin/python3
"""Bad input stops delassus with a message naming the cause, a non-zero exit, and no output
file that looks complete (no run.h5; the partial run.h5.part is removed)."""
import os
import subprocess
import tempfile

import harness

SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("DELASSUS_BINARY_DIR", os.path.join(SRC, "build"))
BASE = os.path.join(SRC, "cases", "verification", "collision.yaml")


def expect_error(label, args, *needles, files=None):
    tmp = tempfile.mkdtemp(prefix="delassus-bad-")
    for name, text in (files or {}).items():
        with open(os.path.join(tmp, name), "w") as f:
            f.write(text)
    out = os.path.join(tmp, "out")
    args = [a.replace("@TMP", tmp) for a in args]
    p = subprocess.run([os.path.join(BIN, "delassus"), *args, "-output_dir", out], capture_output=True, text=True,
                       cwd=tmp)
    msg = p.stderr.strip()
    problems = []
    if p.returncode == 0:
        problems.append("exit status 0")
    if len(msg.splitlines()) != 1 or "error:" not in msg:
        problems.append("expected one 'delassus: error: ...' line on stderr")
    problems += ["message lacks %r" % n for n in needles if n not in msg]
    left = os.listdir(out) if os.path.isdir(out) else []
    if left:
        problems.append("left files behind: %s" % left)
    harness.check(not problems, "%s -> %s%s" % (label, msg or "(no message)", "".join("\n       " + q for q in problems)))


SPHERE = "case_type: spheres\nspheres:\n  x: 0,0,0\n  radius: 1e-3\nrun:\n  steps: 3\n"


class BadInput(harness.TestCase):
    def test_bad_input(self):
        expect_error("missing case file", ["-options_file_yaml", "@TMP/nope.yaml"], "cannot open case file", "nope.yaml")
        expect_error("malformed case file", ["-options_file_yaml", "@TMP/bad.yaml"], "bad.yaml:4:", "malformed YAML",
                     files={"bad.yaml": "case_type: spheres\nworld:\n  dt: 1e-3\n   gravity: 0,0,-9.81\n"})
        expect_error("case file that is not a mapping", ["-options_file_yaml", "@TMP/list.yaml"], "list.yaml:1:",
                     "expected a mapping", files={"list.yaml": "- a\n- b\n"})
        expect_error("misspelled option in the case file", ["-options_file_yaml", "@TMP/typo.yaml"],
                     "unused option", "-world_dtt", "typo.yaml:8", files={"typo.yaml": SPHERE + "world:\n  dtt: 1e-3\n"})
        expect_error("unknown option on the command line", ["-options_file_yaml", BASE, "-fc_rtoll", "1e-8"],
                     "unused option", "-fc_rtoll")
        expect_error("unknown solver type", ["-options_file_yaml", BASE, "-fc_type", "nsgss"], "nsgss", "known:")
        expect_error("unknown case type", ["-options_file_yaml", BASE, "-case_type", "sphers"], "sphers", "known:")
        expect_error("non-positive dt", ["-options_file_yaml", BASE, "-world_dt", "0"], "-world_dt must be positive")
        expect_error("non-positive radius", ["-options_file_yaml", BASE, "-spheres_radius", "1e-3,-1e-3"], "radius",
                     "sphere 1")
        expect_error("negative friction (spheres)", ["-options_file_yaml", BASE, "-world_mu", "-0.1"], "-world_mu", ">= 0")
        expect_error("negative friction (plane)", ["-options_file_yaml", BASE, "-planes_point", "0,0,-2e-3",
                                                   "-planes_normal", "0,0,1", "-planes_mu", "-0.2"], "-planes_mu", "< 0")
        expect_error("overlapping spheres", ["-options_file_yaml", BASE, "-spheres_x", "0,0,0,1.5e-3,0,0"],
                     "sphere 0 and sphere 1 overlap", "radii")
        expect_error("list of the wrong length", ["-options_file_yaml", BASE, "-spheres_v", "1,2,3,4"], "-spheres_v",
                     "multiple of 3")
        expect_error("a run without an end", ["-options_file_yaml", BASE, "-run_steps", "-1"], "no end")
        # Gravity so strong that the velocity overflows in the first step: the NaN/Inf check names it
        # (with the time-step guard off, which would stop dt = 100 s first).
        expect_error("non-finite state during the run", ["-options_file_yaml", BASE, "-world_gravity", "0,0,-1e307",
                                                         "-world_dt", "100", "-world_guard_mobile_fraction", "0"],
                     "non-finite", "sphere 0", "step")


if __name__ == "__main__":
    harness.main()
