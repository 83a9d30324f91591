"""A list of named checks for test scripts: each prints ok/FAIL; finish() exits 1 if any failed."""
import sys


class Checks:
    def __init__(self):
        self.failed = []

    def __call__(self, cond, msg):
        print(("ok   " if cond else "FAIL ") + msg)
        if not cond:
            self.failed.append(msg)
        return cond

    def finish(self):
        if self.failed:
            print(f"{len(self.failed)} check(s) failed:\n  " + "\n  ".join(self.failed))
            sys.exit(1)
        print("OK")
