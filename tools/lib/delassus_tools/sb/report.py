"""report.md and results.json of the split-bottom analysis."""
import json
import os
from . import fit

UNITS = ("Lengths are in units of the largest grain radius R_max (x, z, W, H, L_x), velocities in "
         "units of v_shear, stresses in Pa, time as the shear displacement "
         "λ = 2 v_shear t / R_max.")

DEFINITIONS = {
    "W": "erf fit at each height: v_y(x) = v_shear erf((x - x_c)/(sqrt(2) W)), x_c and W free "
         "(scipy curve_fit; ± is the fit's standard error).",
    "W_moment": "sqrt of the second moment, about its mean, of the shear rate dv_y/dx "
                "(central differences on the grid), summed over |x - <x>| <= moment_window W "
                "(iterated; 0 = the whole row), with the dx^2/3 that central differences add to "
                "W^2 removed (W_moment_raw in results.json keeps it).",
    "W_top": "the erf-fit W at the highest height whose row holds at least row_fill of a median "
             "row's mass, whose v_y spans -v_shear/2..+v_shear/2, with W >= dx/2 and "
             "sigma_W/W <= max_rel_err.",
    "used heights": "heights satisfying the W_top conditions; they enter the quarter-circle "
                    "r.m.s. and max |x_c - L_x/2|.",
    "qc_rms": "r.m.s. over used heights of W(z)/W_top - sqrt(1 - (1 - z/H)^2) (paper Eq. (1)).",
    "W_top_circle_fit": "one-parameter least-squares amplitude of the quarter circle through all "
                        "used W(z); qc_rms_circle_fit is the r.m.s. relative to it.",
    "Delta": "data - erf fit per cell, in units of v_shear.",
    "orthogonal": "|(v_x, v_z)|/v_shear over cells with mass >= mass_frac x the median cell; the "
                  "fall merges consecutive windows in groups of 1, 2, 4, ... (mass and Δλ "
                  "weighted) and reports the mean over groups of the maximum.",
    "inertial number": "I = gamma_dot d / sqrt(P / rho_s) per used height: gamma_dot = v_shear "
                       "sqrt(2/pi) / W (the erf profile's central rate), P the sigma_zz line fit at z, "
                       "d = r_min + r_max, rho_s the grain density.",
    "sigma_zz": "mean of sigma_zz over the columns with |x - L_x/2| <= central_width, linear fit "
                "over rows with at least sigma_row_fill of a median row's mass (compression "
                "positive; with gravity rho_bulk = -(d sigma_zz/dz)/g).",
    "stress axes": "paper section 'Stresses': u along grad v_y in the (x,z) plane (strain-rate "
                   "frame, paper Eqs. (2)-(3)); u' from sigma_yv' = 0, i.e. along (sigma_xy, sigma_zy); "
                   "alpha = angle from u to u' folded to (-90, 90] deg; ratios sigma_v'v'/sigma_u'u', "
                   "sigma_yy/sigma_u'u', sigma_u'v'/sigma_u'u' (paper Eq. (4): 1, 1-ish, 0 "
                   "in the critical state); gamma = |grad v_y| t (t from the start of shear to the "
                   "window end); the summary takes cells with gamma >= gamma_min.",
}


def _fmt(v, nd=4):
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return f"{v:.{nd}g}"
    return str(v)


def _pm(v, e, nd=4):
    return _fmt(v, nd) + (f" ± {_fmt(e, 2)}" if e is not None else "")


def _table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(_fmt(c) if not isinstance(c, str) else c for c in r) + " |"
            for r in rows]
    return "\n".join(out)


def _provenance_lines(prov):
    """Commit and solver of each run that made the file (its /provenance records)."""
    if not prov:
        return ["Made by: not recorded (a file written before schema version 2).", ""]
    L = ["Made by:", ""]
    for r in prov:
        st = "; ".join(f"{s.get('stage')} from step {s.get('step')}: {s.get('fc_type')} rtol {s.get('fc_rtol'):g} "
                       f"atol {s.get('fc_atol'):g} max_it {s.get('fc_max_it')}, dt {s.get('dt'):g} s"
                       for s in r["stages"])
        L.append(f"- {r['run']}: commit `{r.get('git_commit', '?')}` ({r.get('build_type', '?')}); {st}")
    return L + [""]


