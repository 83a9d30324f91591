"""The one harness of the Python tests: unittest.

A test script defines its tests as unittest.TestCase classes and ends with harness.main(parser):
the script's own options (the paths CTest passes) are parsed first, the rest goes to unittest
(test names, -v), so `script.py --delassus-fc EXE Class.test_x` runs one test.

check(cond, msg) is a soft check: printed as ok/FAIL and recorded as a subTest of the running
test, so one failing check does not hide the next and the test still fails. fail(msg) stops the
running test. Both act on the test that is running (set in TestCase.setUp), so helper functions
of a script can call them without carrying the test around."""
import argparse
import sys
import unittest

_running = None


class TestCase(unittest.TestCase):
    args = argparse.Namespace()  # the script's options, set by main()

    def setUp(self):
        global _running
        _running = self


def check(cond, msg):
    print(("ok   " if cond else "FAIL ") + msg, flush=True)
    with _running.subTest(msg):
        _running.assertTrue(cond, msg)
    return cond


def fail(msg):
    _running.fail(msg)


def paths_parser(*required):
    """The options CTest passes a test script: each name (e.g. "--delassus-fc") a required path."""
    ap = argparse.ArgumentParser()
    for name in required:
        ap.add_argument(name, required=True)
    return ap


def mpi_parser(*required):
    """The options CTest passes to a test of a program under mpiexec: --ranks, --mpiexec,
    --delassus, --out, and the scripts' own required paths (e.g. "--fail-fast")."""
    ap = paths_parser("--mpiexec", "--delassus", "--out", *required)
    ap.add_argument("--ranks", type=int, required=True)
    return ap


def main(parser=None):
    args, rest = (parser or argparse.ArgumentParser()).parse_known_args()
    TestCase.args = args
    unittest.main(module="__main__", argv=[sys.argv[0]] + rest, verbosity=2)
