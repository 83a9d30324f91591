#!/usr/bin/python3
"""The study tools: fc-compare (Markdown/CSV tables, performance profiles, matrix rows) and
fc-history (PNG from runs, from -fc_history_file CSVs and from -fc_monitor logs), on a few
small FCLIB files with nsgs; numbers cross-checked against a direct delassus-fc run, the
Siconos README and a hand-computed performance profile."""
import csv
import os
import re
import shutil
import subprocess

import numpy as np

from delassus_tools import fc
import harness
from harness import check
from matrix_table import read_table

def png_ok(path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    if not os.path.exists(path):
        return False
    with open(path, "rb") as f:
        if f.read(8) != b"\x89PNG\r\n\x1a\n":
            return False
    img = mpimg.imread(path)
    # Not blank: more than a handful of distinct colours.
    return img.shape[0] > 300 and img.shape[1] > 400 and len(np.unique(img.reshape(-1, img.shape[2]), axis=0)) > 20


def markdown_rows(text, section):
    """Rows (lists of cells) of the Markdown table under '### section'."""
    lines = text.split(f"### {section}")[1].split("###")[0].strip().splitlines()
    rows = [[c.strip() for c in l.strip().strip("|").split("|")] for l in lines if l.startswith("|")]
    return rows[0], rows[2:]


def study_tools(a):
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    names = ["Rover1039", "NESpheres_10_1", "OneObject-i1028-138"]
    files = [os.path.join(a.fclib_dir, n + ".hdf5") for n in names]
    readme = os.path.join(a.fclib_dir, "README.md")
    env = dict(os.environ, **fc.run.MPI_ENV)

    # Dolan-More profile by hand: A solves p1 best, p2 in 2x, not p3; B: 2x, best, the only one on p3.
    taus, rho = fc.study.performance_profile({"A": [1, 2, None], "B": [2, 1, 4]})
    at = lambda s, t: rho[s][np.searchsorted(taus, t, side="right") - 1]
    check(abs(at("A", 1) - 1 / 3) < 1e-12 and abs(at("A", 2) - 2 / 3) < 1e-12 and abs(at("A", 100) - 2 / 3) < 1e-12,
          "profile of A: 1/3 at tau 1, 2/3 from tau 2 on")
    check(abs(at("B", 1) - 2 / 3) < 1e-12 and abs(at("B", 2) - 1) < 1e-12, "profile of B: 2/3 at tau 1, 1 at tau 2")
    ref, cols = fc.study.read_siconos_reference(readme)
    check(ref["KaplasTower-i1061-4"]["NSGS"] == 1056 and ref["BoxesStack1-i100000-32"]["NSGS"] is None
          and cols[:2] == ["NSGS", "NSN_AC"] and len(ref) == 20, "Siconos reference read from the README")

    prefix = os.path.join(a.out, "cmp")
    p = subprocess.run([os.path.join(a.tools, "fc-compare"), "--solver", "nsgs", "--solver",
                        "nsgs -fc_nsgs_order reverse", "--label", "nsgs", "--label", "nsgs-reverse", *files,
                        "--reference", readme, "--out", prefix, "--delassus-fc", a.delassus_fc,
                        "--matrix-rows", prefix + "-rows.csv"], capture_output=True, text=True, env=env, timeout=200)
    print(p.stdout[-1000:], p.stderr[-2000:])
    check(p.returncode == 0, "fc-compare runs")
    direct, _, _, _ = fc.run.run(a.delassus_fc, files, ["-fc_rtol", "1e-8", "-fc_residual", "siconos",
                                                        "-fc_max_it", "10000"])
    it_direct = {os.path.splitext(os.path.basename(j["file"]))[0]: j["iterations"] for j in direct}
    with open(prefix + ".md") as f:
        md = f.read()
    with open(os.path.join(os.environ["DELASSUS_BINARY_DIR"], "generated", "app", "build_info.hpp")) as f:
        commit = re.search(r'DELASSUS_GIT_COMMIT "(.*)"', f.read()).group(1)
    check(f"delassus-fc at commit `{commit}`" in md and "nsgs-reverse = `nsgs -fc_nsgs_order reverse`" in md,
          f"the report names delassus-fc's commit {commit} and each solver")
    header, rows = markdown_rows(md, "Iterations")
    check(header[:4] == ["problem", "contacts", "nsgs", "nsgs-reverse"] and "Siconos NSGS" in header,
          f"Markdown header {header}")
    check(sorted(r[0] for r in rows) == sorted(names), "one Markdown row per problem")
    for r in rows:
        check(int(r[2]) == it_direct[r[0]], f"{r[0]}: table {r[2]} iterations = delassus-fc's {it_direct[r[0]]}")
        sic = ref[r[0]]["NSGS"]
        check(r[header.index("Siconos NSGS")] == str(sic), f"{r[0]}: Siconos NSGS {sic} beside it")
    _, srows = markdown_rows(md, "Seconds")
    check(all(float(c) > 0 for r in srows for c in r[2:4]), "seconds table parses, positive")
    with open(prefix + ".csv") as f:
        crows = list(csv.DictReader(f))
    check(len(crows) == 6 and all(c["converged"] == "1" and float(c["residual_siconos"]) <= 1e-8 for c in crows),
          "CSV: 2 solvers x 3 problems, converged, residual <= 1e-8")
    check(all(int(c["iterations"]) == it_direct[c["problem"]] for c in crows if c["solver"] == "nsgs"),
          "CSV iterations = delassus-fc's")
    check(png_ok(prefix + "-profile.png") and png_ok(prefix + "-profile-iterations.png"), "profile PNGs drawn")
    mrows = read_table(prefix + "-rows.csv")
    check(len(mrows) == 6 and {r["expect"] for r in mrows} == {"converges"}
          and {r["options"] for r in mrows} == {"", "-fc_nsgs_order reverse"}, "matrix rows parse as expected.csv rows")

    # fc-history three ways.
    hist = os.path.join(a.out, "hist")
    fh = [os.path.join(a.tools, "fc-history")]
    p = subprocess.run(fh + [files[2], "--solver", "nsgs", "--solver", "pjacobi", "--out", hist + "-run.png",
                             "--delassus-fc", a.delassus_fc, "--rtol", "1e-9"], capture_output=True, text=True,
                       env=env, timeout=200)
    check(p.returncode == 0 and png_ok(hist + "-run.png"), "fc-history from runs")
    res, out, _, _ = fc.run.run(a.delassus_fc, [files[2]], ["-fc_rtol", "1e-9", "-fc_monitor", "-fc_history_file",
                                                            hist + ".csv"])
    log = hist + ".log"
    with open(log, "w") as f:
        f.write(out)
    mon = fc.run.parse_monitor(out)
    check(len(mon) == 1 and mon[0][-1][0] == res[0]["iterations"], "monitor lines parsed to the last iteration")
    p = subprocess.run(fh + ["--history", hist + ".csv", "--monitor", log, "--label", "csv", "--label", "log",
                             "--out", hist + "-files.png"], capture_output=True, text=True, env=env, timeout=100)
    check(p.returncode == 0 and png_ok(hist + "-files.png"), "fc-history from a history CSV and a monitor log")


class StudyTools(harness.TestCase):
    def test_fc_compare_and_fc_history(self):
        study_tools(self.args)


if __name__ == "__main__":
    harness.main(harness.paths_parser("--delassus-fc", "--fclib-dir", "--tools", "--out"))
