#!/usr/bin/python3
"""Every #include "..." of the C++ sources points down the layers of CMakeLists.txt.

    solvers (+ fclib)  <-  engine  <-  io  <-  cases  <-  run  <-  apps/delassus
    solvers, app       <-  fctool  <-  apps/delassus-fc

Fails naming each include that points sideways or up (e.g. the engine including io/)."""
import argparse
import pathlib
import re

import harness

# layer -> the layers it may include (itself included)
ALLOWED = {
    "solvers": {"solvers"},
    "app": {"app", "solvers"},  # solvers/petsc_compat.hpp only, in practice
    "engine": {"engine", "solvers"},
    "io": {"io", "engine", "solvers"},
    "cases": {"cases", "io", "engine", "solvers"},
    "run": {"run", "cases", "io", "engine", "solvers", "app"},
    "fctool": {"fctool", "solvers", "app"},
}


def layer_of_file(path, root):
    rel = path.relative_to(root).parts
    if rel[0] == "solvers":
        return "solvers"
    if rel[0] == "src":
        return rel[1]
    return None


def layer_of_include(inc):
    head = inc.split("/")[0]
    return head if head in ALLOWED else None


def wrong_includes(root):
    bad, seen = [], 0
    for path in sorted(list(root.glob("solvers/**/*.[ch]pp")) + list(root.glob("src/**/*.[ch]pp"))):
        layer = layer_of_file(path, root)
        if layer not in ALLOWED:
            bad.append(f"{path.relative_to(root)}: folder '{layer}' is not a known layer")
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = re.match(r'\s*#\s*include\s+"([^"]+)"', line)
            if not m:
                continue
            seen += 1
            target = layer_of_include(m.group(1))
            if target is None:
                bad.append(f"{path.relative_to(root)}:{n}: include \"{m.group(1)}\" is not by layer path")
            elif target not in ALLOWED[layer]:
                bad.append(f"{path.relative_to(root)}:{n}: {layer} includes {m.group(1)} ({target} is not below {layer})")
    if seen < 100:
        bad.append(f"only {seen} includes found under {root}: wrong root?")
    for b in bad:
        print(b)
    print(f"{seen} includes checked, {len(bad)} pointing the wrong way")
    return bad


class Layers(harness.TestCase):
    def test_includes_point_down(self):
        self.assertEqual(wrong_includes(pathlib.Path(self.args.root)), [])


def options():
    ap = argparse.ArgumentParser()
    ap.add_argument("root", nargs="?", default=str(pathlib.Path(__file__).parents[2]), help="source tree")
    return ap


if __name__ == "__main__":
    harness.main(options())