def _run_section(num, figs):
    p, t, sz, st = num["parameters"], num["top"], num["sigma_zz"], num["stress"]
    o = num["orthogonal"]
    L = [f"## Run `{num['label']}`", "", f"File: `{num['path']}`; windows used: "
         f"{', '.join(num['windows_used'])} (λ = {_fmt(num['lambda_range'][0])} – "
         f"{_fmt(num['lambda_range'][1])}).", ""]
    if num.get("stored_analysis"):
        L += [f"Numbers as stored in `{num['stored_analysis']}` (an earlier analysis of that file), not re-analysed.", ""]
    L += _provenance_lines(num.get("provenance", []))
    if not num["complete"]:
        L += ["**Warning: the file is not marked complete (`complete` != 1).**", ""]
    for n in num["notes"]:
        L += [f"**Note:** {n}", ""]
    L += [_table(["parameter", "value"], [
        ["L_x [R_max]", p["lx"]], ["L_y [R_max]", p["ly"]],
        ["H [R_max]", f"{_fmt(p['H'])} ({p['H_source']})"],
        ["R_max [m]", p["r_max_m"]], ["v_shear [m/s]", p["v_shear_m_per_s"]],
        ["gravity", p["gravity"]], ["piston pressure [Pa]", p["pressure_Pa"]],
        ["grid nx × nz", f"{p['nx']} × {p['nz']}"], ["dx, dz [R_max]", f"{_fmt(p['dx'])}, {_fmt(p['dz'])}"],
    ] + [[f"/fields attribute {k} (SI, as stored)", v] for k, v in num["file_attributes"].items()]
      + [[f"timeseries: {k}", v] for k, v in num["timeseries"].items()]), ""]
    c = num.get("cost")
    if c:
        L += [f"Cost (wall seconds; on one rank also CPU): preparation {c['prepare_steps']} steps, "
              f"{_fmt(c['prepare_seconds'], 4)} s; shear {c['shear_steps']} steps, {_fmt(c['shear_seconds'], 4)} s"
              + (f" to λ = {_fmt(c['shear_lambda'], 4)}: {_fmt(c['seconds_per_lambda'], 3)} s per unit λ, "
                 f"{_fmt(c['sweeps_per_step_mean'], 4)} sweeps per step (max {c['sweeps_per_step_max']}), "
                 f"{c['shear_steps_unconverged']} steps unconverged" if "shear_lambda" in c else "") + ".", ""]
    rows = []
    if t:
        rows += [
            ["W_top (erf fit) [R_max]", _pm(t["W_top"], t["W_top_err"]),
             f"at z = {_fmt(t['z_top'])} (z/H = {_fmt(t['z_top_over_H'], 3)})"],
            ["W_top (second moment) [R_max]", _fmt(t["W_top_moment"]), "same height"],
            ["W_top (quarter-circle amplitude fit) [R_max]", _fmt(t["W_top_circle_fit"]),
             f"{t['n_heights']} heights"],
            ["r.m.s. of W/W_top − quarter circle (erf W)", _fmt(t["qc_rms"]), "paper: collapse on the circle"],
            ["r.m.s. of W/W_top − quarter circle (moment W)", _fmt(t["qc_rms_moment"]), ""],
            ["r.m.s. relative to the fitted circle", _fmt(t["qc_rms_circle_fit"]), ""]]
    tr = num.get("W_top_trend")
    if tr:
        rows += [["W_top trend over the windows [R_max per unit λ]", _pm(tr["slope"], tr["slope_err"]),
                  f"change over λ {_fmt(tr['lambda_span'][0])}–{_fmt(tr['lambda_span'][1])}: "
                  f"{_pm(tr['change'], tr['change_err'])} ({tr['windows']} windows; 0 when stationary)"]]
    d = num["deviation"]
    rows += [
        ["max over heights of max |x_c − L_x/2| [R_max]", _fmt(num["xc"]["max_abs_dev_from_lx_half"]),
         "issue: < 1 grain radius"],
        ["mean x_c − L_x/2 [R_max]", _fmt(num["xc"]["mean_dev"]), ""],
        ["max |Δ|/v_shear, all used heights", _fmt(d["max_abs_over_v_shear"]), "paper: ≈ 0.02 near the centre"],
        ["max |Δ|/v_shear, top layer", _fmt(d["top_layer_max"]), ""],
        ["r.m.s. Δ/v_shear, top layer", _fmt(d["top_layer_rms"]), ""],
        ["max |(v_x,v_z)|/v_shear, merged windows", _fmt(o["merged"]["max"]),
         f"at x = {_fmt(o['merged']['x_at_max'])}, z = {_fmt(o['merged']['z_at_max'])}; "
         "paper: ≈ 1/200 = 0.005 (10^5 grains, Δλ = 60)"],
        ["mass-weighted r.m.s. |(v_x,v_z)|/v_shear, merged", _fmt(o["merged"]["rms"]), ""],
        ["log-log slope of max orthogonal velocity vs Δλ",
         _pm(o["fall"]["loglog"]["slope"], o["fall"]["loglog"]["slope_err"]) if o["fall"]["loglog"] else "n/a",
         "−1/2 for uncorrelated noise"]]
    if sz.get("fit"):
        f = sz["fit"]
        rows += [
            ["σ_zz mean at x = L_x/2 [Pa]", _fmt(sz["mean"]), f"piston pressure {_fmt(sz['pressure'])} Pa"],
            ["σ_zz relative std over z", _fmt(sz["rel_std"]), ""],
            ["dσ_zz/dz [Pa/m]", _pm(sz["slope_Pa_per_m"], sz["slope_err_Pa_per_m"]),
             "paper: ≈ 0 without gravity, −ρ_bulk g with gravity"],
            ["dσ_zz/dz [Pa/R_max], intercept at z = 0 [Pa]",
             f"{_pm(f['slope'], f['slope_err'])}, {_pm(f['intercept'], f['intercept_err'])}", ""],
            ["slope × H / mean (relative change over the height)", _fmt(sz["rel_change_over_H"]), ""],
            ["σ_zz(H) from the fit [Pa]", _fmt(sz["at_H"]), "≈ piston pressure"],
            ["ρ_bulk from the mass field [kg/m³]", _fmt(sz["rho_bulk_mass_field"]), "cross-check"]]
        if "rho_bulk_from_slope" in sz:
            rows += [["ρ_bulk = −slope/g [kg/m³]", _pm(sz["rho_bulk_from_slope"], sz["rho_bulk_from_slope_err"]), ""]]
        for k in ("packing_fraction_from_slope", "packing_fraction_mass_field"):
            if k in sz:
                rows += [[k.replace("_", " "), _fmt(sz[k]), ""]]
    inert = num.get("inertial")
    if inert:
        rows += [[f"inertial number I at z = {_fmt(inert['z_mid'], 3)} (≈ H/2), at the top z = {_fmt(inert['z_top'], 3)}",
                  f"{_fmt(inert['I_mid'], 3)}, {_fmt(inert['I_top'], 3)} (range {_fmt(inert['I_min'], 3)}–{_fmt(inert['I_max'], 3)})",
                  f"σ_zz fit there {_fmt(inert['P_mid_Pa'], 3)}, {_fmt(inert['P_top_Pa'], 3)} Pa; rate-independent for I ≪ 1e-2"]]
    mf = num.get("mass_field") or {}
    if mf.get("ratio") is not None:
        rows += [["mass field summed / grains' mass", _fmt(mf["ratio"], 10), "1: every grain centre on the grid"]]
    if mf.get("bulk"):
        b = mf["bulk"]
        rows += [[f"φ of the mass field, rows z = {_fmt(b['z_range'][0], 3)}–{_fmt(b['z_range'][1], 3)}",
                  _pm(b["packing_fraction"], b["count_err"]), f"{_fmt(b['n_grains'], 4)} grains; ± counting"]]
    if st.get("n_cells"):
        def q(k):
            v = st[k]
            return f"{_fmt(v['median'])} [{_fmt(v['q1'], 3)}, {_fmt(v['q3'], 3)}], mass mean {_fmt(v['mass_mean'])}"
        rows += [
            [f"σ_v'v'/σ_u'u' (median [quartiles], γ ≥ {_fmt(st['gamma_min'])}, {st['n_cells']} cells)",
             q("ratio_vu"), "paper: ≈ 0.9"],
            ["σ_yy/σ_u'u'", q("ratio_yu"), "paper: ≈ 1"],
            ["α [deg]", q("alpha_deg"), "paper: → 0 for large γ"],
            ["median |α| [deg]", _fmt(st["abs_alpha_deg_median"]), ""],
            ["σ_u'v'/σ_u'u'", q("remaining_uv"), "paper: → 0"],
            ["σ_u'y/σ_u'u' (shear stress ratio)", q("shear_ratio"), ""]]
    else:
        rows += [["stress ratios", f"no cell with γ ≥ {_fmt(st['gamma_min'])}", ""]]
    L += ["### Results", "", _table(["quantity", "value", "note / paper"], rows), ""]
    L += ["### Per height (merged windows)", "",
          _table(["z", "z/H", "row fill", "cells", "used", "x_c", "W (erf)", "W (moment)",
                  "max |Δ|/v_s", "rms Δ/v_s"],
                 [[h["z"], h["z_over_H"], h["fill"], h["n"], h["used"], _pm(h["xc"], h["xc_err"]),
                   _pm(h["W"], h["W_err"]), h["W_moment"], h["dev_max"], h["dev_rms"]]
                  for h in num["heights"]]), ""]
    L += ["### Per window", "",
          _table(["window", "λ begin", "λ end", "H", "W_top", "qc rms", "max |x_c − L_x/2|",
                  "max |(v_x,v_z)|/v_s", "rms |(v_x,v_z)|/v_s"],
                 [[w["name"], w["lambda_begin"], w["lambda_end"], w["H"], _pm(w["W_top"], w["W_top_err"]),
                   w["qc_rms"], w["xc_max_dev"], w["ortho_max"], w["ortho_rms"]]
                  for w in num["windows"]]), ""]
    L += ["### Orthogonal velocity against the averaging window", "",
          _table(["windows per group", "groups", "Δλ", "mean of max |(v_x,v_z)|/v_s", "std"],
                 [[r["group"], r["n_groups"], r["dlambda"], r["max_mean"], r["max_std"]]
                  for r in o["fall"]["groups"]]), ""]
    if st.get("vs_gamma"):
        L += ["### Stress against the local shear strain γ (medians per octave)", "",
              _table(["γ range", "cells", "median γ", "σ_v'v'/σ_u'u'", "σ_yy/σ_u'u'", "α [deg]",
                      "σ_u'v'/σ_u'u'"],
                     [[f"{_fmt(b['gamma_lo'], 3)}–{_fmt(b['gamma_hi'], 3)}", b["n"], b["gamma"],
                       b["ratio_vu"], b["ratio_yu"], b["alpha_deg"], b["remaining_uv"]]
                      for b in st["vs_gamma"]]), ""]
    if figs:
        L += ["### Figures", ""]
        L += [f"![{k}](figures/{v})" for k, v in figs.items()]
        L += [""]
    return "\n".join(L)


