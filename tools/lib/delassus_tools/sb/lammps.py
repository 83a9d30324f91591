"""The split-bottom cell as a soft-sphere DEM in LAMMPS (bench/lammps/split_bottom.in), for
tools/bench-shear's side-by-side timing.

The cell is delassus' own prepared one: its grains, glued grains and piston height (the last
snapshot of the preparation run) go into a LAMMPS data file, so both codes shear the same grains,
walls and load. Contacts are LAMMPS' gran/hertz/history, F_n = sqrt(delta R_eff) (k_n delta -
m_eff gamma_n v_n), tangential spring k_t with Coulomb mu. The stiffness gives an overlap of
OVERLAP x the mean radius at the mean contact force of the confining pressure p_ref (the piston's,
plus the mean hydrostatic rho phi g H / 2 with gravity): f = pi d^2 p_ref / (phi Z) (the stress of
a packing, sigma = phi Z f / (pi d^2)) and Hertz f = 4/3 E* sqrt(R_eff) delta^(3/2), k_n = 4/3 E*.
gamma_n gives the damping ratio of a restitution coefficient RESTITUTION at that overlap (linear
stiffness k = 2 E* sqrt(R_eff delta)), k_t = 2/7 k_n and gamma_t = gamma_n / 2 (LAMMPS' usual
choices). The time step is 1/STEPS_PER_CONTACT of the contact time pi sqrt(m_eff / k) of the
smallest grains. The piston's contacts are undamped (bench/lammps/split_bottom.in says why). (pair_style granular hertz/material with Tsuji damping is the same model in its
material parameters; it costs ~30% more per pair on this cell.)
"""
import hashlib
import math
import os
import shlex

import numpy as np

DECK = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "..", "..", "bench", "lammps",
                                    "split_bottom.in"))
OVERLAP = 1e-3            # target overlap / mean radius at the confining pressure
STEPS_PER_CONTACT = 20    # time steps per contact time
RESTITUTION = 0.1         # Moreau-Jean's contacts are perfectly inelastic (e = 0)
PHI, COORDINATION = 0.6, 4.5   # for the mean contact force only
GRAIN, LEFT, RIGHT, MARKER = 1, 2, 3, 4


def sb_options(run_h5):
    """The -sb_* / -world_* options a delassus run was given, {name without dash: string}."""
    import h5py
    with h5py.File(run_h5, "r") as f:
        words = shlex.split(f["options"][()].decode())
    opts, key = {}, None
    for w in words:
        if w.startswith("-") and not _number(w):
            key = w[1:]
            opts[key] = "1"
        elif key:
            opts[key] = w
    return opts


def _number(s):
    try:
        float(s)
        return True
    except ValueError:
        return False


def cell_params(shear_h5, prep_h5):
    """The cell's physical parameters: /fields attributes of delassus' shear run (lx, ly, r_max,
    r_min, v_shear, gravity, g, pressure, density, mu, H) and the piston mass (-piston_mass, formerly -sb_piston_mass, or
    its default, 5% of a grain layer, as in src/cases/split_bottom)."""
    import h5py
    with h5py.File(shear_h5, "r") as f:
        a = {k: float(v) for k, v in f["fields"].attrs.items() if np.ndim(v) == 0}
    opts = sb_options(prep_h5)
    default = 0.05 * a["density"] * float(opts.get("sb_phi_estimate", 0.6)) * a["lx"] * a["ly"] * 2 * a["r_max"]
    a["piston_mass"] = float(opts.get("piston_mass", opts.get("sb_piston_mass", default)))
    return a


def last_snapshot(prep_h5):
    """x, radius, kind of the last snapshot and the piston height of the last step."""
    import h5py
    with h5py.File(prep_h5, "r") as f:
        snaps = f["snapshots"]
        last = max(snaps, key=lambda k: int(snaps[k].attrs["step"]))
        s = snaps[last]
        return (np.asarray(s["x"]), np.asarray(s["radius"]), np.asarray(s["kind"]),
                float(f["timeseries/piston_z"][-1]))


def contact_model(p, H):
    """The deck's contact parameters (kn, kt, gn, gt), time step dt and what they came from."""
    r_mean = 0.5 * (p["r_min"] + p["r_max"])
    p_ref = p["pressure"] + (p["density"] * PHI * p["g"] * H / 2 if p["gravity"] else 0.0)
    f = math.pi * (2 * r_mean) ** 2 * p_ref / (PHI * COORDINATION)
    delta, R_eff = OVERLAP * r_mean, r_mean / 2
    E_star = 3 * f / (4 * math.sqrt(R_eff) * delta ** 1.5)
    k = 2 * E_star * math.sqrt(R_eff * delta)
    mass = lambda r: p["density"] * 4 / 3 * math.pi * r ** 3
    ln_e = math.log(RESTITUTION)
    zeta = -ln_e / math.sqrt(math.pi ** 2 + ln_e ** 2)
    gn = 2 * zeta * math.sqrt(k / (0.5 * mass(r_mean))) / math.sqrt(delta * R_eff)
    t_c = math.pi * math.sqrt(0.5 * mass(p["r_min"]) / k)
    kn = 4 / 3 * E_star
    return dict(kn=kn, kt=2 / 7 * kn, gn=gn, gt=gn / 2, E_star=E_star, p_ref=p_ref, f_mean=f, t_c=t_c,
                dt=t_c / STEPS_PER_CONTACT)


