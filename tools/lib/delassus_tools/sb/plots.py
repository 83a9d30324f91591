"""PNG figures of the split-bottom analysis, in the manner of the paper's figures 2-6, 8, 9 and 11.
Lengths in R_max, velocities in v_shear, stresses in Pa."""
import math
import os

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import fit  # noqa: E402

plt.rcParams.update({"font.size": 9, "axes.titlesize": 9, "legend.fontsize": 8,
                     "figure.dpi": 110, "savefig.bbox": "tight"})


def _save(fig, outdir, name):
    path = os.path.join(outdir, name)
    fig.savefig(path)
    plt.close(fig)
    return path


def _decorate(ax, xlabel, ylabel, title, legend_loc="best", grid="major"):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc=legend_loc)
    ax.grid(alpha=0.3, which=grid)


def _occupied(run, win, opts):
    return fit.cell_mask(win.mass, opts.mass_frac)


def _ortho_panel(ax, fig, run, win, opts, title):
    cm = _occupied(run, win, opts)
    vx = np.where(cm, win.v[..., 0], np.nan)
    vz = np.where(cm, win.v[..., 2], np.nan)
    mag = np.hypot(vx, vz)
    X, Z = np.meshgrid(run.x, run.z)
    pc = ax.pcolormesh(run.x, run.z, mag, shading="nearest", cmap="viridis")
    step = max(1, len(run.x) // 40)
    sl = (slice(None, None, step), slice(None, None, step))
    ax.quiver(X[sl], Z[sl], vx[sl], vz[sl], color="w", pivot="mid", scale_units="xy",
              angles="xy", scale=np.nanmax(mag) / (1.5 * step * np.median(np.diff(run.x)))
              if np.nanmax(mag) > 0 else 1.0, width=0.003)
    fig.colorbar(pc, ax=ax, label=r"$|(v_x, v_z)|\,/\,v_\mathrm{shear}$")
    ax.set_title(title)
    ax.set_xlabel(r"$x$ [$R_\mathrm{max}$]")
    ax.set_ylabel(r"$z$ [$R_\mathrm{max}$]")
    ax.set_aspect("equal")


def fig_velocity(run, num, arr, opts, outdir):
    merged, last, prof = arr["merged"], arr["last"], arr["prof"]
    fig, axs = plt.subplots(3, 1, figsize=(7.0, 8.2), constrained_layout=True)
    cm = _occupied(run, merged, opts)
    pc = axs[0].pcolormesh(run.x, run.z, np.where(cm, merged.v[..., 1], np.nan), shading="nearest",
                           cmap="RdBu_r", vmin=-1, vmax=1)
    fig.colorbar(pc, ax=axs[0], label=r"$v_y\,/\,v_\mathrm{shear}$")
    ok = prof["ok"]
    axs[0].plot(prof["xc"][ok], run.z[ok], "k-", lw=1.2, label=r"$x_c(z)$ (erf fit)")
    axs[0].plot(prof["xc"][ok] - prof["W"][ok], run.z[ok], "k--", lw=0.8, label=r"$x_c \pm W$")
    axs[0].plot(prof["xc"][ok] + prof["W"][ok], run.z[ok], "k--", lw=0.8)
    axs[0].axvline(0.5 * run.lx, color="0.5", lw=0.6, ls=":", label=r"$L_x/2$")
    axs[0].legend(loc="upper right", framealpha=0.8)
    axs[0].set_title(f"{run.label}: shear velocity, λ = {merged.lambda_begin:g}–{merged.lambda_end:g}")
    axs[0].set_xlabel(r"$x$ [$R_\mathrm{max}$]")
    axs[0].set_ylabel(r"$z$ [$R_\mathrm{max}$]")
    axs[0].set_aspect("equal")
    _ortho_panel(axs[1], fig, run, last, opts,
                 f"orthogonal velocity, one window ({last.name}, Δλ = {last.dlambda:g})")
    _ortho_panel(axs[2], fig, run, merged, opts,
                 f"orthogonal velocity, {len(run.windows)} window(s) merged (Δλ = {merged.dlambda:g})")
    return _save(fig, outdir, f"{run.label}_velocity.png")


def _profile_heights(run, prof, k=4):
    ok = np.flatnonzero(prof["ok"])
    if ok.size == 0:
        return []
    picks = sorted({int(ok[min(len(ok) - 1, int(round(q * (len(ok) - 1))))])
                    for q in np.linspace(0.1, 1.0, k)})
    return picks


def fig_profiles(run, num, arr, opts, outdir):
    merged, prof = arr["merged"], arr["prof"]
    cm = _occupied(run, merged, opts)
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    xf = np.linspace(run.x[0], run.x[-1], 400)
    for c, iz in enumerate(_profile_heights(run, prof)):
        col = f"C{c}"
        m = cm[iz]
        ax.plot(run.x[m], merged.v[iz, m, 1], "o", ms=3, color=col, mfc="none",
                label=f"z = {run.z[iz]:.1f} (z/H = {run.z[iz] / run.H:.2f})")
        ax.plot(xf, fit.erf_profile(xf, prof["xc"][iz], prof["W"][iz]), "-", color=col, lw=1,
                label=f"erf fit: $x_c$ = {prof['xc'][iz]:.2f}, W = {prof['W'][iz]:.2f}")
    if num["top"]:
        half = 5.0 * num["top"]["W_top"]
        ax.set_xlim(max(run.x[0] - 0.5, 0.5 * run.lx - half), min(run.x[-1] + 0.5, 0.5 * run.lx + half))
    _decorate(ax, r"$x$ [$R_\mathrm{max}$]", r"$v_y\,/\,v_\mathrm{shear}$",
              f"{run.label}: velocity profiles and erf fits", "upper left")
    return _save(fig, outdir, f"{run.label}_profiles.png")


def fig_deviation(run, num, arr, opts, outdir):
    prof, top = arr["prof"], num["top"]
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    if top:
        Wt = top["W_top"]
        for iz in np.flatnonzero(prof["ok"]):
            m = np.isfinite(prof["dev"][iz])
            ax.plot((run.x[m] - prof["xc"][iz]) / Wt, prof["dev"][iz, m], ".", color="0.75", ms=2,
                    label="all heights used" if iz == np.flatnonzero(prof["ok"])[0] else None)
        it = top["index_top"]
        m = np.isfinite(prof["dev"][it])
        ax.plot((run.x[m] - prof["xc"][it]) / Wt, prof["dev"][it, m], "o-", ms=3, color="C3", lw=0.8,
                label=f"top layer z = {run.z[it]:.1f}: max |Δ| = {prof['dev_max'][it]:.3f} $v_s$")
    ax.axhline(0, color="k", lw=0.6)
    _decorate(ax, r"$(x - x_c)\,/\,W_\mathrm{top}$", r"$\Delta\,/\,v_\mathrm{shear}$ (data − erf fit)",
              f"{run.label}: deviation from the erf fit", "upper right")
    return _save(fig, outdir, f"{run.label}_deviation.png")


def fig_tail(run, num, arr, opts, outdir):
    """The tail of the top-layer profile, 1 - |v_y|/v_shear against |x - x_c|/W, per window, with
    the Gaussian tail of the erf and a tanh of the same central slope (cf. the paper's Fig. 5)."""
    top = num["top"]
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    if top:
        it = top["index_top"]
        wp = arr["window_profiles"]
        picks = sorted({int(round(i)) for i in np.linspace(0, len(wp) - 1, min(len(wp), 4))})
        for c, i in enumerate(picks):
            w, p = wp[i]
            xc, W = p["xc"][it], p["W"][it]
            if not np.isfinite(W):
                continue
            m = _occupied(run, w, opts)[it]
            xi = (run.x[m] - xc) / W
            tail = 1.0 - np.sign(xi) * w.v[it, m, 1]
            ax.semilogy(np.abs(xi), np.where(tail > 0, tail, np.nan), "o", ms=3, mfc="none",
                        color=f"C{c}", label=f"{w.name}: λ = {w.lambda_begin:g}–{w.lambda_end:g}")
        xi = np.linspace(0, 5, 200)
        ax.semilogy(xi, 1 - fit.erf_profile(xi, 0.0, 1.0), "k-", lw=1, label="erf (Gaussian tail)")
        ax.semilogy(xi, 1 - np.tanh(xi / math.sqrt(math.pi / 2)), "k--", lw=1,
                    label="tanh, same central slope")
        ax.set_ylim(1e-4, 1.5)
        ax.set_xlim(0, 5)
        title = f"{run.label}: tail of the top-layer profile (z = {run.z[it]:.1f})"
    else:
        title = f"{run.label}: no top layer"
    _decorate(ax, r"$|x - x_c|\,/\,W$ (per window)", r"$1 - |v_y|\,/\,v_\mathrm{shear}$", title,
              "lower left", "both")
    return _save(fig, outdir, f"{run.label}_tail.png")


def fig_width(run, num, arr, opts, outdir):
    prof, top = arr["prof"], num["top"]
    fig, axs = plt.subplots(1, 2, figsize=(8.0, 3.6), constrained_layout=True)
    s = np.linspace(0, 1, 200)
    axs[0].plot(s, fit.quarter_circle(s), "k-", lw=1, label=r"quarter circle $\sqrt{1-(1-z/H)^2}$")
    ok = prof["ok"]
    if top:
        Wt, Wm = top["W_top"], top["W_top_moment"]
        axs[0].errorbar(run.z[ok] / run.H, prof["W"][ok] / Wt, yerr=prof["W_err"][ok] / Wt, fmt="o",
                        ms=3, mfc="none", color="C0",
                        label=f"erf fit, $W_{{top}}$ = {Wt:.2f} (rms dev {top['qc_rms']:.3f})")
        if Wm:
            axs[0].plot(run.z[ok] / run.H, prof["W_moment"][ok] / Wm, "s", ms=3, color="C1", mfc="none",
                        label=f"2nd moment, $W_{{top}}$ = {Wm:.2f}")
    axs[0].set_xlabel(r"$z\,/\,H$")
    axs[0].set_ylabel(r"$W(z)\,/\,W_\mathrm{top}$")
    axs[0].set_xlim(0, 1.05)
    axs[0].set_ylim(0, 1.15)
    axs[0].legend(loc="lower right")
    axs[0].grid(alpha=0.3)
    axs[0].set_title(f"{run.label}: width of the shear zone, H = {run.H:.1f}")
    axs[1].errorbar(prof["xc"][ok] - 0.5 * run.lx, run.z[ok], xerr=prof["xc_err"][ok], fmt="o", ms=3,
                    mfc="none", label=r"$x_c(z) - L_x/2$")
    axs[1].axvline(0, color="k", lw=0.6)
    axs[1].axvspan(-1, 1, color="0.9", label=r"$\pm R_\mathrm{max}$")
    axs[1].set_xlabel(r"$x_c - L_x/2$ [$R_\mathrm{max}$]")
    axs[1].set_ylabel(r"$z$ [$R_\mathrm{max}$]")
    axs[1].legend(loc="upper right")
    axs[1].set_title("shear centre")
    return _save(fig, outdir, f"{run.label}_width.png")


def fig_orthogonal_fall(run, num, arr, opts, outdir):
    fall = num["orthogonal"]["fall"]
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    win = num["windows"]
    ax.plot([w["lambda_end"] - w["lambda_begin"] for w in win], [w["ortho_max"] for w in win], ".",
            color="0.6", label="single windows")
    g = [r for r in fall["groups"] if r["max_mean"]]
    if g:
        ax.errorbar([r["dlambda"] for r in g], [r["max_mean"] for r in g],
                    yerr=[r["max_std"] or 0 for r in g], fmt="o-", color="C0",
                    label="windows merged in groups of 1, 2, 4, ...")
        d0, m0 = g[0]["dlambda"], g[0]["max_mean"]
        dd = np.array([d0, g[-1]["dlambda"]])
        if dd[1] > dd[0]:
            ax.plot(dd, m0 * (dd / d0) ** -0.5, "k--", lw=0.8, label=r"slope $-1/2$ (noise)")
    sl = fall.get("loglog")
    ax.set_xscale("log")
    ax.set_yscale("log")
    _decorate(ax, r"averaging window $\Delta\lambda$", r"max $|(v_x, v_z)|\,/\,v_\mathrm{shear}$",
              f"{run.label}: orthogonal velocity" +
              (f" (fitted slope {sl['slope']:.2f})" if sl and sl.get("slope") is not None else ""),
              "lower left", "both")
    return _save(fig, outdir, f"{run.label}_orthogonal_fall.png")


def fig_sigma_zz(run, num, arr, opts, outdir):
    szz = arr["szz"]
    fig, ax = plt.subplots(figsize=(5.0, 3.8))
    depth = run.H - szz["z"]
    m = np.isfinite(szz["sigma_zz"])
    u = szz["used"]
    ax.plot(depth[m & ~u], szz["sigma_zz"][m & ~u], "x", color="0.5", label="not used in the fit")
    ax.plot(depth[u], szz["sigma_zz"][u], "o", mfc="none" if not run.gravity else "C0", color="C0",
            label=("gravity" if run.gravity else "no gravity") + r": $\sigma_{zz}$ at $x = L_x/2$")
    f = szz.get("fit")
    if f:
        zz = np.linspace(0, run.H, 50)
        ax.plot(run.H - zz, f["intercept"] + f["slope"] * zz, "k-", lw=1,
                label=f"linear fit: {num['sigma_zz']['slope_Pa_per_m']:.4g} Pa/m")
    ax.axhline(run.pressure, color="C3", ls=":", lw=1, label=f"piston pressure {run.pressure:g} Pa")
    ax.set_ylim(bottom=0)
    _decorate(ax, r"depth $H - z$ [$R_\mathrm{max}$]", r"$\sigma_{zz}$ [Pa]",
              f"{run.label}: vertical stress at the symmetry plane")
    return _save(fig, outdir, f"{run.label}_sigma_zz.png")


def fig_stress(run, num, arr, opts, outdir):
    maps, sel = arr["maps"], arr["sel"]
    cm = _occupied(run, arr["merged"], opts) & (arr["prof"]["fill"][:, None] >= opts.sigma_row_fill)
    fig = plt.figure(figsize=(7.0, 8.6), constrained_layout=True)
    gs = fig.add_gridspec(3, 1)
    ax0, ax1, ax2 = (fig.add_subplot(gs[i]) for i in range(3))
    r = np.where(cm, maps["ratio_vu"], np.nan)
    pc = ax0.pcolormesh(run.x, run.z, r, shading="nearest", cmap="viridis",
                        vmin=np.nanpercentile(r, 2) if np.isfinite(r).any() else 0,
                        vmax=np.nanpercentile(r, 98) if np.isfinite(r).any() else 1)
    fig.colorbar(pc, ax=ax0, label=r"$\sigma_{v'v'}/\sigma_{u'u'}$")
    gmap = np.where(cm, maps["gamma"], np.nan)
    has_level = np.isfinite(gmap).any() and np.nanmin(gmap) < opts.gamma_min < np.nanmax(gmap)
    if has_level:
        ax0.contour(run.x, run.z, gmap, levels=[opts.gamma_min], colors="w", linewidths=0.8)
    ax0.set_title(f"{run.label}: principal stress ratio (white: γ = {opts.gamma_min:g})")
    a = np.where(cm, maps["alpha_deg"], np.nan)
    pc = ax1.pcolormesh(run.x, run.z, a, shading="nearest", cmap="RdBu_r", vmin=-45, vmax=45)
    fig.colorbar(pc, ax=ax1, label=r"$\alpha$ [deg]")
    if has_level:
        ax1.contour(run.x, run.z, gmap, levels=[opts.gamma_min], colors="k", linewidths=0.8)
    ax1.set_title("angle between stress and strain-rate axes")
    for ax in (ax0, ax1):
        ax.set_xlabel(r"$x$ [$R_\mathrm{max}$]")
        ax.set_ylabel(r"$z$ [$R_\mathrm{max}$]")
        ax.set_aspect("equal")
    g = maps["gamma"]
    m = cm & np.isfinite(g) & (g > 0) & np.isfinite(maps["ratio_vu"])
    ax2.semilogx(g[m], maps["ratio_yu"][m], "+", color="C2", ms=3, alpha=0.4,
                 label=r"$\sigma_{yy}/\sigma_{u'u'}$")
    ax2.semilogx(g[m], maps["ratio_vu"][m], "o", color="C0", ms=2, mfc="none", alpha=0.4,
                 label=r"$\sigma_{v'v'}/\sigma_{u'u'}$")
    bins = num["stress"].get("vs_gamma", [])
    if bins:
        gb = [b["gamma"] for b in bins]
        ax2.semilogx(gb, [b["ratio_vu"] for b in bins], "-", color="C0", lw=1.5, label="median per octave")
        ax2.semilogx(gb, [b["ratio_yu"] for b in bins], "-", color="C2", lw=1.5)
    ax2.axvline(opts.gamma_min, color="0.5", ls=":", lw=0.8)
    ax2.set_xlabel(r"local shear strain $\gamma$")
    ax2.set_ylabel("stress ratio")
    lo, hi = (np.nanpercentile(maps["ratio_vu"][m], [1, 99]) if m.any() else (0.5, 1.5))
    lo2, hi2 = (np.nanpercentile(maps["ratio_yu"][m], [1, 99]) if m.any() else (0.5, 1.5))
    ax2.set_ylim(min(lo, lo2) - 0.05, max(hi, hi2) + 0.05)
    axb = ax2.twinx()
    axb.semilogx(g[m], maps["alpha_deg"][m], "^", color="C3", ms=2, alpha=0.3, label=r"$\alpha$")
    if bins:
        axb.semilogx(gb, [b["alpha_deg"] for b in bins], "-", color="C3", lw=1.5)
    axb.set_ylabel(r"$\alpha$ [deg]", color="C3")
    axb.set_ylim(-45, 45)
    h1, l1 = ax2.get_legend_handles_labels()
    h2, l2 = axb.get_legend_handles_labels()
    ax2.legend(h1 + h2, l1 + l2, loc="lower right", ncol=2)
    ax2.set_title("stress ratios and α against the local shear strain (cf. the paper's Figs. 11-12)")
    ax2.grid(alpha=0.3, which="both")
    return _save(fig, outdir, f"{run.label}_stress.png")


def fig_series_wtop(series, outdir):
    local = {n: f["local_slopes"] for n, f in series["fits"].items() if f and f.get("local_slopes")}
    ratios = (series.get("gravity_ratio") or {}).get("per_height") or []
    panels = 1 + bool(local) + bool(ratios)
    fig, axes = plt.subplots(1, panels, figsize=(5.0 * panels, 4.0), squeeze=False)
    ax, rest = axes[0][0], list(axes[0][1:])
    if local:
        _local_slopes_panel(rest.pop(0), local)
    if ratios:
        _ratio_panel(rest.pop(0), ratios)
    for grav, name, mk in ((False, "no_gravity", "o"), (True, "gravity", "s")):
        pts = [p for p in series["points"] if p["gravity"] == grav]
        if not pts:
            continue
        H = np.array([p["H"] for p in pts])
        W = np.array([p["W_top"] for p in pts])
        col = "C1" if grav else "C0"
        ax.errorbar(H, W, yerr=[p["W_top_err"] for p in pts], fmt=mk, color=col,
                    mfc="none" if not grav else col, label="with gravity" if grav else "no gravity")
        f = series["fits"].get(name)
        if f:
            hh = np.geomspace(H.min(), H.max(), 20)
            sl = f["slope"]
            err = f"{f['slope_err']:.3f}" if f.get("slope_err") is not None else "n/a"
            ax.plot(hh, f["prefactor"] * hh ** sl, "-", color=col, lw=1,
                    label=f"fit: slope {sl:.3f} ± {err}")
        c = math.exp(np.mean(np.log(W) - 2.0 / 3.0 * np.log(H)))   # a guide, not a fit
        hh = np.geomspace(H.min() / 1.15, H.max() * 1.15, 20)
        ax.plot(hh, c * hh ** (2.0 / 3.0), ":", color=col, lw=1,
                label="slope 2/3 (paper), through these points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        axis.set_minor_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    _decorate(ax, r"filling height $H$ [$R_\mathrm{max}$]", r"$W_\mathrm{top}$ [$R_\mathrm{max}$]",
              "top width of the shear zone (cf. the paper's Fig. 9)", "upper left", "both")
    return os.path.basename(_save(fig, outdir, "series_wtop_H.png"))


def _local_slopes_panel(ax, local):
    """d log W_top / d log H between neighbouring heights: flat for a power law."""
    for name, sl in local.items():
        grav = name == "gravity"
        col, mk = ("C1", "s") if grav else ("C0", "o")
        x = [math.sqrt(s["H_lo"] * s["H_hi"]) for s in sl]
        err = [s["slope_err"] if s["slope_err"] is not None and math.isfinite(s["slope_err"]) else 0.0
               for s in sl]   # no seeds to spread: no bar (results.json holds null)
        ax.errorbar(x, [s["slope"] for s in sl], yerr=err, xerr=[[xi - s["H_lo"] for xi, s in zip(x, sl)],
                    [s["H_hi"] - xi for xi, s in zip(x, sl)]], fmt=mk, color=col,
                    mfc=col if grav else "none", capsize=2, label="with gravity" if grav else "no gravity")
    for b, ls, lab in ((2.0 / 3.0, ":", "2/3 (paper)"), (0.5, "--", "1/2 (diffusive zone)")):
        ax.axhline(b, color="0.4", ls=ls, lw=1, label=lab)
    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.xaxis.set_minor_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    _decorate(ax, r"filling height $H$ [$R_\mathrm{max}$] (between neighbouring heights)",
              r"local slope $d\log W_\mathrm{top} / d\log H$",
              "local slopes (error from the seeds' spread)", "best", "both")


def _ratio_panel(ax, per):
    """W_top without / with gravity per height against the paper's 1.2 +- 0.1."""
    H = [math.sqrt(p["H"] * p["H_gravity"]) for p in per]
    err = [p["ratio_err"] if p["ratio_err"] is not None and math.isfinite(p["ratio_err"]) else 0.0 for p in per]
    ax.axhspan(1.1, 1.3, color="0.85", label="paper: 1.2 ± 0.1")
    ax.errorbar(H, [p["ratio"] for p in per], yerr=err, fmt="D", color="C2", capsize=2,
                label="seed means per height")
    for h, p in zip(H, per):
        ax.annotate(" + ".join(map(str, p["runs"])), (h, p["ratio"]), textcoords="offset points",
                    xytext=(4, 4), fontsize=7, color="0.3")
    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.xaxis.set_minor_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    _decorate(ax, r"filling height $H$ [$R_\mathrm{max}$]", r"$W_\mathrm{top}$ without / with gravity",
              "gravity ratio (runs per height: no g + g)", "best", "both")


ROBUST_AXES = (("lx", r"$L_x$ [$R_\mathrm{max}$]", "system width (cf. the paper's Fig. 10a)"),
               ("ly", r"$L_y$ [$R_\mathrm{max}$]", "system length"),
               ("v_shear", r"$v_\mathrm{shear}$ [m/s]", "shear velocity"))


def fig_series_robust(series, outdir):
    """W_top against each parameter the runs vary at (nearly) one filling height: L_x, L_y,
    v_shear (the paper's robustness checks, Fig. 10). None when the runs vary none of them."""
    pts = series["points"]
    axes = [a for a in ROBUST_AXES if len({p.get(a[0]) for p in pts}) > 1]
    if not axes:
        return None
    fig, axs = plt.subplots(1, len(axes), figsize=(3.3 * len(axes), 3.3), constrained_layout=True, squeeze=False)
    for ax, (key, label, title) in zip(axs[0], axes):
        others = [k for k, _, _ in ROBUST_AXES if k != key]
        # the runs that differ from the most common setting of the other parameters only in `key`
        base = max(({tuple(p.get(k) for k in others) for p in pts}),
                   key=lambda b: sum(tuple(p.get(k) for k in others) == b for p in pts))
        sel = sorted((p for p in pts if tuple(p.get(k) for k in others) == base), key=lambda p: p[key])
        for grav, mk in ((False, "o"), (True, "s")):
            g = [p for p in sel if p["gravity"] == grav]
            if g:
                col = "C1" if grav else "C0"
                ax.errorbar([p[key] for p in g], [p["W_top"] for p in g], yerr=[p["W_top_err"] for p in g], fmt=mk,
                            color=col, label="with gravity" if grav else "no gravity")
                xs = sorted({p[key] for p in g})   # the line through the means of the seeds at each value
                ax.plot(xs, [np.mean([p["W_top"] for p in g if p[key] == x]) for x in xs], "-", color=col, lw=1)
                for p in g:
                    ax.annotate(f"H {p['H']:.1f}", (p[key], p["W_top"]), fontsize=6, xytext=(3, 3),
                                textcoords="offset points")
        ax.set_ylim(0, 1.3 * max(p["W_top"] + p["W_top_err"] for p in sel))
        _decorate(ax, label, r"$W_\mathrm{top}$ [$R_\mathrm{max}$]", title, "lower right")
    return os.path.basename(_save(fig, outdir, "series_robust.png"))


def fig_transient(transient, outdir):
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    for name, col in (("no_gravity", "C0"), ("gravity", "C1")):
        t = transient.get(name)
        if not t:
            continue
        lam = np.array([p["lambda_mid"] for p in t["points"]])
        ax.errorbar(lam, [p["W_top"] for p in t["points"]], yerr=[p["W_top_err"] for p in t["points"]],
                    fmt="o", ms=3, color=col, label=f"{name.replace('_', ' ')} ({len(t['runs'])} runs)")
        f = t["fit"]
        if f:
            ll = np.linspace(0.0, lam.max(), 200)
            ax.plot(ll, f["W_inf"] + f["amplitude"] * np.exp(-ll / f["length"]), "-", color=col, lw=1,
                    label=rf"fit: $\ell$ = {f['length']:.1f} ± {f['length_err']:.1f}")
    _decorate(ax, r"shear displacement $\lambda$", r"$W_\mathrm{top}$ [$R_\mathrm{max}$]",
              "relaxation of the top width (cf. the paper's Fig. 10c)")
    return os.path.basename(_save(fig, outdir, "transient_wtop.png"))


def _used_widths(num):
    """z, W, W_err of the heights a run's W_top conditions use (from its numbers: stored analyses too)."""
    hs = [h for h in num["heights"] if h["used"]]
    return (np.array([h["z"] for h in hs]), np.array([h["W"] for h in hs]),
            np.array([h["W_err"] if h["W_err"] is not None else np.nan for h in hs]))


def fig_series_collapse(results, outdir):
    """results: [numbers] -- W(z)/W_top against z/H for all runs."""
    groups = [g for g in (False, True) if any(r["parameters"]["gravity"] == g for r in results)]
    fig, axs = plt.subplots(1, len(groups), figsize=(4.0 * len(groups), 3.6), sharey=True,
                            constrained_layout=True, squeeze=False)
    axs = axs[0]
    s = np.linspace(0, 1, 200)
    for ax, grav in zip(axs, groups):
        ax.plot(s, fit.quarter_circle(s), "k-", lw=1, label="quarter circle")
        for i, num in enumerate(r for r in results if r["parameters"]["gravity"] == grav):
            t, H = num["top"], num["parameters"]["H"]
            if not t:
                continue
            z, W, _ = _used_widths(num)
            ax.plot(z / H, W / t["W_top"], "o", ms=3, mfc="none", color=f"C{i % 10}",
                    label=f"{num['label']} (H = {H:.1f})")
        ax.set_xlabel(r"$z\,/\,H$")
        ax.set_title("with gravity" if grav else "no gravity")
        ax.set_xlim(0, 1.05)
        ax.legend(loc="lower right", fontsize=7)
        ax.grid(alpha=0.3)
    axs[0].set_ylabel(r"$W(z)\,/\,W_\mathrm{top}$")
    axs[0].set_ylim(0, 1.15)
    return os.path.basename(_save(fig, outdir, "series_width_collapse.png"))


def fig_series_sigma_zz(items, outdir):
    """sigma_zz at the symmetry plane against depth for all runs: open symbols without gravity,
    filled with gravity (cf. the paper's Fig. 8)."""
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    for i, (run, num, arr) in enumerate(items):
        szz = arr["szz"]
        u = szz["used"]
        ax.plot(run.H - szz["z"][u], szz["sigma_zz"][u], "o-", ms=3, lw=0.6, color=f"C{i % 10}",
                mfc=f"C{i % 10}" if run.gravity else "none",
                label=f"{run.label} ({'gravity' if run.gravity else 'no gravity'}, H = {run.H:.1f})")
    ax.set_ylim(bottom=0)
    _decorate(ax, r"depth $H - z$ [$R_\mathrm{max}$]", r"$\sigma_{zz}$ at $x = L_x/2$ [Pa]",
              "vertical stress against depth (filled: with gravity)", "best")
    return os.path.basename(_save(fig, outdir, "series_sigma_zz.png"))


def fig_series_width(results, items, opts, outdir):
    """W(z) in R_max against z for all runs (from their numbers), and the top-layer profile v_y(x)
    with its erf fit for those whose files are read (items), side by side (a time-step or
    tolerance study reads here whether the runs agree)."""
    fig, axs = plt.subplots(1, 2, figsize=(9.0, 3.8), constrained_layout=True)
    col = {num["label"]: f"C{i % 10}" for i, num in enumerate(results)}
    for num in results:
        z, W, W_err = _used_widths(num)
        t = num["top"]
        axs[0].errorbar(z, W, yerr=W_err, fmt="o-", ms=3, lw=0.6, mfc="none", color=col[num["label"]],
                        label=f"{num['label']}" + (f": $W_{{top}}$ = {t['W_top']:.2f}" if t else ""))
    for run, num, arr in items:
        prof, t, c = arr["prof"], num["top"], col[num["label"]]
        if not t:
            continue
        iz = t["index_top"]
        m = _occupied(run, arr["merged"], opts)[iz]
        xf = np.linspace(run.x[0], run.x[-1], 400)
        axs[1].plot(run.x[m], arr["merged"].v[iz, m, 1], "o", ms=3, mfc="none", color=c,
                    label=f"{run.label}, z = {run.z[iz]:.1f}")
        axs[1].plot(xf, fit.erf_profile(xf, prof["xc"][iz], prof["W"][iz]), "-", lw=1, color=c)
    _decorate(axs[0], r"$z$ [$R_\mathrm{max}$]", r"$W(z)$ [$R_\mathrm{max}$] (erf fit)",
              "width of the shear zone", "lower right")
    _decorate(axs[1], r"$x$ [$R_\mathrm{max}$]", r"$v_y\,/\,v_\mathrm{shear}$",
              "top-layer profile and erf fit" + ("" if len(items) == len(results) else " (runs read from files)"),
              "upper left")
    return os.path.basename(_save(fig, outdir, "series_width.png"))


def fig_timeseries(run, num, arr, opts, outdir):
    """Filling height, packing fraction, coordination number and solver iterations per step
    against time, with the stages shaded (preparation) and lambda on the shear part."""
    ts = run.timeseries
    if "t" not in ts or not len(ts["t"]):
        return None
    t = ts["t"]
    rows = [(k, lab) for k, lab in (("piston_z", r"$H$ [$R_\mathrm{max}$]"), ("packing_fraction", r"$\phi$"),
                                     ("coordination", "coordination"), ("fc_iterations", "fc iterations / step"))
            if k in ts and len(ts[k]) == len(t)]
    fig, axs = plt.subplots(len(rows), 1, figsize=(7.0, 1.7 * len(rows)), sharex=True, constrained_layout=True)
    axs = np.atleast_1d(axs)
    stage = ts.get("stage")
    for ax, (k, lab) in zip(axs, rows):
        y = ts[k] / run.r_max if k == "piston_z" else ts[k]
        ax.plot(t, y, "-", lw=0.6, color="C0")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        if stage is not None and len(stage) == len(t):
            prep = stage <= 2
            if prep.any():
                ax.axvspan(t[0], t[prep][-1], color="0.9", zorder=0)
        if k != "fc_iterations" and stage is not None and (stage >= 3).any():
            sh = stage >= 3
            lo, hi = np.percentile(y[sh], [0.5, 99.5])
            pad = 0.5 * (hi - lo) + 1e-12
            ax.set_ylim(lo - pad, hi + pad)
    axs[-1].set_xlabel("t [s] (grey: compression and settling; shear after)")
    if "lambda" in ts and stage is not None and (stage >= 3).any():
        sh = np.flatnonzero(stage >= 3)
        t0, t1, l1 = t[sh[0]], t[sh[-1]], ts["lambda"][sh[-1]]
        sec = axs[0].secondary_xaxis("top", functions=(lambda x: (x - t0) * l1 / (t1 - t0),
                                                       lambda l: t0 + l * (t1 - t0) / l1))
        sec.set_xlabel(r"$\lambda$")
    axs[0].set_title(f"{run.label}: time series")
    return _save(fig, outdir, f"{run.label}_timeseries.png")


RUN_FIGURES = (("velocity field", fig_velocity), ("profiles", fig_profiles),
               ("deviation", fig_deviation), ("tail", fig_tail), ("width", fig_width),
               ("orthogonal velocity", fig_orthogonal_fall), ("sigma_zz", fig_sigma_zz),
               ("stress", fig_stress), ("time series", fig_timeseries))


def run_figures(run, num, arr, opts, outdir):
    figs = {name: f(run, num, arr, opts, outdir) for name, f in RUN_FIGURES}
    return {name: os.path.basename(p) for name, p in figs.items() if p}
