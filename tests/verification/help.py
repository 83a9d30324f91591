#!/usr/bin/python3
"""-help prints every option of the programs, those of the case given and of the solver, and
exits 0 before any work (no output directory or file); deprecated option names still work,
with a warning, as the new ones."""
import os
import re
import subprocess
import tempfile

import harness
from harness import check

SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("DELASSUS_BINARY_DIR", os.path.join(SRC, "build"))
DEFAULT = os.path.abspath(os.path.join(SRC, "cases", "default.yaml"))
SOLVERS = ["admm", "apgd", "fallback", "newton_ac", "newton_fb", "nsgs", "pjacobi"]


def help_text(program, *args):
    """Runs `program args -help` in an empty directory; returns (exit status, stdout, files left)."""
    tmp = tempfile.mkdtemp(prefix="delassus-help-")
    p = subprocess.run([os.path.join(BIN, program), *args, "-help"], capture_output=True, text=True, cwd=tmp,
                       timeout=60)
    return p.returncode, p.stdout + p.stderr, os.listdir(tmp)


def option_line(text, name):
    m = re.search(r"^\s*%s\b.*$" % re.escape(name), text, re.M)
    return m.group(0) if m else ""


class Help(harness.TestCase):
    def test_delassus_lists_all_and_stops(self):
        rc, text, left = help_text("delassus", "-options_file_yaml", DEFAULT)
        check(rc == 0, f"delassus -help exits 0 (got {rc})")
        check(not left, f"delassus -help leaves nothing behind (left {left})")
        check(not re.search(r"^(split_bottom: \d+ grains|delassus: case )", text, re.M), "delassus -help runs no case")
        fc_type = option_line(text, "-fc_type")
        check(fc_type and all(s in fc_type for s in SOLVERS), f"-fc_type with every choice: {fc_type!r}")
        case_type = option_line(text, "-case_type")
        check(case_type and all(c in case_type for c in ("spheres", "packing", "split_bottom")),
              f"-case_type with its choices: {case_type!r}")
        for name in ("-piston_mass", "-sb_pressure", "-world_dt", "-run_steps", "-output_dir", "-checkpoint_dir",
                     "-fc_dump_steps", "-fc_shadow_types", "-fc_nsgs_omega", "-assemble_lowrank_min_contacts"):
            check(option_line(text, name), f"delassus -help lists {name}")

    def test_delassus_without_case_file(self):
        rc, text, left = help_text("delassus")
        check(rc == 0 and not left, f"delassus -help alone exits 0 ({rc}) and writes nothing ({left})")
        for name in ("-spheres_x", "-spheres_radius", "-planes_point", "-piston_z", "-piston_mass", "-world_gravity"):
            check(option_line(text, name), f"the spheres case's {name} listed")

    def test_through_a_pipe(self):
        p = subprocess.run(f"'{os.path.join(BIN, 'delassus')}' -options_file_yaml '{DEFAULT}' -help | head",
                           shell=True, capture_output=True, text=True, timeout=60, cwd=tempfile.mkdtemp())
        check(p.returncode == 0 and p.stdout.startswith("delassus:"), f"delassus -help | head exits 0 ({p.returncode})")

    def test_delassus_fc(self):
        rc, text, left = help_text("delassus-fc")
        check(rc == 0 and not left, f"delassus-fc -help exits 0 ({rc}) and writes nothing ({left})")
        fc_type = option_line(text, "-fc_type")
        check(fc_type and all(s in fc_type for s in SOLVERS), f"delassus-fc: -fc_type with every choice: {fc_type!r}")
        check(option_line(text, "-fc_file"), "delassus-fc -help lists -fc_file")

    def test_deprecated_names(self):
        rc, text, _ = help_text("delassus", "-options_file_yaml", DEFAULT, "-sb_piston_mass", "0.0125",
                                "-sb_rest_velocity", "3e-5", "-sb_gravity", "-sb_g", "9.5")
        check(rc == 0, f"deprecated names accepted (exit {rc})")
        for old, new, value in (("-sb_piston_mass", "-piston_mass", "0.0125"),
                                ("-sb_rest_velocity", "-sb_rest_piston_velocity", "3e-05"),
                                ("-sb_gravity", "-world_gravity", "-9.5")):
            check(re.search(r"%s.*deprecated" % re.escape(old), text), f"{old}: a deprecation warning")
            line = option_line(text, new)
            check(value in line.split(":")[0], f"{old} given becomes {new} {value}: {line!r}")


if __name__ == "__main__":
    harness.main()
