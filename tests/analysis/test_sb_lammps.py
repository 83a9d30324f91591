#!/usr/bin/python3
"""delassus_tools.sb.lammps (the LAMMPS side of tools/bench-shear) against closed forms, no LAMMPS
needed: the contact model gives the target overlap at the mean contact force and the chosen
restitution, the time step its fraction of the contact time; the data file holds the cell's
grains, glued halves and the piston's mass; the shear-zone fit recovers a known erf profile."""
import math
import os
import tempfile

import numpy as np

import harness
from harness import check
from delassus_tools.sb import lammps as L

CELL = dict(r_min=0.8e-3, r_max=1e-3, density=2400.0, pressure=500.0, gravity=0.0, g=9.81, lx=0.04, ly=0.0125,
            v_shear=0.007, mu=0.2, piston_mass=7.2e-5)


class ContactModel(harness.TestCase):
    def test_overlap_restitution_dt(self):
        m = L.contact_model(CELL, 0.02)
        r = 0.5 * (CELL["r_min"] + CELL["r_max"])
        d, R = L.OVERLAP * r, r / 2
        f = m["kn"] * math.sqrt(d * R) * d                      # LAMMPS' Hertz force at the target overlap
        check(abs(f / m["f_mean"] - 1) < 1e-12, f"Hertz force at {L.OVERLAP} R: {f:.4e} N = mean contact force")
        check(abs(m["f_mean"] - math.pi * (2 * r) ** 2 * 500 / (L.PHI * L.COORDINATION)) < 1e-15,
              f"mean contact force pi d^2 p / (phi Z) = {m['f_mean']:.4e} N")
        k = 1.5 * m["kn"] * math.sqrt(R * d)                     # dF/d(delta)
        meff = 0.5 * CELL["density"] * 4 / 3 * math.pi * r ** 3
        zeta = meff * m["gn"] * math.sqrt(d * R) / (2 * math.sqrt(meff * k))
        e = math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2))
        check(abs(e - L.RESTITUTION) < 1e-12, f"restitution of the damped contact {e:.6f}")
        mmin = 0.5 * CELL["density"] * 4 / 3 * math.pi * CELL["r_min"] ** 3
        check(abs(m["dt"] * L.STEPS_PER_CONTACT - math.pi * math.sqrt(mmin / k)) < 1e-18,
              f"dt {m['dt']:.3e} s = contact time / {L.STEPS_PER_CONTACT}")
        g = L.contact_model(dict(CELL, gravity=1.0, pressure=25.0), 0.02)
        check(abs(g["p_ref"] - (25 + 2400 * L.PHI * 9.81 * 0.01)) < 1e-9, f"with gravity p_ref {g['p_ref']:.1f} Pa")
        check(L.shear_steps(3, CELL, m["dt"], 20) % 20 == 0 and L.shear_steps(3, CELL, m["dt"], 20) * m["dt"]
              >= 3 * CELL["r_max"] / (2 * CELL["v_shear"]), "shear steps cover lambda 3, a multiple of 20")


class Cell(harness.TestCase):
    def test_data_file(self):
        x = np.array([[0.01, 0.001, 0.005], [0.03, 0.013, 0.006], [-0.0009, 0.002, 0.004], [0.041, 0.003, 0.002],
                      [0.015, 0.004, -0.0008], [0.025, 0.005, -0.0009]])
        rad = np.array([0.9e-3, 0.85e-3, 0.9e-3, 0.8e-3, 0.95e-3, 0.8e-3])
        kind = np.array([0, 0, 1, 1, 1, 1])
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "cell.data")
            box, pid = L.write_cell(path, x, rad, kind, 0.0197, CELL)
            rows = [l.split() for l in open(path).read().split("Atoms # sphere")[1].strip().splitlines()]
        a = np.array(rows, float)
        check(len(a) == 7 and pid == 7, "six spheres and the piston's marker")
        check(list(a[:6, 1].astype(int)) == [1, 1, 2, 3, 2, 3], "types: grains 1, glued left 2, glued right 3")
        check(np.allclose(a[:6, 2], 2 * rad) and np.all(a[:6, 3] == 2400), "diameters and density")
        check(abs(a[1, 5] - (0.013 - CELL["ly"])) < 1e-12, "y wrapped into [0, ly)")
        mp = a[6, 3] * math.pi / 6 * a[6, 2] ** 3
        check(a[6, 1] == 4 and abs(mp / CELL["piston_mass"] - 1) < 1e-9 and a[6, 6] == 0.0197,
              f"marker at the piston height with its mass {mp:.3e} kg")
        s = CELL["r_min"] + CELL["r_max"]
        check(box[:3] == (-s, CELL["lx"] + s, -s), "box faces on the back-stop planes")


class ShearZone(harness.TestCase):
    def test_erf_recovered(self):
        rng = np.random.default_rng(1)
        n = 20000
        x = rng.uniform(0, CELL["lx"], n)
        z = rng.uniform(0, 0.02, n)
        xc, W = 18.0, 4.0
        from scipy.special import erf
        vy = CELL["v_shear"] * erf((x / CELL["r_max"] - xc) / (math.sqrt(2) * W))
        zone = L.shear_zone(x, z, vy, CELL, 0.02)
        check(abs(zone["zone_x"] - xc) < 0.05 and abs(zone["zone_w"] / W - 1) < 0.03,
              f"erf fit over R_max bins: centre {zone['zone_x']:.3f} (18), width {zone['zone_w']:.3f} (4)")


if __name__ == "__main__":
    harness.main()
