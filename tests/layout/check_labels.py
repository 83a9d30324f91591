#!/usr/bin/python3
"""The labels unit, system, matrix and mpi partition the CTest suite: every test carries exactly
one of them (the delassus_test() helper refuses others, this also covers discovered GoogleTest
cases), so `ctest -L unit`, `-L system`, `-L matrix` and `-L mpi` together run each test once.
What ctest selects is checked too: it adds the fixture set-ups a selected test requires, so a test
of one label that needs another label's fixture would run that one twice."""
import argparse
import collections
import json
import subprocess

import harness

LABELS = ("unit", "system", "matrix", "mpi")


def suite(ctest, build, *select):
    """(name, labels) of every test of the configured suite (or of what `select` picks, e.g.
    "-L", "^mpi$"), from ctest's own listing."""
    p = subprocess.run([ctest, "-N", "--show-only=json-v1", *select], cwd=build, capture_output=True, text=True, timeout=600)
    if p.returncode:
        harness.fail(f"{ctest} -N --show-only=json-v1 in {build} exited with {p.returncode}:\n{p.stderr[-2000:]}")
    tests = json.loads(p.stdout)["tests"]
    return [(t["name"], next((q["value"] for q in t.get("properties", []) if q["name"] == "LABELS"), []))
            for t in tests]


class Labels(harness.TestCase):
    def test_labels_partition_the_suite(self):
        tests = suite(self.args.ctest, self.args.build)
        count = collections.Counter(l for _, ls in tests for l in ls if l in LABELS)
        print(f"{len(tests)} tests: " + ", ".join(f"{count[l]} {l}" for l in LABELS))
        self.assertGreater(len(tests), 100, "the suite looks unconfigured")
        wrong = [f"{n}: {ls}" for n, ls in tests if len(ls) != 1 or ls[0] not in LABELS]
        self.assertEqual(wrong, [], "tests without exactly one of " + "/".join(LABELS))
        self.assertEqual(sum(count.values()), len(tests))
        self.assertTrue(all(count[l] for l in LABELS), f"a label selects nothing: {dict(count)}")
        for l in LABELS:
            picked = suite(self.args.ctest, self.args.build, "-L", f"^{l}$")
            other = [f"{n}: {ls}" for n, ls in picked if l not in ls]
            self.assertEqual(other, [], f"ctest -L {l} also runs (fixtures of its tests)")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--ctest", required=True)
    ap.add_argument("--build", required=True)
    harness.main(ap)
