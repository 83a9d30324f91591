"""Split-bottom run files: the input contract of tools/sb-analyze and its reader.

CONTRACT (DESIGN.md section 5, extended -- never renamed).  One HDF5 file per run, SI units:

  root attribute  complete      int, 1 once the run finished and the file was closed
  /options        string dataset: every option of the run ("-sb_lx 0.04 -sb_vshear 0.007 ...")
  /timeseries/    1-D datasets, one entry per step: step, t, lambda, piston_z, n_contacts,
                  fc_iterations, fc_residual, ...; packing_fraction, coordination when measured
  /fields         group; attributes (the run's parameters):
                    lx, ly      box size [m]; the split is at x = lx/2, the bottom at z = 0
                    r_max       maximum grain radius [m] (the analysis' unit of length)
                    v_shear     [m/s] (each bottom half moves with -/+ v_shear e_y)
                    gravity     0 | 1
                    pressure    piston pressure F_pist/(lx ly) [Pa]
                    H           filling height [m] (mean piston height over the measurement)
                  optional attributes: density (grain density, kg/m^3), g (m/s^2, default 9.81),
                    grain_mass (the mobile grains' total mass, kg), n_grains
  /fields/x (nx), /fields/z (nz)  cell centres [m]
  /fields/window_<k>/   k = 0, 1, ...: one measurement window; attributes lambda_begin, lambda_end,
                         optional H (mean piston height over the window [m]; then the analysis of
                         a set of windows uses their lambda-weighted mean instead of /fields H)
      v      (nz, nx, 3)     velocity (v_x, v_y, v_z) [m/s], mass-weighted over y and the window
                             (NaN allowed where no grain centre was in the cell: read as 0, mass 0)
      sigma  (nz, nx, 3, 3)  stress [Pa], sigma[iz, ix, a, b], COMPRESSION POSITIVE:
                             (1/(V T)) sum_steps sum_contacts l_a r_b with l = x_j - x_i and r the
                             impulse on j from i, plus the kinetic part (1/V) sum m v'_a v'_b
      mass   (nz, nx)        time-averaged grain mass in the cell [kg] (cell volume dx ly dz)
  /snapshots/<k>/...     particle snapshots (not read here)
Other numeric attributes of /fields (n_grains, mu, dt, packing_fraction, ...) are listed in the
report as they are.

The reader converts to the analysis' units: lengths in R_max, velocities in v_shear, stresses
in Pa, time as the shear displacement lambda = 2 v_shear t / R_max.
"""
import os
import re
import warnings
from dataclasses import dataclass, field

import numpy as np

REQUIRED_ATTRS = ("lx", "ly", "r_max", "v_shear", "gravity", "pressure", "H")


class SBInputError(Exception):
    """A run file that does not follow the contract above."""


@dataclass
class Window:
    """One measurement window (or several merged), in analysis units."""
    name: str
    lambda_begin: float
    lambda_end: float
    v: np.ndarray       # (nz, nx, 3) in units of v_shear
    sigma: np.ndarray   # (nz, nx, 3, 3) in Pa, symmetrised, compression positive
    mass: np.ndarray    # (nz, nx) kg
    H: float = float("nan")   # mean piston height over the window, R_max units (nan: unknown)

    @property
    def dlambda(self):
        return self.lambda_end - self.lambda_begin


@dataclass
class Run:
    path: str
    label: str
    options: str
    lx: float           # R_max units
    ly: float
    H: float
    r_max: float        # m
    v_shear: float      # m/s
    gravity: bool
    pressure: float     # Pa
    density: float      # kg/m^3 or nan
    g: float            # m/s^2
    x: np.ndarray       # cell centres, R_max units
    z: np.ndarray
    windows: list       # [Window], sorted by k
    timeseries: dict = field(default_factory=dict)
    complete: bool = True
    sigma_sign_flipped: bool = False
    notes: list = field(default_factory=list)
    H_source: str = "/fields attribute H"
    extra: dict = field(default_factory=dict)   # other numeric /fields attributes, as stored
    provenance: list = field(default_factory=list)  # /provenance/run_k records (read_provenance)


