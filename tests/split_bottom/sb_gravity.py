#!/usr/bin/python3
"""Gravity after compression (restart from the prepared tiny cell with -world_gravity 0,0,-9.81, p = 25 Pa):
at rest the bottom and side walls carry the piston load plus the weight of the grains exactly,
and during the shear on average (3%);
sigma_zz grows linearly with depth with the slope of the bulk weight, phi rho g."""
import os

import h5py
import numpy as np

import harness
from harness import check
from sbtest import PREP, TINY, WORK, run, timeseries


class Gravity(harness.TestCase):
    def test_gravity(self):
        d = os.path.join(WORK, "gravity")
        run(d, ["-options_file_yaml", TINY, "-checkpoint_restart", f"{PREP}/ckpt", "-output_dir", "out", "-world_gravity", "0,0,-9.81"])
        path = f"{d}/out/run.h5"
        ts = timeseries(path)
        lx, ly, p, g, rho = 0.016, 0.006, 25.0, 9.81, 2400.0
        with h5py.File(path, "r") as f:
            snap = f["snapshots/0"]
            mobile = snap["kind"][...] == 0
            M = (rho * 4 / 3 * np.pi * snap["radius"][...][mobile] ** 3).sum()
            W = p * lx * ly + M * g
            settle = ts["stage"] == 2
            check(settle.sum() > 0, f"{settle.sum()} settling steps with gravity")
            at_rest = np.nonzero(settle)[0][-50:]
            total = (ts["bottom_force"] + ts["side_force_z"])[at_rest].mean()
            check(abs(total / W - 1) < 0.01, f"at rest: bottom + side walls {total:.5g} N = F_pist + M g = {W:.5g} N within 1%")
            sh = ts["stage"] >= 3
            fb, fs = ts["bottom_force"][sh].mean(), ts["side_force_z"][sh].mean()
            check(abs((fb + fs) / W - 1) < 0.03, f"shear: bottom {fb:.5g} N + side walls {fs:.5g} N vs F_pist + M g "
                  f"{W:.5g} N ({100 * ((fb + fs) / W - 1):+.1f}%); bottom alone {100 * (fb / W - 1):+.1f}%")
            fg = f["fields"]
            w = fg["window_0"]
            z, H = fg["z"][...], w.attrs["H"]
            szz = w["sigma"][..., 2, 2].mean(axis=1)
            phi = w["mass"][...].sum(axis=1) / (rho * lx * ly * (z[1] - z[0]))
            inner = (z > 2e-3) & (z < H - 2e-3)
            slope = -np.polyfit(z[inner], szz[inner], 1)[0]
            expect = phi[inner].mean() * rho * g
            print("sigma_zz(z) [Pa]:", np.round(szz, 1))
            check(abs(slope / expect - 1) < 0.3, f"d sigma_zz / d depth {slope:.0f} Pa/m vs phi rho g {expect:.0f} Pa/m")
            check(int(fg.attrs["gravity"]) == 1 and fg.attrs["pressure"] == p, "/fields: gravity 1, pressure 25")


if __name__ == "__main__":
    harness.main()
