#!/usr/bin/python3
"""The run file records how it was made (read with h5dump -a, as a user would): the sheared tiny
cell of sb_shear continues the prepared cell of sb_prepare, so its file holds two run records,
the preparation's and the shear's (appended, not replaced), each with the commit and build type
of this build, PETSc's and HDF5's versions and the options given; and a stage record wherever
the stage, dt or solver settings changed, with the solver, dt and tolerances of tiny.yaml and
the -fc_view text, at the very steps where /timeseries/stage changes."""
import os
import re
import subprocess

import h5py
import numpy as np

import harness
from harness import check
from sbtest import BIN, WORK


# /timeseries/stage numbers (src/cases/split_bottom/case_split_bottom.cpp, StageName).
STAGES = {0: "gas", 1: "compress", 2: "settle", 3: "preshear", 4: "measure", 5: "done"}


def h5attr(path, obj, name):
    """One attribute as h5dump -a prints it (the value after '(0): ', strings unquoted)."""
    p = subprocess.run(["h5dump", "-a", f"{obj}/{name}" if obj != "/" else f"/{name}", path],
                       capture_output=True, text=True, timeout=60)
    m = re.search(r"\(0\): (.*?)\s*\n\s*}", p.stdout, re.S)
    if p.returncode or not m:
        harness.fail(f"h5dump -a {obj}/{name} {path}: exit {p.returncode}\n{p.stdout[-500:]}{p.stderr[-500:]}")
    v = m.group(1).strip()
    return v[1:-1] if v.startswith('"') else v


def build_info():
    with open(os.path.join(BIN, "generated", "app", "build_info.hpp")) as f:
        return dict(re.findall(r'#define DELASSUS_(\w+) "(.*)"', f.read()))


class Provenance(harness.TestCase):
    def test_records_of_the_sheared_cell(self):
        path = os.path.join(WORK, "shear", "out", "run.h5")
        info = build_info()
        check(h5attr(path, "/", "schema_version") == "2", "root attribute schema_version = 2")
        with h5py.File(path, "r") as f:
            runs = sorted(f["provenance"].keys())
            stages = {r: sorted(f["provenance"][r].keys(), key=lambda s: int(s.split("_")[1])) for r in runs}
            ts_step, ts_stage = f["timeseries/step"][:], f["timeseries/stage"][:]
            fields_dt = float(f["fields"].attrs["dt"])
        check(runs == ["run_0", "run_1"], f"two run records, the preparation's and the shear's: {runs}")
        for r in runs:
            g = f"/provenance/{r}"
            check(h5attr(path, g, "git_commit") == info["GIT_COMMIT"], f"{r}: git_commit {info['GIT_COMMIT']}")
            check(h5attr(path, g, "build_type") == info["BUILD_TYPE"], f"{r}: build_type {info['BUILD_TYPE']}")
            check("3." in h5attr(path, g, "petsc_version") and h5attr(path, g, "hdf5_version").startswith("1."),
                  f"{r}: PETSc and HDF5 versions")
        opts = [h5attr(path, f"/provenance/{r}", "options") for r in runs]
        check("-sb_stop_after prepared" in opts[0] and "-output_snapshot_every 60" not in opts[0],
              "run_0 has the preparation's options")
        check("-output_snapshot_every 60" in opts[1] and "-sb_stop_after" not in opts[1],
              "run_1 has the shear's options")
        starts, names = [], []
        for r in runs:
            for s in stages[r]:
                g = f"/provenance/{r}/{s}"
                step = int(h5attr(path, g, "step"))
                typ, dt = h5attr(path, g, "fc_type"), float(h5attr(path, g, "dt"))
                rtol, max_it = float(h5attr(path, g, "fc_rtol")), int(h5attr(path, g, "fc_max_it"))
                atol, view = float(h5attr(path, g, "fc_atol")), h5attr(path, g, "fc_view")
                names.append(h5attr(path, g, "stage"))
                check(typ == "nsgs" and rtol == 1e-5 and max_it == 2000 and atol > 0,
                      f"{r}/{s} ({h5attr(path, g, 'stage')}, from step {step}): solver {typ} rtol {rtol:g} "
                      f"atol {atol:g} max_it {max_it}: tiny.yaml's, -fc_atol per stage")
                check(dt == 5e-4, f"{r}/{s}: dt {dt:g} s (tiny.yaml)")
                check("type nsgs" in view and f"rtol {rtol:g} atol {atol:g} max_it {max_it}" in view,
                      f"{r}/{s}: the -fc_view text says the same")
                starts.append(step)
        changes = [int(ts_step[0])] + [int(ts_step[k]) for k in np.nonzero(np.diff(ts_stage))[0] + 1]
        check(set(changes) <= set(starts), f"a stage record at every change of /timeseries/stage {changes} "
              f"(records from {starts})")
        check(fields_dt == 5e-4, "the shear's dt is /fields' dt")
        seen = [int(v) for k, v in enumerate(ts_stage) if k == 0 or v != ts_stage[k - 1]]
        want = [STAGES[v] for v in seen]
        check(names == want, f"one record per stage the run went through ({want}): {names}")


if __name__ == "__main__":
    harness.main()