def _window_index(name):
    m = re.fullmatch(r"window_(\d+)", name)
    return int(m.group(1)) if m else None


def _decode(s):
    if isinstance(s, bytes):
        return s.decode(errors="replace")
    if isinstance(s, np.ndarray):
        return _decode(s[()])
    return str(s)


def select_windows(names, spec):
    """names: window names sorted by k; spec 'all' | 'last' | 'last:N' | 'k,a-b,...' -> selected
    names. last:N takes each run's own last N windows (runs of different lengths, e.g. a run and
    its continuation at another rate, compared over their ends)."""
    if spec in (None, "", "all"):
        return list(names)
    if spec == "last":
        return list(names[-1:])
    m = re.fullmatch(r"last:(\d+)", spec.strip())
    if m:
        n = int(m.group(1))
        if n < 1 or n > len(names):
            raise SBInputError(f"--windows {spec}: the file has {len(names)} windows")
        return list(names[-n:])
    by_k = {_window_index(n): n for n in names}
    out = []
    for tok in spec.split(","):
        tok = tok.strip()
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", tok)
        if not m or (m.group(2) and int(m.group(2)) < int(m.group(1))):
            raise SBInputError(f"--windows: '{tok}' is not all, last, last:N, a window number or a range a-b")
        for k in range(int(m.group(1)), int(m.group(2) or m.group(1)) + 1):
            if k not in by_k:
                raise SBInputError(f"--windows: no window_{k}; the file has "
                                   f"{', '.join(str(j) for j in sorted(by_k))}")
            out.append(by_k[k])
    return out


def read_provenance(f):
    """How the file was made: one dict per run record /provenance/run_k (the first run, then each
    restart): commit, build type, options, and its stages (solver, tolerances, dt from a step on).
    Empty for files written before schema_version 2."""
    out = []
    g = f.get("provenance")
    if g is None:
        return out
    for name in sorted(g, key=lambda n: int(n.split("_")[1])):
        r = g[name]
        rec = {k: _decode(r.attrs[k]) for k in ("git_commit", "build_type", "options") if k in r.attrs}
        rec["run"] = name
        rec["stages"] = []
        for s in sorted(r, key=lambda n: int(n.split("_")[1])):
            a = r[s].attrs
            rec["stages"].append({k: (_decode(a[k]) if isinstance(a[k], (bytes, str)) else a[k].item())
                                  for k in ("stage", "step", "dt", "fc_type", "fc_rtol", "fc_atol", "fc_max_it")
                                  if k in a})
        out.append(rec)
    return out