def write_cell(path, x, radius, kind, z_piston, p):
    """LAMMPS data file (atom_style sphere): grains, glued left/right, the piston's marker.
    Returns the box (xlo, xhi, zlo, zhi) and the marker's atom id."""
    s = p["r_min"] + p["r_max"]                 # glued layers sit in front of back stops at -s, lx + s
    xlo, xhi, zlo = -s, p["lx"] + s, -s
    zhi = max(float(np.max(x[:, 2] + radius)), z_piston) + 4 * p["r_max"]
    types = np.where(kind == 0, GRAIN, np.where(x[:, 0] < 0.5 * p["lx"], LEFT, RIGHT))
    n = len(radius)
    pid = n + 1
    d_marker = 0.1 * p["r_min"]
    rho_marker = p["piston_mass"] / (math.pi / 6 * d_marker ** 3)
    with open(path, "w") as f:
        f.write(f"split-bottom cell from delassus' prepared state ({n} spheres + the piston's marker)\n\n"
                f"{n + 1} atoms\n4 atom types\n\n{xlo:.10g} {xhi:.10g} xlo xhi\n0 {p['ly']:.10g} ylo yhi\n"
                f"{zlo:.10g} {zhi:.10g} zlo zhi\n\nAtoms # sphere\n\n")
        for i in range(n):
            f.write(f"{i + 1} {types[i]} {2 * radius[i]:.10g} {p['density']:.10g} "
                    f"{x[i, 0]:.10g} {x[i, 1] % p['ly']:.10g} {x[i, 2]:.10g}\n")
        f.write(f"{pid} {MARKER} {d_marker:.10g} {rho_marker:.10g} {0.5 * p['lx']:.10g} {0.5 * p['ly']:.10g} "
                f"{z_piston:.10g}\n")
    return (xlo, xhi, zlo, zhi), pid


REST_V, REST_VP = 3.5e-4, 7e-5   # at rest: the delassus bounds (-sb_rest_grain_velocity, -sb_rest_piston_velocity)
SAMPLE_EVERY = 20                 # steps between the v_y samples of the shear-zone average


def deck_command(lmp, work, mode, prep_h5, shear_h5, lam=0.0):
    """Writes <work>/cell.data and <work>/<mode>.in (the deck's variables) for delassus' prepared
    cell (prep_h5: its last snapshot) with the parameters of its shear run (shear_h5); returns
    (the lmp command line, the contact model and cell parameters, the shear steps)."""
    os.makedirs(work, exist_ok=True)
    p = cell_params(shear_h5, prep_h5)
    x, r, kind, zp = last_snapshot(prep_h5)
    cm = contact_model(p, zp)
    box, pid = write_cell(os.path.join(work, "cell.data"), x, r, kind, zp, p)
    nsteps = shear_steps(lam, p, cm["dt"], SAMPLE_EVERY) if mode == "shear" else 0
    with open(DECK, "rb") as f:
        deck = hashlib.sha1(f.read()).hexdigest()[:12]        # a changed deck settles the cell again
    vals = dict(mode=mode, deck=deck, data=os.path.join(work, "cell.data"), restart=os.path.join(work, "prep.restart"),
                out=work, kn=cm["kn"], kt=cm["kt"], gn=cm["gn"], gt=cm["gt"], mu=p["mu"], dt=cm["dt"], skin=0.1 * p["r_min"],
                xlo=box[0], xhi=box[1], zlo=box[2], pid=pid, F_pist=p["pressure"] * p["lx"] * p["ly"],
                gravity=int(p["gravity"]), g=p["g"], v_shear=p["v_shear"], r_max=p["r_max"], rest_v=REST_V,
                rest_vp=REST_VP, block=1000, max_blocks=200, thermo_every=500, nsteps=nsteps,
                sample_every=SAMPLE_EVERY)
    params = os.path.join(work, f"{mode}.in")
    write_params(params, vals)
    return ([lmp, "-in", DECK, "-var", "params", params, "-log", os.path.join(work, f"{mode}.log"),
             "-screen", "none", "-nocite"], dict(p, **cm), nsteps)


def write_params(path, values):
    with open(path, "w") as f:
        for k, v in values.items():
            f.write(f'variable {k} {"string" if isinstance(v, str) else "equal"} {v}\n')


