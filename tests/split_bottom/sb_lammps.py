#!/usr/bin/python3
"""bench/lammps/split_bottom.in (tools/bench-shear's peer run) on the tiny cell, when LAMMPS (`lmp`,
tools/install-deps --bench) is installed; skipped otherwise, since CI does not need it. From the
prepared tiny cell (fixture sb_prepared) and the parameters of its delassus shear (sb_sheared):
  - the settle stage comes to rest (the delassus bounds on the r.m.s. grain and piston speeds);
  - over a shear of lambda 0.2 the piston's mean contact force is its load p lx ly (5%), the
    piston height stays within 1% of delassus', the mean grain overlap is the deck's target
    (within a factor 2), and the glued grains moved by exactly -/+ v_shear t along y."""
import os
import shutil
import subprocess
import unittest

import numpy as np

import harness
from harness import check, fail
from sbtest import PREP, WORK
from delassus_tools.sb import lammps as L


@unittest.skipIf(shutil.which("lmp") is None, "no LAMMPS (lmp); tools/install-deps --bench installs it")
class LammpsDeck(harness.TestCase):
    def test_tiny_cell(self):
        prep_h5, shear_h5 = os.path.join(PREP, "out", "run.h5"), os.path.join(WORK, "shear", "out", "run.h5")
        w = os.path.join(WORK, "lammps")
        shutil.rmtree(w, ignore_errors=True)
        env = dict(os.environ, OMP_NUM_THREADS="1")
        for mode, lam in (("prepare", 0.0), ("shear", 0.2)):
            cmd, m, nsteps = L.deck_command("lmp", w, mode, prep_h5, shear_h5, lam)
            p = subprocess.run(cmd, capture_output=True, text=True, env=env)
            if p.returncode:
                fail(f"lmp {mode}: exit {p.returncode}: {open(os.path.join(w, mode + '.log')).read()[-2000:]}")
        log = open(os.path.join(w, "prepare.log")).read()
        check("bench-lammps: at rest after" in log and os.path.exists(os.path.join(w, "prep.restart")),
              "the settle stage came to rest and wrote its restart")
        th = L.read_thermo(os.path.join(w, "shear.log"))
        F = m["pressure"] * m["lx"] * m["ly"]
        f = -float(np.mean(th["lid_force"][1:]))
        check(abs(f / F - 1) < 0.05, f"mean piston contact force {f:.4g} N, load {F:.4g} N")
        _, _, _, z_delassus = L.last_snapshot(prep_h5)
        H = float(np.mean(th["piston_z"]))
        check(abs(H / z_delassus - 1) < 0.01, f"piston height {H:.5g} m, delassus' {z_delassus:.5g} m")
        s = L.sanity(w, m)
        check(0.5 < s["overlap_mean"] / L.OVERLAP < 2, f"mean overlap {s['overlap_mean']:.2e} R (target {L.OVERLAP})")
        a = L.read_dump(os.path.join(w, "atoms.dump"))
        rows = np.array([l.split() for l in open(os.path.join(w, "cell.data")).read().split("Atoms # sphere")[1]
                         .strip().splitlines()], float)
        y0 = dict(zip(rows[:, 0].astype(int), rows[:, 5]))
        t = nsteps * m["dt"]
        worst = 0.0
        for typ, sign in ((L.LEFT, -1), (L.RIGHT, 1)):
            sel = a["type"] == typ
            dy = a["y"][sel] - np.array([y0[i] for i in a["id"][sel].astype(int)]) - sign * m["v_shear"] * t
            dy -= m["ly"] * np.round(dy / m["ly"])
            worst = max(worst, float(np.abs(dy).max()))
        check(worst < 1e-9, f"glued grains moved by -/+ v_shear t = {m['v_shear'] * t:.3e} m (deviation {worst:.1e} m)")


if __name__ == "__main__":
    harness.main()