def load_run(path, label=None, windows="all", allow_incomplete=False, lambda_min=None):
    """Reads one run file; raises SBInputError naming the file and what is missing.
    lambda_min: of the selected windows only those that begin at lambda >= it (runs with other
    window schemes analysed over the same stationary part)."""
    import h5py
    if not os.path.exists(path):
        raise SBInputError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise SBInputError(f"{path}: not a readable HDF5 file ({e})") from None
    with f:
        complete = int(f.attrs.get("complete", 0)) == 1
        if not complete:
            msg = (f"{path}: root attribute complete != 1 (the run did not finish or the file "
                   f"was not closed)")
            if not allow_incomplete:
                raise SBInputError(msg + "; pass --allow-incomplete to analyse it anyway")
            warnings.warn(msg + "; analysing it anyway (--allow-incomplete)")
        if "fields" not in f:
            raise SBInputError(f"{path}: no /fields group (was the run a split-bottom run with "
                               f"measurement windows?)")
        fg = f["fields"]
        missing = [a for a in REQUIRED_ATTRS if a not in fg.attrs]
        if missing:
            raise SBInputError(f"{path}: /fields lacks the attribute(s) {', '.join(missing)}")
        for d in ("x", "z"):
            if d not in fg:
                raise SBInputError(f"{path}: no /fields/{d} (cell centres)")
        names = sorted((n for n in fg if _window_index(n) is not None), key=_window_index)
        if not names:
            raise SBInputError(f"{path}: /fields has no window_<k> groups (no measurement window "
                               f"was completed)")
        names = select_windows(names, windows)
        if lambda_min is not None:
            begins = {n: float(fg[n].attrs.get("lambda_begin", np.nan)) for n in names}
            kept = [n for n in names if begins[n] >= lambda_min - 1e-6]
            if not kept:
                raise SBInputError(f"{path}: no selected window begins at lambda >= {lambda_min:g} (--lambda-min; "
                                   f"{len(begins)} begin at {min(begins.values()):.4g} to {max(begins.values()):.4g})")
            names = kept
        a = {k: float(fg.attrs[k]) for k in REQUIRED_ATTRS}
        r, vs = a["r_max"], a["v_shear"]
        if not (r > 0 and vs > 0 and a["lx"] > 0 and a["H"] > 0):
            raise SBInputError(f"{path}: /fields attributes r_max, v_shear, lx, H must be > 0")
        x = np.asarray(fg["x"][...], float) / r
        z = np.asarray(fg["z"][...], float) / r
        wins, notes = [], []
        for n in names:
            g = fg[n]
            for d in ("v", "sigma", "mass"):
                if d not in g:
                    raise SBInputError(f"{path}: /fields/{n} has no dataset {d}")
            for at in ("lambda_begin", "lambda_end"):
                if at not in g.attrs:
                    raise SBInputError(f"{path}: /fields/{n} lacks the attribute {at}")
            v = np.asarray(g["v"][...], float)
            s = np.asarray(g["sigma"][...], float)
            m = np.asarray(g["mass"][...], float)
            nz, nx = len(z), len(x)
            if v.shape != (nz, nx, 3) or s.shape != (nz, nx, 3, 3) or m.shape != (nz, nx):
                raise SBInputError(
                    f"{path}: /fields/{n} shapes v{v.shape} sigma{s.shape} mass{m.shape} do not "
                    f"match (nz, nx) = ({nz}, {nx})")
            bad = ~(np.all(np.isfinite(v), axis=-1) & np.all(np.isfinite(s), axis=(-2, -1))
                    & np.isfinite(m))
            if np.any(bad & (np.nan_to_num(m) > 0)):
                notes.append(f"/fields/{n}: {int(np.count_nonzero(bad & (m > 0)))} occupied "
                             f"cell(s) with non-finite v or sigma were treated as empty")
            m = np.where(bad, 0.0, m)
            v = np.where(bad[..., None], 0.0, v)
            s = np.where(bad[..., None, None], 0.0, s)
            wins.append(Window(n, float(g.attrs["lambda_begin"]), float(g.attrs["lambda_end"]),
                               v / vs, 0.5 * (s + np.swapaxes(s, -1, -2)), m,
                               float(g.attrs.get("H", np.nan)) / r))
        ts = {}
        if "timeseries" in f:
            for k, d in f["timeseries"].items():
                if isinstance(d, h5py.Dataset) and d.ndim == 1:
                    ts[k] = np.asarray(d[...], float)
        options = _decode(f["options"][()]) if "options" in f else ""
        provenance = read_provenance(f)
        run = Run(path=path, label=label or default_label(path), options=options,
                  lx=a["lx"] / r, ly=a["ly"] / r, H=a["H"] / r, r_max=r, v_shear=vs,
                  gravity=bool(round(a["gravity"])), pressure=a["pressure"],
                  density=float(fg.attrs.get("density", np.nan)),
                  g=float(fg.attrs.get("g", 9.81)), x=x, z=z, windows=wins, timeseries=ts,
                  complete=complete, notes=notes, provenance=provenance,
                  extra={k: float(v) for k, v in fg.attrs.items()
                         if k not in REQUIRED_ATTRS and np.ndim(v) == 0
                         and np.issubdtype(np.asarray(v).dtype, np.number)})
    _window_height(run)
    _check_sigma_sign(run)
    return run


