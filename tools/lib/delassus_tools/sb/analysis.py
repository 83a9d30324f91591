"""Runs the split-bottom analysis of one run and of a set of runs: collects the numbers (for
results.json / report.md) and the arrays the figures need."""
import math

import numpy as np

from . import fit
from .fields import merge_windows


def _f(v):
    """JSON-safe float (nan/inf -> None)."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def clean(obj):
    """Recursively turns numpy scalars/arrays into JSON-safe Python values."""
    if isinstance(obj, dict):
        return {k: clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _f(obj)
    return obj


def _timeseries_summary(run, lam0, lam1):
    ts = run.timeseries
    out = {}
    if "lambda" in ts and len(ts["lambda"]):
        lam = ts["lambda"]
        out["steps"] = int(len(lam))
        out["lambda_final"] = float(lam[-1])
        # steps before the shear also have lambda 0: a window from the start of shear excludes them
        sel = (lam >= lam0) & (lam <= lam1) & (lam > 0)
        for k in ("piston_z", "packing_fraction", "coordination", "fc_iterations", "fc_residual",
                  "n_contacts"):
            if k in ts and len(ts[k]) == len(lam) and sel.any():
                v = ts[k][sel]
                out[k + "_mean"] = float(np.mean(v))
                out[k + "_max"] = float(np.max(v))
        if "piston_z_mean" in out:
            out["H_piston_R_max"] = out.pop("piston_z_mean") / run.r_max
            out.pop("piston_z_max", None)
    return out


SHEAR_STAGE = 3     # /timeseries/stage: 1 compress, 2 settle, 3 preshear, 4 measure
CONVERGED_MAX = 3   # /timeseries/fc_reason: 1-3 converged (rtol, atol, nothing to solve)


def run_cost(run):
    """What the run took, from its per-step records: steps and wall seconds of the preparation
    and of the shear (all runs and restarts the file holds), sweeps per shear step, steps that
    ended unconverged (at -fc_max_it), and wall seconds per unit lambda. On one rank wall = CPU."""
    ts = run.timeseries
    if not all(k in ts for k in ("stage", "seconds_total", "fc_iterations", "fc_reason", "lambda")):
        return None
    stage, sec = ts["stage"], ts["seconds_total"]
    shear = stage >= SHEAR_STAGE
    out = dict(prepare_steps=int((~shear).sum()), prepare_seconds=float(sec[~shear].sum()),
               shear_steps=int(shear.sum()), shear_seconds=float(sec[shear].sum()))
    if shear.any():
        lam = float(ts["lambda"][shear].max())
        it = ts["fc_iterations"][shear]
        out.update(shear_lambda=lam, seconds_per_lambda=out["shear_seconds"] / lam if lam > 0 else None,
                   sweeps_per_step_mean=float(it.mean()), sweeps_per_step_max=int(it.max()),
                   shear_steps_unconverged=int((ts["fc_reason"][shear] > CONVERGED_MAX).sum()),
                   solve_fraction=float(ts["seconds_solve"][shear].sum() / out["shear_seconds"])
                   if "seconds_solve" in ts and out["shear_seconds"] > 0 else None)
    return out


def analyze_window(run, win, opts):
    H = win.H if np.isfinite(win.H) and win.H > 0 else run.H
    prof = fit.profile_fits(run.x, run.z, win, opts)
    top = fit.top_width(run.z, H, prof)
    orth = fit.orthogonal(win, opts, run.x, run.z)
    ok = prof["ok"]
    xc_dev = (float(np.max(np.abs(prof["xc"][ok] - 0.5 * run.lx))) if ok.any() else math.nan)
    return prof, top, orth, xc_dev


def analyze_run(run, opts):
    """All numbers of one run (the merged selected windows are the headline field)."""
    merged = merge_windows(run.windows, name="merged")
    prof, top, orth, xc_dev = analyze_window(run, merged, opts)
    ok = prof["ok"]
    windows, wprofs = [], []
    for w in run.windows:
        p, t, o, xd = analyze_window(run, w, opts)
        wprofs.append((w, p))
        windows.append(dict(name=w.name, lambda_begin=w.lambda_begin, lambda_end=w.lambda_end,
                            H=w.H,
                            W_top=t["W_top"] if t else None,
                            W_top_err=t["W_top_err"] if t else None,
                            qc_rms=t["qc_rms"] if t else None,
                            xc_max_dev=xd, ortho_max=o["max"], ortho_rms=o["rms"]))
    fall = fit.orthogonal_fall(run.windows, opts, run.x, run.z, merge_windows)
    szz = fit.sigma_zz_profile(run.x, run.z, merged, run.lx, run.H, opts, run.r_max, run.g,
                                  run.gravity, run.density, run.pressure, run.ly)
    mass = fit.mass_balance(run.x, run.z, merged, run.H, run.density, run.ly, run.r_max,
                            run.extra.get("grain_mass"), run.extra.get("n_grains"))
    maps, sel = fit.stress_axes(run.x, run.z, merged, opts, prof["fill"])
    stress = fit.stress_summary(maps, sel, merged.mass, opts.gamma_min)
    cm = fit.cell_mask(merged.mass, opts.mass_frac) & (prof["fill"][:, None] >= opts.sigma_row_fill)
    stress["vs_gamma"] = fit.stress_vs_gamma(maps, cm)

    heights = [dict(z=run.z[i], z_over_H=run.z[i] / run.H, fill=prof["fill"][i], n=prof["n"][i],
                    used=prof["ok"][i], xc=prof["xc"][i], xc_err=prof["xc_err"][i],
                    W=prof["W"][i], W_err=prof["W_err"][i], W_moment=prof["W_moment"][i],
                    W_moment_raw=prof["W_moment_raw"][i],
                    dev_max=prof["dev_max"][i], dev_rms=prof["dev_rms"][i])
               for i in range(len(run.z)) if np.isfinite(prof["W"][i])]
    dev_all = prof["dev_max"][ok]
    numbers = dict(
        path=run.path, label=run.label, complete=run.complete, notes=run.notes, provenance=run.provenance,
        sigma_sign_flipped=run.sigma_sign_flipped,
        parameters=dict(lx=run.lx, ly=run.ly, H=run.H, H_source=run.H_source,
                        r_max_m=run.r_max, v_shear_m_per_s=run.v_shear,
                        gravity=run.gravity, pressure_Pa=run.pressure, density=run.density,
                        nx=len(run.x), nz=len(run.z),
                        dx=float(np.median(np.diff(run.x))) if len(run.x) > 1 else None,
                        dz=float(np.median(np.diff(run.z))) if len(run.z) > 1 else None),
        file_attributes=run.extra,
        windows_used=[w.name for w in run.windows],
        lambda_range=[merged.lambda_begin, merged.lambda_end],
        timeseries=_timeseries_summary(run, merged.lambda_begin, merged.lambda_end),
        cost=run_cost(run),
        top=top,
        W_top_trend=fit.window_trend(windows),
        xc=dict(max_abs_dev_from_lx_half=xc_dev,
                mean_dev=(float(np.mean(prof["xc"][ok] - 0.5 * run.lx)) if ok.any() else None)),
        deviation=dict(max_abs_over_v_shear=(float(np.max(dev_all)) if dev_all.size else None),
                       top_layer_max=(prof["dev_max"][top["index_top"]] if top else None),
                       top_layer_rms=(prof["dev_rms"][top["index_top"]] if top else None)),
        orthogonal=dict(merged=orth, fall=fall),
        sigma_zz={k: v for k, v in szz.items() if k not in ("z", "sigma_zz", "used")},
        mass_field=mass,
        stress=stress,
        heights=heights,
        windows=windows,
    )
    arrays = dict(merged=merged, last=run.windows[-1], prof=prof, szz=szz, maps=maps, sel=sel,
                  window_profiles=wprofs)
    numbers["inertial"] = fit.inertial_numbers(clean(numbers))
    return clean(numbers), arrays


def analyze_series(results, h_match):
    """W_top against H for several runs (per gravity group) and the gravity ratio."""
    pts = []
    for r in results:
        t = r["top"]
        if t and t.get("W_top"):
            par = r["parameters"]
            inert = fit.inertial_numbers(r) or {}   # from the numbers: stored analyses have it too
            pts.append(dict(label=r["label"], H=par["H"], W_top=t["W_top"], W_top_err=t["W_top_err"] or 0.0,
                            gravity=par["gravity"], lx=par["lx"], ly=par["ly"], v_shear=par["v_shear_m_per_s"],
                            I_top=inert.get("I_top"), I_mid=inert.get("I_mid"),
                            W_circle=t.get("W_top_circle_fit")))
    # the same power law of the quarter-circle amplitude: a width from every used height, not only the
    # top row's (whose erf W scatters most), so the exponent's dependence on the measure shows
    out = dict(points=pts, fits={}, fits_circle_amplitude={})
    for grav, name in ((False, "no_gravity"), (True, "gravity")):
        grp = [p for p in pts if p["gravity"] == grav]
        out["fits"][name] = fit.power_law([p["H"] for p in grp], [p["W_top"] for p in grp]) if grp else None
        amp = [p for p in grp if p["W_circle"]]
        out["fits_circle_amplitude"][name] = (fit.power_law([p["H"] for p in amp], [p["W_circle"] for p in amp])
                                              if amp else None)
    out["gravity_ratio"] = fit.gravity_ratio(pts, h_match)
    return clean(out)


TRANSIENT_MIN_WINDOWS = 5
PAPER_TRANSIENT_LENGTH = 7.7


def analyze_transient(results):
    """W_top against lambda from the start of shear (runs whose first window begins at lambda < 1
    and that have >= TRANSIENT_MIN_WINDOWS windows), averaged over the runs of each gravity group
    window by window (the paper's Fig. 10c: an ensemble of 20), fitted with the relaxation form.
    None when no run qualifies."""
    out = {}
    for grav, name in ((False, "no_gravity"), (True, "gravity")):
        grp = [r for r in results if r["parameters"]["gravity"] == grav and len(r["windows"]) >= TRANSIENT_MIN_WINDOWS
               and r["windows"][0]["lambda_begin"] is not None and r["windows"][0]["lambda_begin"] < 1.0]
        if not grp:
            continue
        n = min(len(r["windows"]) for r in grp)
        pts, var = [], []
        for k in range(n):
            ws = [r["windows"][k] for r in grp if r["windows"][k]["W_top"] is not None]
            if not ws:
                continue
            W = np.array([w["W_top"] for w in ws])
            if len(W) > 1:
                var.append(float(np.var(W, ddof=1)))
            pts.append(dict(lambda_mid=float(np.mean([0.5 * (w["lambda_begin"] + w["lambda_end"]) for w in ws])),
                            W_top=float(W.mean()), W_top_err=float(ws[0]["W_top_err"] or math.nan), runs=len(W)))
        # The error of a window's ensemble mean from the spread between runs pooled over all windows:
        # of two or three runs a window's own spread is itself noise (two runs that agree by chance
        # would pin the fit to that window). One run: its windows' fit errors.
        if var:
            s = math.sqrt(float(np.mean(var)))
            for p in pts:
                p["W_top_err"] = s / math.sqrt(p["runs"])
        f = fit.relaxation([p["lambda_mid"] for p in pts], [p["W_top"] for p in pts],
                           [p["W_top_err"] for p in pts])
        out[name] = dict(runs=[r["label"] for r in grp], points=pts, fit=f,
                         paper_length=PAPER_TRANSIENT_LENGTH)
    return clean(out) if out else None