def _series_section(series, figs):
    L = ["## Several runs: W_top against H", "",
         _table(["run", "gravity", "L_x × L_y [R_max]", "v_shear [m/s]", "H [R_max]", "W_top [R_max]",
                 "inertial number I at H/2, top"],
                [[p["label"], p["gravity"], f"{_fmt(p.get('lx'))} × {_fmt(p.get('ly'))}", p.get("v_shear"), p["H"],
                  _pm(p["W_top"], p["W_top_err"]), f"{_fmt(p.get('I_mid'), 2)}, {_fmt(p.get('I_top'), 2)}"]
                 for p in series["points"]]), ""]
    rows = []
    for name, f in series["fits"].items():
        rows.append([name.replace("_", " "),
                     _pm(f["slope"], f["slope_err"]) if f else f"n/a (needs 2 heights at least {fit.MIN_H_SPAN}x apart)",
                     _fmt(f["prefactor"]) if f else "n/a", f["n"] if f else 0])
    L += ["Power law W_top = c H^b (least squares in log-log; paper: b ≈ 2/3):", "",
          _table(["group", "slope b", "prefactor c", "number of runs"], rows), ""]
    names = list(fit.ALTERNATIVE_SLOPES)  # the columns: one definition, each fit read by name

    def residuals(f):   # rms log residual of the free fit, then of each fixed slope
        fixed = f.get("fixed_slopes", {})
        return [_fmt(f.get("rms_log_residual"))] + [_fmt(fixed[n]["rms_log_residual"]) if n in fixed else "n/a"
                                                     for n in names]
    alt = [[name.replace("_", " "), _pm(f["slope"], f["slope_bootstrap_err"])] + residuals(f)
           for name, f in series["fits"].items() if f and "slope_bootstrap_err" in f]
    if alt:
        L += ["Slope with its bootstrap error (runs resampled; half the 16-84 % range) and the rms "
              "log residual of the free fit and of fits with the slope fixed:", "",
              _table(["group", "slope b (bootstrap)", "rms, free b"] + [f"rms, b = {n}" for n in names], alt), ""]
    amp = [[name.replace("_", " "), _pm(f["slope"], f["slope_err"]), _pm(f["slope"], f.get("slope_bootstrap_err"))]
           + residuals(f) for name, f in (series.get("fits_circle_amplitude") or {}).items() if f]
    if amp:
        L += ["The same power law of the quarter-circle amplitude (W_top_circle_fit: a width from every used "
              "height, not only the top row's):", "",
              _table(["group", "slope b (fit)", "slope b (bootstrap)", "rms, free b"]
                     + [f"rms, b = {n}" for n in names], amp), ""]
    local = [[name.replace("_", " "), f"{_fmt(s['H_lo'])} → {_fmt(s['H_hi'])}", " + ".join(map(str, s["runs"])),
              _pm(s["slope"], s["slope_err"])]
             for name, f in series["fits"].items() if f for s in f.get("local_slopes", [])]
    if local:
        L += ["Local slopes between neighbouring heights (a power law has one slope at every H; the error "
              "from the spread of the seeds at each height):", "",
              _table(["group", "H", "runs", "d log W / d log H"], local), ""]
    curv = [[name.replace("_", " "), f["curvature"]["heights"], _fmt(f["curvature"]["H_mean"]),
             _pm(f["curvature"]["c"], f["curvature"]["c_err"])]
            for name, f in series["fits"].items() if f and f.get("curvature")]
    if curv:
        L += ["Curvature: log W = a + b x + c x² with x = log(H / H_mean) over the heights' mean log W "
              "(c = 0 for a power law; the error from the spread of the seeds):", "",
              _table(["group", "heights", "H_mean", "c"], curv), ""]
    gr = series["gravity_ratio"]
    if gr["pairs"]:
        L += ["W_top without / with gravity for runs of equal H (paper: 1.2 ± 0.1):", "",
              _table(["run (no gravity)", "run (gravity)", "H", "H (gravity)", "ratio"],
                     [[p["run"], p["run_gravity"], p["H"], p["H_gravity"], _pm(p["ratio"], p["ratio_err"])]
                      for p in gr["pairs"]]), "",
              f"Mean ratio: {_fmt(gr.get('mean_ratio'))}.", ""]
    else:
        L += ["No pair of runs without/with gravity at equal H.", ""]
    if gr.get("per_height"):
        L += ["W_top without / with gravity per height, from each height's seeds (geometric mean; the "
              "error from the seed spread, as the local slopes):", "",
              _table(["H", "H (gravity)", "runs", "ratio"],
                     [[_fmt(p["H"]), _fmt(p["H_gravity"]), " + ".join(map(str, p["runs"])),
                       _pm(p["ratio"], p["ratio_err"])] for p in gr["per_height"]]), ""]
    if "ratio_fixed_slope_2_3" in gr:
        L += [f"Ratio of the prefactors of fits with the slope fixed at 2/3: "
              f"{_fmt(gr['ratio_fixed_slope_2_3'])}.", ""]
    if figs:
        L += [f"![{k}](figures/{v})" for k, v in figs.items()] + [""]
    return "\n".join(L)