def shear_steps(lam, p, dt, multiple=1):
    """Steps for a shear displacement lam, rounded up to a multiple of `multiple`."""
    n = int(math.ceil(lam * p["r_max"] / (2 * p["v_shear"] * dt)))
    return -(-n // multiple) * multiple


def read_thermo(log):
    """The thermo rows of a LAMMPS log (columns as in the deck's thermo_style), as a dict of arrays."""
    rows, head = [], None
    for line in open(log):
        w = line.split()
        if w and w[0] == "Step":
            head = w
            continue
        if head and len(w) == len(head) and _number(w[0]):
            rows.append([float(v) for v in w])
        elif head and w and w[0] == "Loop":
            head = None
    a = np.array(rows) if rows else np.zeros((0, 7))
    names = ["step", "time", "lambda", "piston_z", "piston_vz", "v_rms", "lid_force"]
    return {k: a[:, i] for i, k in enumerate(names)}


def read_dump(path):
    """The last frame of a LAMMPS dump (custom or local): {column: array}."""
    lines = open(path).read().splitlines()
    start = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS") or l.startswith("ITEM: ENTRIES"))
    cols = lines[start].split()[2:]
    a = np.loadtxt(lines[start + 1:], ndmin=2)
    return {c: a[:, i] for i, c in enumerate(cols)}


def sanity(work, p):
    """What the LAMMPS cell looks like after its shear: packing fraction and filling height (mean
    piston height over the shear, as delassus'), grain overlaps / mean radius (mean, 99th
    percentile), and the shear zone of the upper half (erf fit of the time-averaged v_y(x))."""
    th = read_thermo(os.path.join(work, "shear.log"))
    a = read_dump(os.path.join(work, "atoms.dump"))
    pairs = read_dump(os.path.join(work, "pairs.dump"))
    r_mean = 0.5 * (p["r_min"] + p["r_max"])
    H = float(np.mean(th["piston_z"])) if len(th["piston_z"]) else math.nan
    grain = a["type"] == GRAIN
    vol = float(np.sum(4 / 3 * math.pi * a["radius"][grain] ** 3))
    ids = a["id"].astype(int)
    rad, typ = np.zeros(ids.max() + 1), np.zeros(ids.max() + 1, int)
    rad[ids], typ[ids] = a["radius"], a["type"]
    i, j = pairs["c_pp[1]"].astype(int), pairs["c_pp[2]"].astype(int)
    ov = (rad[i] + rad[j] - pairs["c_pd"]) / r_mean
    ov = ov[((typ[i] == GRAIN) | (typ[j] == GRAIN)) & (ov > 0)]
    return dict(H=H / p["r_max"], phi=vol / (p["lx"] * p["ly"] * H),
                overlap_mean=float(ov.mean()) if ov.size else math.nan,
                overlap_p99=float(np.percentile(ov, 99)) if ov.size else math.nan,
                contacts=int(ov.size), **shear_zone(a["x"][grain], a["z"][grain], a["f_vavg"][grain], p, H))


def shear_zone(x, z, vy, p, H):
    """Centre and width (erf fit, R_max units) of v_y(x)/v_shear over the grains of the upper half,
    binned by R_max in x."""
    from .fit import fit_erf
    up = z > 0.5 * H
    nb = max(1, int(round(p["lx"] / p["r_max"])))
    edges = np.linspace(0, p["lx"], nb + 1)
    idx = np.clip(np.digitize(x[up], edges) - 1, 0, nb - 1)
    cnt = np.bincount(idx, minlength=nb)
    mean = np.bincount(idx, weights=vy[up], minlength=nb) / np.maximum(cnt, 1)
    xc = 0.5 * (edges[1:] + edges[:-1]) / p["r_max"]
    ok = cnt > 0
    fit = fit_erf(xc[ok], mean[ok] / p["v_shear"]) if ok.sum() >= 6 else None
    return dict(zone_x=fit[0] if fit else math.nan, zone_w=fit[1] if fit else math.nan)


def delassus_shear_zone(shear_h5, p):
    """The same numbers from delassus' shear run: /fields/window_0 v and mass on the (x, z) grid."""
    import h5py
    from .fit import fit_erf
    with h5py.File(shear_h5, "r") as f:
        fx, fz = np.asarray(f["fields/x"]), np.asarray(f["fields/z"])
        v, m = np.asarray(f["fields/window_0/v"]), np.asarray(f["fields/window_0/mass"])
        H = float(f["fields"].attrs["H"])
    v = np.where(m[..., None] > 0, v, 0.0)          # cells no grain visited are NaN
    up = fz > 0.5 * H
    mw = m[up].sum(axis=0)
    vy = np.where(mw > 0, (v[up][..., 1] * m[up]).sum(axis=0) / np.maximum(mw, 1e-300), 0.0)
    ok = mw > 0
    fit = fit_erf(fx[ok] / p["r_max"], vy[ok] / p["v_shear"]) if ok.sum() >= 6 else None
    return dict(zone_x=fit[0] if fit else math.nan, zone_w=fit[1] if fit else math.nan)
