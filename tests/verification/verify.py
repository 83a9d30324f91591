#!/usr/bin/python3
"""Verification cases of the time step against closed-form answers.

    verify.py [--ranks N] [Verification.test_CASE ...]   (CASE as in CASES, '-' written '_')

Runs build/delassus on cases/verification/<file>.yaml into a temporary directory and checks
the numbers in its HDF5 output. Each check prints what it compares and fails loudly. With
--ranks N > 1 delassus runs under mpiexec -n N, its particles decomposed over the ranks: the
same closed forms hold.
"""
import argparse
import os
import subprocess
import tempfile

import h5py
import numpy as np

import harness
from harness import check as soft_check

SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("DELASSUS_BINARY_DIR", os.path.join(SRC, "build"))
G = 9.81
RHO = 2400.0


def run(case_file, *opts):
    out = tempfile.mkdtemp(prefix="delassus-verify-")
    ranks = getattr(harness.TestCase.args, "ranks", 1)
    mpi = [harness.TestCase.args.mpiexec, "-q", "-n", str(ranks)] if ranks > 1 else []
    cmd = mpi + [os.path.join(BIN, "delassus"), "-options_file_yaml", os.path.join(SRC, "cases", "verification", case_file),
           "-output_dir", out, "-run_progress_seconds", "0", *opts]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        harness.fail("delassus failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr + p.stdout))
    f = h5py.File(os.path.join(out, "run.h5"), "r")
    assert f.attrs["complete"] == 1, "output file not marked complete"
    return f


def check(what, got, want, tol, rel=False):
    got, want = np.asarray(got, float), np.asarray(want, float)
    err = np.max(np.abs(got - want)) / (np.max(np.abs(want)) if rel else 1.0)
    ok = err <= tol
    if got.size <= 6:
        shown = "got %s want %s" % (np.array2string(got, precision=9), np.array2string(want, precision=9))
    else:
        shown = "%d values" % got.size
    soft_check(ok, "%s: %s (max %s error %.3g, tol %.3g)" % (what, shown, "relative" if rel else "absolute", err, tol))


def snapshots(f):
    s = f["snapshots"]
    keys = sorted(s.keys(), key=int)
    t = np.array([s[k].attrs["t"] for k in keys])
    return t, [s[k] for k in keys]


def mass(radius):
    return RHO * 4.0 / 3.0 * np.pi * radius ** 3


def sphere_at_rest():
    f = run("sphere-at-rest.yaml")
    t, snaps = snapshots(f)
    x = np.array([s["x"][0] for s in snaps])
    v = np.array([s["v"][0] for s in snaps])
    m = mass(1e-3)
    check("sphere displacement over the run (m)", np.max(np.abs(x - x[0])), 0.0, 1e-15)
    check("sphere speed (m/s)", np.max(np.abs(v)), 0.0, 1e-15)
    fz = -f["timeseries/plane_force"][:, 0, 2]
    check("normal force on the plane / m g at every step", fz / (m * G), np.ones_like(fz), 1e-10)


def column():
    k = 5
    f = run("column.yaml")
    m = mass(1e-3)
    t, snaps = snapshots(f)
    s = snaps[-1]
    pair, imp = s["contacts/pair"][:], s["contacts/impulse"][:]
    dt = float(f["options"][()].decode().split("-world_dt")[1].split()[0])
    # Contact below sphere i: with the plane (body id k) for i = 0, with sphere i-1 otherwise.
    forces = np.zeros(k)
    for (a, b), r in zip(pair, imp):
        below = b if a == k else max(a, b)
        forces[below] += r[2] / dt
    check("contact force below sphere i / ((k - i) m g), i = 0..4", forces / (m * G),
          np.arange(k, 0, -1, dtype=float), 1e-9)
    check("column displacement (m)", np.max(np.abs(s["x"][:] - snaps[0]["x"][:])), 0.0, 1e-14)


def sliding():
    v0, mu, R = 0.1, 0.3, 1e-3
    f = run("sliding.yaml")
    t, snaps = snapshots(f)
    vx = np.array([s["v"][0, 0] for s in snaps])
    wy = np.array([s["omega"][0, 1] for s in snaps])
    ts = 2 * v0 / (7 * mu * G)
    dt = t[1] - t[0]
    slip = t < ts - dt
    roll = t > ts + dt
    check("v_x while slipping: v0 - mu g t", vx[slip], v0 - mu * G * t[slip], 1e-12)
    check("omega_y while slipping: 5 mu g t / (2 R)", wy[slip], 5 * mu * G * t[slip] / (2 * R), 1e-9)
    check("v_x after t* = 2 v0/(7 mu g): 5/7 v0", vx[roll], np.full(roll.sum(), 5 / 7 * v0), 1e-12)
    check("rolling without slipping after t*: v_x - omega_y R", vx[roll] - wy[roll] * R, 0 * vx[roll], 1e-12)
    vz = np.array([s["v"][0, 2] for s in snaps])
    check("no bounce: v_z", np.max(np.abs(vz)), 0.0, 1e-14)


def incline_options(theta_deg, R=1e-3):
    th = np.radians(theta_deg)
    n = np.array([np.sin(th), 0, np.cos(th)])
    x = R * n
    return ["-planes_normal", "%.17g,0,%.17g" % (n[0], n[2]), "-spheres_x", "%.17g,0,%.17g" % (x[0], x[2])]


def incline_case(theta_deg, mu, locked):
    th = np.radians(theta_deg)
    opts = incline_options(theta_deg) + ["-world_mu", str(mu)]
    if locked:
        opts += ["-spheres_lock_rotation", "1"]
    f = run("incline.yaml", *opts)
    t, snaps = snapshots(f)
    down = np.array([np.cos(th), 0, -np.sin(th)])
    v = np.array([s["v"][0] @ down for s in snaps])
    x = np.array([(s["x"][0] - snaps[0]["x"][0]) @ down for s in snaps])
    if locked:
        a = G * (np.sin(th) - mu * np.cos(th)) if np.tan(th) > mu else 0.0
        regime = "slides" if np.tan(th) > mu else "sticks"
    elif np.tan(th) < 3.5 * mu:
        a, regime = 5 / 7 * G * np.sin(th), "rolls"
    else:
        a, regime = G * (np.sin(th) - mu * np.cos(th)), "slides"
    label = "theta %g deg, mu %g, %s: %s" % (theta_deg, mu, "rotation locked" if locked else "free", regime)
    # Moreau-Jean is exact for constant acceleration in velocity: v_n = a t_n.
    check(label + ", velocity along the slope = a t", v, a * t, 1e-12 + 1e-9 * np.max(np.abs(a * t)))
    if regime == "sticks":
        check(label + ", stays exactly at rest (m)", np.max(np.abs(x)), 0.0, 1e-15)
    normal = np.array([s["v"][0] @ np.array([np.sin(th), 0, np.cos(th)]) for s in snaps])
    check(label + ", no motion off the plane", np.max(np.abs(normal)), 0.0, 1e-13)
    return t, x, a


def incline():
    incline_case(20, 0.3, False)   # tan 20 = 0.36 < 7/2 mu = 1.05: rolls
    incline_case(50, 0.3, False)   # tan 50 = 1.19 > 1.05: slides
    incline_case(10, 0.3, True)    # tan 10 = 0.18 < mu: sticks
    incline_case(25, 0.3, True)    # tan 25 = 0.47 > mu: slides


def dt_convergence():
    """Positions of the rolling sphere at t = 0.02 s for dt, dt/2, dt/4: Moreau-Jean's
    position update x += dt v+ is first order, so the error halves with dt."""
    errs = []
    th = np.radians(20)
    for dt in (4e-4, 2e-4, 1e-4):
        f = run("incline.yaml", *incline_options(20), "-world_dt", repr(dt), "-run_steps", str(int(round(0.02 / dt))),
                "-output_snapshot_every", "0")
        t, snaps = snapshots(f)
        down = np.array([np.cos(th), 0, -np.sin(th)])
        x = (snaps[-1]["x"][0] - snaps[0]["x"][0]) @ down
        exact = 0.5 * 5 / 7 * G * np.sin(th) * t[-1] ** 2
        errs.append(abs(x - exact))
        print("dt %.1e: x(0.02 s) = %.9e m, exact %.9e m, error %.3e m" % (dt, x, exact, errs[-1]))
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    check("error ratio when dt is halved (first order: 2)", ratios, [2.0, 2.0], 0.05)


def collision():
    v0 = 0.1
    f = run("collision.yaml")
    t, snaps = snapshots(f)
    v = np.array([s["v"][:, 0] for s in snaps])
    m = mass(1e-3)
    p = m * v.sum(axis=1)
    check("momentum at every step / m v0", p / (m * v0), np.ones_like(p), 1e-14)
    after = t > 0.02  # the gap of 1 mm closes at t = 0.01 s
    check("velocities after contact: v0/2 each", v[after], np.full((after.sum(), 2), v0 / 2), 1e-13)
    x = np.array([s["x"][:, 0] for s in snaps])
    check("gap after contact (m)", x[after, 1] - x[after, 0] - 2e-3, np.zeros(after.sum()), 1e-13)


def periodic():
    v0 = 0.1
    f = run("periodic.yaml")
    t, snaps = snapshots(f)
    v = np.array([s["v"][:, 1] for s in snaps])
    y = np.array([s["x"][:, 1] for s in snaps])
    after = t > 0.02
    check("both spheres at v0/2 after meeting across y = L", v[after], np.full((after.sum(), 2), v0 / 2), 1e-13)
    check("positions stay in [0, L)", [y.min() >= 0, y.max() < 1e-2], [1, 1], 0)
    d = (y[-1, 1] - y[-1, 0]) % 1e-2
    check("distance through the boundary at the end = 2R", d, 2e-3, 1e-12)


def packing(gravity):
    opts = ["-world_gravity", "0,0,-9.81"] if gravity else []
    f = run("packing.yaml", *opts)
    ts = f["timeseries"]
    n = len(ts["t"])
    tail = slice(max(0, n - 100), n)  # the last 100 steps, at rest
    bottom = -ts["plane_force"][tail, 0, 2].mean()
    snaps = snapshots(f)[1]
    radius = snaps[-1]["radius"][:]
    p, A = 500.0, 8e-3 * 8e-3
    weight = (mass(radius).sum() + 1e-3) * G if gravity else 0.0
    label = "with gravity" if gravity else "without gravity"
    check("normal force on the bottom / (p A + weight), " + label, bottom / (p * A + weight), 1.0, 0.01)
    piston_weight = 1e-3 * G if gravity else 0.0  # -piston_mass 1e-3
    check("force of the grains on the piston / (p A + piston weight), " + label,
          ts["piston_force"][tail].mean() / (p * A + piston_weight), 1.0, 0.01)


CASES = {
    "sphere-at-rest": sphere_at_rest, "column": column, "sliding": sliding, "incline": incline,
    "dt-convergence": dt_convergence, "collision": collision, "periodic": periodic,
    "packing": lambda: packing(False), "packing-gravity": lambda: packing(True),
}

class Verification(harness.TestCase):
    """One test per case: verify.py Verification.test_sliding runs one."""


for _name, _case in CASES.items():
    setattr(Verification, "test_" + _name.replace("-", "_"), lambda self, case=_case: case())

if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--ranks", type=int, default=1, help="run delassus under mpiexec -n RANKS")
    parser.add_argument("--mpiexec", default="mpiexec")
    harness.main(parser)