def _transient_section(transient, figs):
    L = ["## Transient: W_top against lambda from the start of shear", "",
         "Fit W_top(lambda) = W_inf + A exp(-lambda / ell), windows averaged over the runs "
         "(paper: ell ~ 7.7 from the critical zone's growth, Fig. 10c):", ""]
    rows = []
    for name, t in transient.items():
        f = t["fit"]
        rows.append([name.replace("_", " "), len(t["runs"]), len(t["points"]),
                     _pm(f["W_inf"], f["W_inf_err"]) if f else "no fit",
                     _pm(f["amplitude"], f["amplitude_err"]) if f else "",
                     _pm(f["length"], f["length_err"]) if f else "", _fmt(f["rms_residual"]) if f else ""])
    L += [_table(["group", "runs", "windows", "W_inf [R_max]", "A [R_max]", "ell", "rms residual"], rows), ""]
    if figs:
        L += [f"![{k}](figures/{v})" for k, v in figs.items()] + [""]
    return "\n".join(L)


def write(outdir, runs, series, figs, analysis_options, argv, transient=None):
    """runs: [numbers]; figs: {'runs': {label: {...}}, 'series': {...}, 'transient': {...}}"""
    os.makedirs(outdir, exist_ok=True)
    data = dict(units=UNITS, definitions=DEFINITIONS, analysis_options=analysis_options,
                command=argv, runs=runs, series=series, transient=transient, figures=figs)
    with open(os.path.join(outdir, "results.json"), "w") as f:
        json.dump(data, f, indent=1, allow_nan=False)
    L = ["# Split-bottom shear-zone analysis", "", UNITS, "",
         f"Command: `{' '.join(argv)}`", "",
         "Analysis options: " + ", ".join(f"{k} = {v}" for k, v in analysis_options.items()), "",
         "## Definitions", ""]
    L += [f"- **{k}**: {v}" for k, v in DEFINITIONS.items()] + [""]
    for r in runs:
        L += [_run_section(r, figs.get("runs", {}).get(r["label"])), ""]
    if series is not None:
        L += [_series_section(series, figs.get("series")), ""]
    if transient is not None:
        L += [_transient_section(transient, figs.get("transient")), ""]
    with open(os.path.join(outdir, "report.md"), "w") as f:
        f.write("\n".join(L))