def _window_height(run):
    """H of the selected windows (their lambda-weighted mean piston height) when all have it."""
    Hs = np.array([w.H for w in run.windows])
    if np.all(np.isfinite(Hs) & (Hs > 0)):
        wt = np.array([max(w.dlambda, 0.0) for w in run.windows])
        wt = wt if wt.sum() > 0 else np.ones(len(Hs))
        run.H = float(np.sum(wt * Hs) / wt.sum())
        run.H_source = "mean of the windows' H attributes"


def _check_sigma_sign(run):
    """The contract says compression positive; a granular packing is compressed, so a negative
    mean pressure means the file uses the tension-positive convention: flip it and say so."""
    tr = sum(float(np.sum(np.trace(w.sigma, axis1=-2, axis2=-1) * (w.mass > 0)))
             for w in run.windows)
    if tr < 0:
        for w in run.windows:
            w.sigma = -w.sigma
        run.sigma_sign_flipped = True
        msg = (f"{run.path}: mean pressure from /fields/*/sigma is negative; the file seems to "
               f"store stress tension-positive -- flipped to compression-positive")
        run.notes.append(msg)
        warnings.warn(msg)


def default_label(path):
    stem = os.path.splitext(os.path.basename(path))[0]
    if stem == "run":  # tools/run-case writes runs/<case>/run.h5
        stem = os.path.basename(os.path.dirname(os.path.abspath(path))) or stem
    return _safe(stem)


def _safe(name):
    """A label that is a file name (the run's figures and xdmf carry it)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _set_of(path):
    """The folder a run's own lies in (sb-reproduce's <set>/<run>/run.h5), or the file's folder."""
    d = os.path.dirname(os.path.abspath(path))
    if os.path.splitext(os.path.basename(path))[0] == "run":
        d = os.path.dirname(d)
    return os.path.basename(d)


def run_key(label, path):
    """What makes two entries one run: the same label in the same set."""
    return label, _set_of(path)


def run_labels(entries):
    """Labels for runs given as (label, run path, source) -- source the file named on the command
    line (the run file or a stored results.json). A label shared by runs of different sets becomes
    <set>-<label> (ref-height/H8-s1 and ref-height-gravity/H8-s1: ref-height-H8-s1 and
    ref-height-gravity-H8-s1); one shared within a set is one run given twice (SBInputError)."""
    first, n_label = {}, {}
    for lab, path, src in entries:
        key = run_key(lab, path)
        if key in first:
            raise SBInputError(f"{src}: run label {lab} is also {first[key]}'s (one run given twice?)")
        first[key] = src
        n_label[lab] = n_label.get(lab, 0) + 1
    return [lab if n_label[lab] == 1 else _safe(f"{_set_of(path)}-{lab}")
            for lab, path, _ in entries]


def merge_windows(windows, name=None):
    """Merged field of consecutive windows: time (lambda) weighted; velocity also mass weighted."""
    wt = np.array([max(w.dlambda, 0.0) for w in windows])
    if not np.all(wt > 0):
        wt = np.ones(len(windows))
    wt = wt / wt.sum()
    mass = sum(a * w.mass for a, w in zip(wt, windows))
    mv = sum(a * w.mass[..., None] * w.v for a, w in zip(wt, windows))
    with np.errstate(invalid="ignore", divide="ignore"):
        v = np.where(mass[..., None] > 0, mv / mass[..., None], 0.0)
    sigma = sum(a * w.sigma for a, w in zip(wt, windows))
    nm = name or (windows[0].name if len(windows) == 1 else
                  f"{windows[0].name}..{windows[-1].name}")
    Hs = np.array([w.H for w in windows])
    return Window(nm, windows[0].lambda_begin, windows[-1].lambda_end, v, sigma, mass,
                  float(np.sum(wt * Hs)))
