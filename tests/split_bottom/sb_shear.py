#!/usr/bin/python3
"""Shears the prepared tiny cell (restart from the sb_prepare checkpoint) and checks:
  - glued grains move exactly as prescribed: -v_shear e_y left of lx/2, +v_shear e_y right of it;
  - the normal force on the bottom and the vertical force on the rough side walls together
    balance F_pist = p lx ly (mean over the shear, 3%); the walls' share stays within the
    Coulomb bound mu x their normal force (in this narrow cell they carry up to ~15%, so the
    bottom alone is not within a few per cent of F_pist; it is printed);
  - v_y(x) (window mean over z, mass weighted) is antisymmetric about lx/2: the antisymmetric part
    dominates, and the grains at the walls follow the walls;
  - the stress from the impulses balances the boundary forces: the volume mean of sigma_zz times
    lx ly lies between the bottom's and the piston's force (3% margin) and within 5% of their mean
    (the walls take the load off gradually with depth)."""
import os

import h5py
import numpy as np

import harness
from harness import check
from sbtest import PREP, TINY, WORK, run, timeseries


class Shear(harness.TestCase):
    def test_shear(self):
        d = os.path.join(WORK, "shear")
        _, log = run(d, ["-options_file_yaml", TINY, "-checkpoint_restart", f"{PREP}/ckpt", "-output_dir", "out",
                         "-output_snapshot_every", "60", "-run_progress_seconds", "1e-9"])
        # a progress line every step: from the shear's second on, each tells the time left (from lambda)
        lines = [l for l in log.splitlines() if l.startswith("step ") and "[done]" not in l]
        check(len(lines) > 300 and all(", left " in l for l in lines[1:]) and ", left " not in lines[0],
              f"{len(lines)} progress lines, the time left in all but the first: {lines[:2]} ... {lines[-1:]}")
        path = f"{d}/out/run.h5"
        ts = timeseries(path)
        lx, ly, p, v = 0.016, 0.006, 500.0, 0.007
        F = p * lx * ly
        sh = ts["stage"] >= 3
        check(sh.sum() > 300, f"{sh.sum()} shear steps")
        with h5py.File(path, "r") as f:
            t_shear = ts["t"][sh][0] - (ts["t"][1] - ts["t"][0])
            snaps = sorted((g for g in f["snapshots"].values() if g.attrs["t"] > t_shear + 1e-12), key=lambda g: g.attrs["t"])
            check(len(snaps) >= 2, f"{len(snaps)} snapshots during the shear")
            a, b = snaps[0], snaps[-1]
            kind = a["kind"][...]
            glued = kind == 1
            xa, xb = a["x"][...][glued], b["x"][...][glued]
            dt_snap = b.attrs["t"] - a.attrs["t"]
            sign = np.where(xa[:, 0] < lx / 2, -1.0, 1.0)
            dy = xb[:, 1] - xa[:, 1] - sign * v * dt_snap
            dy -= ly * np.round(dy / ly)
            err = max(np.abs(dy).max(), np.abs(xb[:, [0, 2]] - xa[:, [0, 2]]).max())
            check(err < 1e-12, f"{glued.sum()} glued grains moved by -/+ v_shear t along y over {dt_snap:.4f} s "
                  f"(largest deviation {err:.2e} m)")
            check((sign < 0).sum() == (sign > 0).sum(), "as many glued grains left as right of the split")
            va, vb = a["v"][...][glued], b["v"][...][glued]
            check(np.allclose(vb, np.stack([0 * sign, sign * v, 0 * sign], 1), atol=1e-15), "glued grains carry v = -/+ v_shear e_y")

            fb, fs, fn = (ts[k][sh].mean() for k in ("bottom_force", "side_force_z", "side_force_n"))
            check(abs((fb + fs) / F - 1) < 0.03, f"shear: bottom {fb:.5g} N + side walls {fs:.5g} N = {fb + fs:.5g} N vs "
                  f"F_pist {F:.5g} N ({100 * ((fb + fs) / F - 1):+.1f}%); bottom alone {100 * (fb / F - 1):+.1f}%")
            check(abs(fs) <= 0.2 * fn, f"walls' vertical force {fs:.4g} N within mu x their normal force {0.2 * fn:.4g} N")

            fg = f["fields"]
            w = fg["window_0"]
            vy, m = w["v"][..., 1], w["mass"][...]
            prof = np.nansum(vy * m, axis=0) / m.sum(axis=0) / v
            anti, sym = 0.5 * (prof - prof[::-1]), 0.5 * (prof + prof[::-1])
            ra, rs = np.sqrt(np.mean(anti ** 2)), np.sqrt(np.mean(sym ** 2))
            print("v_y(x)/v_shear:", np.round(prof, 2))
            check(ra > 3 * rs, f"v_y(x) antisymmetric about lx/2: r.m.s. antisymmetric part {ra:.3f}, symmetric {rs:.3f}")
            check(prof[0] < -0.5 and prof[-1] > 0.5, f"grains at the walls follow them: v_y {prof[0]:.2f} / {prof[-1]:.2f}")
            s, V, H = w["sigma"][...], w.attrs["cell_volume"], w.attrs["H"]
            # volume mean of sigma_zz over 0 < z < H times lx ly (the rows below z = 0 hold
            # the branches into the rough bottom)
            Fs = s[fg["z"][...] > 0, :, 2, 2].sum() * V / H
            check(fb - 0.03 * F <= Fs <= F * 1.03 and abs(Fs - 0.5 * (F + fb)) < 0.05 * F,
                  f"volume mean of sigma_zz x lx ly {Fs:.5g} N between the bottom's {fb:.5g} N and the piston's {F:.5g} N "
                  f"(mean of both {0.5 * (F + fb):.5g} N)")
            check(abs(w["sigma_kinetic"][..., 2, 2].sum() * V / (lx * ly * H)) < 1e-3 * p, "kinetic stress negligible (quasi-static)")
            for k in ("lx", "ly", "r_max", "v_shear", "gravity", "pressure", "H"):
                check(k in fg.attrs, f"/fields has attribute {k}")


if __name__ == "__main__":
    harness.main()
