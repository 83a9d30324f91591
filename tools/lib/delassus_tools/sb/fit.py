"""The split-bottom analysis proper: shear-zone fits, widths, orthogonal velocities, sigma_zz and
the stress axes (Ries, Unger, Wolf, PRE 76, 051301 (2007); ../shared/paper/).

Units throughout: lengths in R_max, velocities in v_shear, stresses in Pa, time as lambda.
Every function takes plain arrays (see fields.py for the reader) and returns plain numbers or
arrays, so the tests can check each against a closed form.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import curve_fit
from scipy.special import erf


@dataclass
class Options:
    mass_frac: float = 0.2        # a cell counts if its mass >= mass_frac * median cell mass
    row_fill: float = 0.5         # a height counts for the velocity fits if its mass >= this * median row
    sigma_row_fill: float = 0.9   # ... and for the stresses (which scale with the filled volume)
    central_width: float = 1.0    # sigma_zz(z): columns with |x - Lx/2| <= this (R_max)
    gamma_min: float = 3.0        # stress summary: cells with local shear strain >= this
    min_cells: int = 6            # fewest occupied cells for an erf fit at one height
    max_rel_err: float = 0.5      # a width with sigma_W / W above this is not used
    moment_window: float = 4.0    # second moment over |x - <x>| <= this * W (0: whole row)


# ----------------------------------------------------------------------------- masks

def cell_mask(mass, frac):
    pos = mass[mass > 0]
    if pos.size == 0:
        return np.zeros(mass.shape, bool)
    return mass >= frac * np.median(pos)


def row_fill(mass):
    """Mass of each height row relative to the median occupied row (1 = a full layer)."""
    rows = mass.sum(axis=1)
    pos = rows[rows > 0]
    return rows / np.median(pos) if pos.size else np.zeros_like(rows)


def linfit(x, y):
    """Least squares y = a + b x with standard errors; None with fewer than 3 points."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    n = len(x)
    if n < 3:
        return None
    xm, ym = x.mean(), y.mean()
    sxx = np.sum((x - xm) ** 2)
    if sxx == 0:
        return None
    b = np.sum((x - xm) * (y - ym)) / sxx
    a = ym - b * xm
    res = y - a - b * x
    s2 = np.sum(res ** 2) / (n - 2)
    return dict(slope=b, intercept=a, slope_err=math.sqrt(s2 / sxx),
                intercept_err=math.sqrt(s2 * (1.0 / n + xm ** 2 / sxx)),
                rms_residual=math.sqrt(np.mean(res ** 2)), n=n)


def window_trend(windows):
    """Is the run stationary over its windows: least squares of each window's W_top against its
    mid-lambda, the slope per unit lambda and the change it makes over the windows' span, each with
    its standard error from the windows' scatter about the line. None with fewer than 3 windows."""
    ws = [w for w in windows if w["W_top"] is not None and w["lambda_begin"] is not None and w["lambda_end"] is not None]
    f = linfit([0.5 * (w["lambda_begin"] + w["lambda_end"]) for w in ws], [w["W_top"] for w in ws])
    if f is None:
        return None
    span = (min(w["lambda_begin"] for w in ws), max(w["lambda_end"] for w in ws))
    return dict(slope=f["slope"], slope_err=f["slope_err"], lambda_span=list(span), windows=f["n"],
                change=f["slope"] * (span[1] - span[0]), change_err=f["slope_err"] * (span[1] - span[0]))


# ----------------------------------------------------------------------------- velocity profiles

def erf_profile(x, xc, W):
    """v_y / v_shear = erf((x - x_c) / (sqrt(2) W)): W is the std of the Gaussian shear rate."""
    return erf((x - xc) / (math.sqrt(2.0) * W))


def fit_erf(x, vy):
    """Least-squares fit of erf_profile with x_c and W free. Returns (xc, W, xc_err, W_err) or
    None when the fit fails. Errors are curve_fit's (covariance scaled by the residual)."""
    dx = float(np.median(np.diff(x))) if len(x) > 1 else 1.0
    inner = np.abs(vy) < 0.68                       # |x - xc| < W where erf < erf(1/sqrt2)
    xc0 = float(x[np.argmin(np.abs(vy))])
    W0 = min(max(dx, 0.5 * dx * np.count_nonzero(inner)), 0.25 * (x[-1] - x[0]))
    try:
        popt, pcov = curve_fit(erf_profile, x, vy, p0=[xc0, W0],
                               bounds=([x[0], 1e-3 * dx], [x[-1], x[-1] - x[0]]))
    except (RuntimeError, ValueError):
        return None
    perr = np.sqrt(np.abs(np.diag(pcov))) if np.all(np.isfinite(pcov)) else np.array([np.inf] * 2)
    return float(popt[0]), float(popt[1]), float(perr[0]), float(perr[1])


def moment_width(x, vy, window=4.0, max_iter=50):
    """W and centre from the normalised shear rate g = dv_y/dx (central differences on the
    grid): W^2 = sum (x - <x>)^2 g dx / sum g dx, the moment about its mean.
    The second moment weighs the noise of the flat tails with (x - <x>)^2 (on a whole row it
    can even come out negative), so with window > 0 the sums run over |x - <x>| <= window W only:
    started from the cells where |v_y| < 0.9 v_shear (|x - x_c| < 1.645 W for an erf) and
    iterated until the cell set is stable; truncating a Gaussian at 4 W lowers W by 0.05%.
    Central differences average g over 2 dx, which adds dx^2/3 to W^2; W_corrected removes it.
    Returns (mean, W, W_corrected), nan where undefined."""
    nan3 = (math.nan, math.nan, math.nan)
    if len(x) < 3:
        return nan3
    dx = float(np.median(np.diff(x)))
    g = np.gradient(vy, x)
    w = g * np.gradient(x)
    sel = np.ones(len(x), bool)
    inner = np.abs(vy) < 0.9
    if window > 0 and inner.any():
        c0, W0 = float(np.median(x[inner])), max(dx, float(np.ptp(x[inner])) / (2 * 1.645))
        sel = np.abs(x - c0) <= window * W0
    mean = var = math.nan
    for _ in range(max_iter):
        tot = w[sel].sum()
        if tot <= 0 or np.count_nonzero(sel) < 3:
            return nan3
        mean = float(np.sum(x[sel] * w[sel]) / tot)
        var = float(np.sum((x[sel] - mean) ** 2 * w[sel]) / tot)
        if var <= 0:
            return mean, math.nan, math.nan
        if window <= 0:
            break
        new = np.abs(x - mean) <= window * math.sqrt(var)
        if np.array_equal(new, sel):
            break
        sel = new
    vc = var - dx * dx / 3.0
    return mean, math.sqrt(var), (math.sqrt(vc) if vc > 0 else math.nan)


def quarter_circle(s):
    """W / W_top = sqrt(1 - (1 - z/H)^2)  (paper Eq. (1), \label{circle}); s = z/H clipped to [0, 1]."""
    s = np.clip(np.asarray(s, float), 0.0, 1.0)
    return np.sqrt(1.0 - (1.0 - s) ** 2)


def profile_fits(x, z, win, opts):
    """Per height: erf fit, moment width, deviations. Returns a dict of arrays over z."""
    vy = win.v[..., 1]
    cmask = cell_mask(win.mass, opts.mass_frac)
    fill = row_fill(win.mass)
    nz = len(z)
    dx = float(np.median(np.diff(x))) if len(x) > 1 else 1.0
    out = {k: np.full(nz, np.nan) for k in
           ("xc", "xc_err", "W", "W_err", "W_moment", "W_moment_raw", "xc_moment", "dev_max",
            "dev_rms")}
    out["n"] = np.zeros(nz, int)
    out["ok"] = np.zeros(nz, bool)
    out["fill"] = fill
    out["dev"] = np.full(vy.shape, np.nan)                 # Delta(x) = data - fit, per cell
    for iz in range(nz):
        m = cmask[iz]
        n = int(np.count_nonzero(m))
        out["n"][iz] = n
        if n < opts.min_cells:
            continue
        xs, vs = x[m], vy[iz, m]
        out["xc_moment"][iz], out["W_moment_raw"][iz], out["W_moment"][iz] = moment_width(
            xs, vs, opts.moment_window)
        fit = fit_erf(xs, vs)
        if fit is None:
            continue
        xc, W, exc, eW = fit
        out["xc"][iz], out["W"][iz], out["xc_err"][iz], out["W_err"][iz] = xc, W, exc, eW
        d = vs - erf_profile(xs, xc, W)
        out["dev"][iz, m] = d
        out["dev_max"][iz] = float(np.max(np.abs(d)))
        out["dev_rms"][iz] = float(np.sqrt(np.mean(d ** 2)))
        spans = vs.min() < -0.5 and vs.max() > 0.5       # the row is sheared across
        out["ok"][iz] = (fill[iz] >= opts.row_fill and spans and np.isfinite(eW)
                         and eW <= opts.max_rel_err * W and W >= 0.5 * dx)
    return out


def top_width(z, H, prof):
    """W_top := the erf-fit W at the highest height whose row is full (row_fill), sheared across
    (v_y spans -v_shear/2 .. +v_shear/2), resolved (W >= dx/2) and determined (sigma_W/W <= 0.5).
    Also the quarter-circle comparison over all such heights."""
    ok = np.flatnonzero(prof["ok"])
    if ok.size == 0:
        return None
    it = int(ok[-1])
    Wt = prof["W"][it]
    s = z[ok] / H
    qc = quarter_circle(s)
    r = dict(W_top=Wt, W_top_err=prof["W_err"][it], z_top=z[it], z_top_over_H=z[it] / H,
             W_top_moment=prof["W_moment"][it], index_top=it, n_heights=int(ok.size))
    r["qc_rms"] = float(np.sqrt(np.mean((prof["W"][ok] / Wt - qc) ** 2)))
    Wm_top = prof["W_moment"][it]
    good_m = np.isfinite(prof["W_moment"][ok])
    r["qc_rms_moment"] = (float(np.sqrt(np.mean((prof["W_moment"][ok][good_m] / Wm_top
                                                 - qc[good_m]) ** 2)))
                          if np.isfinite(Wm_top) and good_m.any() else math.nan)
    amp = float(np.sum(prof["W"][ok] * qc) / np.sum(qc * qc))   # one-parameter LSQ W_top
    r["W_top_circle_fit"] = amp
    r["qc_rms_circle_fit"] = float(np.sqrt(np.mean((prof["W"][ok] / amp - qc) ** 2)))
    return r


# ----------------------------------------------------------------------------- orthogonal velocities

def orthogonal(win, opts, x, z):
    """|(v_x, v_z)| / v_shear: its maximum (and where) and its mass-weighted r.m.s."""
    cm = cell_mask(win.mass, opts.mass_frac)
    o = np.hypot(win.v[..., 0], win.v[..., 2])
    if not cm.any():
        return dict(max=math.nan, rms=math.nan, x_at_max=math.nan, z_at_max=math.nan)
    oo = np.where(cm, o, -1.0)
    iz, ix = np.unravel_index(int(np.argmax(oo)), o.shape)
    w = win.mass * cm
    return dict(max=float(o[iz, ix]), rms=float(np.sqrt(np.sum(w * o ** 2) / np.sum(w))),
                x_at_max=float(x[ix]), z_at_max=float(z[iz]))


def orthogonal_fall(windows, opts, x, z, merge):
    """Windows merged in consecutive groups of 1, 2, 4, ...: mean over groups of the largest
    orthogonal velocity against the group's lambda length, and the log-log slope."""
    rows, m, n = [], 1, len(windows)
    while m <= n:
        maxima, lens = [], []
        for i in range(n // m):
            grp = windows[i * m:(i + 1) * m]
            mw = merge(grp)
            maxima.append(orthogonal(mw, opts, x, z)["max"])
            lens.append(mw.dlambda)
        rows.append(dict(group=m, n_groups=len(maxima), dlambda=float(np.mean(lens)),
                         max_mean=float(np.mean(maxima)),
                         max_std=float(np.std(maxima)) if len(maxima) > 1 else math.nan))
        m *= 2
    good = [r for r in rows if r["dlambda"] > 0 and r["max_mean"] > 0]
    fit = None
    if len(good) >= 2:
        lx = np.log([r["dlambda"] for r in good])
        ly = np.log([r["max_mean"] for r in good])
        if len(good) == 2:
            fit = dict(slope=float((ly[1] - ly[0]) / (lx[1] - lx[0])), slope_err=math.nan)
        else:
            f = linfit(lx, ly)
            fit = dict(slope=f["slope"], slope_err=f["slope_err"])
    return dict(groups=rows, loglog=fit)


# ----------------------------------------------------------------------------- sigma_zz

def sigma_zz_profile(x, z, win, lx, H, opts, r_max, g, gravity, density, pressure, ly):
    """sigma_zz(z) at the symmetry plane: mean over the columns with |x - Lx/2| <= central_width
    (at least the nearest one) and the linear fit over full rows."""
    d = np.abs(x - 0.5 * lx)
    cols = d <= max(opts.central_width, d.min() * (1 + 1e-9))
    cm = cell_mask(win.mass, opts.mass_frac)[:, cols]
    szz = win.sigma[:, cols, 2, 2]
    with np.errstate(invalid="ignore"):
        prof = np.where(cm.any(axis=1), np.sum(szz * cm, axis=1) / np.maximum(cm.sum(axis=1), 1),
                        np.nan)
    fill = row_fill(win.mass)
    use = np.isfinite(prof) & cm.all(axis=1) & (fill >= opts.sigma_row_fill)
    out = dict(z=z, sigma_zz=prof, used=use, columns=x[cols].tolist())
    f = linfit(z[use], prof[use])
    out["fit"] = f
    if f is None:
        return out
    zz = z[use]
    mean = float(np.mean(prof[use]))
    out["mean"] = mean
    out["rel_std"] = float(np.std(prof[use]) / mean) if mean else math.nan
    out["slope_Pa_per_m"] = f["slope"] / r_max
    out["slope_err_Pa_per_m"] = f["slope_err"] / r_max
    out["rel_change_over_H"] = f["slope"] * H / mean if mean else math.nan
    out["at_H"] = f["intercept"] + f["slope"] * H
    out["at_0"] = f["intercept"]
    out["pressure"] = pressure
    # cross-check: bulk density from the mass field in the same cells (kg per cell volume)
    dxm, dzm = float(np.median(np.diff(x))) * r_max, float(np.median(np.diff(z))) * r_max
    rho_mass = float(np.mean(win.mass[:, cols][use]) / (dxm * dzm * ly * r_max))
    out["rho_bulk_mass_field"] = rho_mass
    if gravity:
        rho = -out["slope_Pa_per_m"] / g      # d sigma_zz / dz = -rho_bulk g (compression > 0)
        out["rho_bulk_from_slope"] = rho
        out["rho_bulk_from_slope_err"] = out["slope_err_Pa_per_m"] / g
        if np.isfinite(density):
            out["packing_fraction_from_slope"] = rho / density
    if np.isfinite(density):
        out["packing_fraction_mass_field"] = rho_mass / density
    out["z_range"] = [float(zz.min()), float(zz.max())]
    return out


def inertial_numbers(num):
    """The inertial number I = gamma_dot d / sqrt(P / rho_s) of the zone at each used height, from a
    run's numbers (so a stored analysis gives it as well as a run file): gamma_dot the erf
    profile's central rate v_shear sqrt(2/pi) / W(z), P the sigma_zz line fit at the symmetry plane
    at that z, d the mean grain diameter r_min + r_max (radii uniform), rho_s the grain density.
    It is the measure of a rate effect: dense flow is rate-independent for I well below 1e-2.
    Returns I at the top (the highest used height where the fit's P > 0), at the used height
    nearest H/2 and its range; None without W(z), a stress fit or r_min."""
    par, fa = num["parameters"], num.get("file_attributes") or {}
    f = (num.get("sigma_zz") or {}).get("fit")
    r_min, rho = fa.get("r_min"), par.get("density")
    if not f or not r_min or not rho or not num.get("heights"):
        return None
    d = r_min + par["r_max_m"]
    rows = []
    for h in num["heights"]:
        P = f["intercept"] + f["slope"] * h["z"]
        if h["used"] and h["W"] and P > 0:
            rate = par["v_shear_m_per_s"] * math.sqrt(2 / math.pi) / (h["W"] * par["r_max_m"])
            rows.append((h["z"], P, rate * d / math.sqrt(P / rho)))
    if not rows:
        return None
    top = max(rows)
    mid = min(rows, key=lambda r: abs(r[0] - 0.5 * par["H"]))
    I = [r[2] for r in rows]
    return dict(I_top=top[2], z_top=top[0], P_top_Pa=top[1], I_mid=mid[2], z_mid=mid[0], P_mid_Pa=mid[1],
                I_min=min(I), I_max=max(I), d_mean_m=d, heights=len(rows))


# ----------------------------------------------------------------------------- mass field

def mass_balance(x, z, win, H, density, ly, r_max, grain_mass, n_grains):
    """Two checks of the mass field (window mean; lengths in R_max, masses in kg).
    Conservation: every grain centre lies on the grid, so the field summed over all cells is
    the grains' total mass, exact to round-off (`ratio` = 1).
    Bulk packing fraction: the rows inside the packing (0 <= z, top <= H - 1 R_max: below the
    layer against the piston), all columns, over their volume. Binning grain centres into a
    slab counts whole grains, so its relative sampling error is at most ~1/sqrt(n) (Poisson; a
    packing fluctuates less), n the grains in the slab: `count_err` (absolute, on phi)."""
    out = dict(field_kg=float(np.sum(win.mass)), grains_kg=grain_mass, n_grains=n_grains)
    if grain_mass and grain_mass > 0:
        out["ratio"] = out["field_kg"] / grain_mass
    dx, dz = float(np.median(np.diff(x))), float(np.median(np.diff(z)))
    rows = (z - 0.5 * dz >= -1e-9 * dz) & (z + 0.5 * dz <= H - 1.0)
    if not rows.any() or not np.isfinite(density) or not grain_mass or not n_grains:
        return out
    m = float(np.sum(win.mass[rows]))
    vol = np.count_nonzero(rows) * len(x) * dx * dz * ly * r_max ** 3
    n = m / (grain_mass / n_grains)
    phi = m / (density * vol)
    out["bulk"] = dict(z_range=[float(z[rows][0] - 0.5 * dz), float(z[rows][-1] + 0.5 * dz)],
                       packing_fraction=phi, n_grains=n,
                       count_err=phi / math.sqrt(n) if n > 0 else math.nan)
    return out


# ----------------------------------------------------------------------------- stress axes

def wrap_axis_angle(a):
    """Angle between two undirected axes, folded into (-pi/2, pi/2]."""
    return np.pi / 2 - np.mod(np.pi / 2 - a, np.pi)


def stress_axes(x, z, win, opts, fill):
    """The paper's section 'Stresses'. The mean flow is v = v_y(x, z) e_y, so the strain rate
    (paper Eq. (2)) has only the xy and zy entries (1/2) dv_y/dx and (1/2) dv_y/dz; rotating about
    y into (u, y, v) with u along grad v_y leaves only the uy entry (Eq. (3)). The stress frame
    (u', y, v') is fixed by sigma_yv' = 0, i.e. u' along (sigma_xy, sigma_zy) in the (x, z) plane;
    in the critical state the stress takes the form of Eq. (4) (\label{eq-stress}): sigma_u'u' = sigma_yy = P,
    sigma_v'v' = P', sigma_u'v' = 0 and u' = u. alpha is the angle from the u axis to the u' axis.
    The local shear strain is gamma = |grad v_y| t with t = lambda_end R_max / (2 v_shear), i.e.
    |grad (v_y/v_shear)| lambda_end / 2 in R_max units (the flow taken as steady since the start).
    Returns per-cell maps (nan where undefined) and a mask of cells for the summary."""
    cm = cell_mask(win.mass, opts.mass_frac)
    vy = np.where(cm, win.v[..., 1], np.nan)
    gz, gx = np.gradient(vy, z, x)                # cells next to empty ones become nan
    gmag = np.hypot(gx, gz)
    gamma = gmag * win.lambda_end / 2.0
    S = win.sigma
    sxx, szz, sxz, syy = S[..., 0, 0], S[..., 2, 2], S[..., 0, 2], S[..., 1, 1]
    sxy, szy = S[..., 0, 1], S[..., 2, 1]
    th_u = np.arctan2(gz, gx)
    th_s = np.arctan2(szy, sxy)
    alpha = wrap_axis_angle(th_s - th_u)
    c, s = np.cos(th_s), np.sin(th_s)
    suu = c * c * sxx + 2 * c * s * sxz + s * s * szz
    svv = s * s * sxx - 2 * c * s * sxz + c * c * szz
    suv = c * s * (szz - sxx) + (c * c - s * s) * sxz
    with np.errstate(invalid="ignore", divide="ignore"):
        maps = dict(gamma=gamma, alpha_deg=np.degrees(alpha), ratio_vu=svv / suu,
                    ratio_yu=syy / suu, shear_ratio=np.hypot(sxy, szy) / suu,
                    remaining_uv=suv / suu, sigma_uu=suu)
    sel = (cm & np.isfinite(gamma) & (gamma >= opts.gamma_min) & np.isfinite(maps["ratio_vu"])
           & (fill[:, None] >= opts.sigma_row_fill) & (suu > 0))
    return maps, sel


def stress_summary(maps, sel, mass, gamma_min):
    out = dict(gamma_min=gamma_min, n_cells=int(np.count_nonzero(sel)))
    if not sel.any():
        return out
    w = mass[sel]
    for k in ("ratio_vu", "ratio_yu", "alpha_deg", "shear_ratio", "remaining_uv"):
        v = maps[k][sel]
        q1, med, q3 = np.percentile(v, [25, 50, 75])
        out[k] = dict(median=float(med), q1=float(q1), q3=float(q3),
                      mass_mean=float(np.sum(w * v) / np.sum(w)))
    out["abs_alpha_deg_median"] = float(np.median(np.abs(maps["alpha_deg"][sel])))
    return out


def stress_vs_gamma(maps, mask):
    """Medians of the stress ratios and alpha in octave bins of the local shear strain."""
    g = maps["gamma"]
    m = mask & np.isfinite(g) & (g > 0) & np.isfinite(maps["ratio_vu"])
    if not m.any():
        return []
    lo = 2.0 ** math.floor(math.log2(max(g[m].min(), 1e-3)))
    rows = []
    while lo <= g[m].max():
        b = m & (g >= lo) & (g < 2 * lo)
        if np.count_nonzero(b) >= 3:
            rows.append(dict(gamma_lo=lo, gamma_hi=2 * lo, n=int(np.count_nonzero(b)),
                             gamma=float(np.median(g[b])),
                             ratio_vu=float(np.median(maps["ratio_vu"][b])),
                             ratio_yu=float(np.median(maps["ratio_yu"][b])),
                             alpha_deg=float(np.median(maps["alpha_deg"][b])),
                             remaining_uv=float(np.median(maps["remaining_uv"][b]))))
        lo *= 2
    return rows


# ----------------------------------------------------------------------------- several runs

MIN_H_SPAN = 1.25  # a slope from heights closer than this factor is noise over a tiny lever arm


BOOTSTRAP_SAMPLES = 2000
ALTERNATIVE_SLOPES = {"2/3 (paper)": 2.0 / 3.0, "1/2 (diffusive zone)": 0.5}


def power_law(H, W):
    """log W = log c + b log H by least squares; None unless max H / min H >= MIN_H_SPAN.
    With 3 points or more also: a bootstrap of the slope over the runs (resampled with
    replacement; the error bar is half the 16-84 % range, which the few heights of a series make
    honest where the regression's standard error is not), the rms log residual of the free fit
    and of fits with the slope fixed at the alternatives (does a power law fit, and which), the
    local slopes between neighbouring heights and the curvature of log W against log H."""
    lh, lw = np.log(np.asarray(H, float)), np.log(np.asarray(W, float))
    if len(lh) < 2 or np.ptp(lh) < math.log(MIN_H_SPAN):
        return None
    if len(lh) == 2:
        b = float((lw[1] - lw[0]) / (lh[1] - lh[0]))
        return dict(slope=b, slope_err=math.nan, prefactor=float(math.exp(lw[0] - b * lh[0])),
                    n=2)
    f = linfit(lh, lw)
    rng = np.random.default_rng(12345)     # a fixed seed: results.json is reproducible
    boot = []
    for _ in range(BOOTSTRAP_SAMPLES):
        i = rng.integers(0, len(lh), len(lh))
        if np.ptp(lh[i]) >= math.log(MIN_H_SPAN):
            boot.append(linfit(lh[i], lw[i])["slope"])
    lo, hi = np.percentile(boot, [16, 84]) if boot else (math.nan, math.nan)
    alts = {}
    for name, b in ALTERNATIVE_SLOPES.items():
        lc = float(np.mean(lw - b * lh))
        alts[name] = dict(slope=b, prefactor=math.exp(lc),
                          rms_log_residual=float(np.sqrt(np.mean((lw - lc - b * lh) ** 2))))
    return dict(slope=f["slope"], slope_err=f["slope_err"], prefactor=math.exp(f["intercept"]),
                n=f["n"], slope_bootstrap_err=float(0.5 * (hi - lo)),
                slope_bootstrap_range=[float(lo), float(hi)],
                rms_log_residual=f["rms_residual"],
                log_residuals=[float(r) for r in lw - f["intercept"] - f["slope"] * lh],
                fixed_slopes=alts, local_slopes=local_slopes(lh, lw),
                curvature=log_curvature(lh, lw))


HEIGHT_GROUP = 1.1  # runs within this factor in H (seeds of one height) are one height


def _height_groups(lh):
    """Indices of the runs per height, heights ascending."""
    order = np.argsort(lh)
    groups = [[order[0]]]
    for i in order[1:]:
        if lh[i] - lh[groups[-1][0]] < math.log(HEIGHT_GROUP):
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


def _height_means(lh, lw):
    """Per height (runs grouped by _height_groups, ascending): mean log H, mean log W, number of
    runs; and the seed variance of log W, the variance of one height's runs (ddof 1) pooled over
    the heights with two runs or more (nan when none has two)."""
    groups = _height_groups(lh)
    x = np.array([np.mean(lh[g]) for g in groups])
    m = np.array([np.mean(lw[g]) for g in groups])
    n = np.array([len(g) for g in groups], float)
    var = [float(np.var(lw[g], ddof=1)) for g in groups if len(g) > 1]
    return x, m, n, float(np.mean(var)) if var else math.nan


def local_slopes(lh, lw):
    """d log W / d log H between neighbouring heights, from each height's mean log W: a power law
    has one slope at every H, a curved W_top(H) a drifting one. The error from the seed variance
    (each height's mean has it over its number of runs)."""
    x, m, n, s2 = _height_means(lh, lw)
    out = []
    for k in range(len(x) - 1):
        dx = float(x[k + 1] - x[k])
        err = math.sqrt(s2 / n[k] + s2 / n[k + 1]) / dx
        out.append(dict(H_lo=math.exp(x[k]), H_hi=math.exp(x[k + 1]), slope=float(m[k + 1] - m[k]) / dx,
                        slope_err=err, runs=[int(n[k]), int(n[k + 1])]))
    return out


def log_curvature(lh, lw):
    """log W = a + b x + c x^2 with x = log(H / H_mean) over the heights' mean log W, each weighted
    by its number of runs: c = 0 for a power law. The error from the seed variance (a bootstrap
    over the runs sees no noise at a height with one run, and with three heights the quadratic
    goes through every mean); None below three heights."""
    x, m, n, s2 = _height_means(lh, lw)
    if len(x) < 3:
        return None
    x0 = float(np.mean(lh))
    x = x - x0
    A = np.stack([x * x, x, np.ones_like(x)], axis=1)
    N = A.T @ (n[:, None] * A)
    beta = np.linalg.solve(N, A.T @ (n * m))
    cov = s2 * np.linalg.inv(N)
    return dict(c=float(beta[0]), c_err=float(math.sqrt(cov[0, 0])), H_mean=math.exp(x0),
                heights=len(x))


def relaxation(lam, W, W_err=None):
    """W(lambda) = W_inf + A exp(-lambda / ell) by weighted least squares: the transient of the
    shear zone (the paper, Sec. III E and Fig. 10c: ell from the critical zone's growth, lambda ~
    7.7). None with fewer than 5 points or when the fit does not converge."""
    lam, W = np.asarray(lam, float), np.asarray(W, float)
    ok = np.isfinite(lam) & np.isfinite(W)
    sig = None
    if W_err is not None:
        sig = np.asarray(W_err, float)
        ok &= np.isfinite(sig) & (sig > 0)
    if ok.sum() < 5:
        return None
    lam, W = lam[ok], W[ok]
    sig = sig[ok] if sig is not None else None
    model = lambda x, w_inf, a, ell: w_inf + a * np.exp(-x / ell)
    tail = W[lam >= np.median(lam)]
    p0 = (float(np.mean(tail)), float(W[0] - np.mean(tail)), float(max(np.ptp(lam) / 5, 1e-3)))
    try:
        # relative weights, errors scaled by the residuals: few runs make the error bars themselves noisy
        p, cov = curve_fit(model, lam, W, p0=p0, sigma=sig, absolute_sigma=False,
                           bounds=([0.0, -np.inf, 1e-3], [np.inf, np.inf, 10 * np.ptp(lam)]), maxfev=20000)
    except (RuntimeError, ValueError):
        return None
    e = np.sqrt(np.diag(cov)) if np.all(np.isfinite(cov)) else np.full(3, math.nan)
    res = W - model(lam, *p)
    return dict(W_inf=float(p[0]), W_inf_err=float(e[0]), amplitude=float(p[1]), amplitude_err=float(e[1]),
                length=float(p[2]), length_err=float(e[2]), n=int(len(lam)),
                rms_residual=float(np.sqrt(np.mean(res ** 2))))


def height_ratios(nog, yes, h_match):
    """W_top without / with gravity per height: each set's runs grouped into heights (the seeds of
    one height, _height_groups), the ratio of the two heights' mean log W where their mean H agree
    within h_match (relative). Its error from each set's seed variance of log W, as the local slopes
    have it (nan when a set has no height with two runs): a pairing of single runs would carry the
    seed-to-seed scatter of both without saying so."""
    if not nog or not yes:
        return []
    sets = []
    for grp in (nog, yes):
        lh = np.log([r["H"] for r in grp])
        x, m, n, s2 = _height_means(lh, np.log([r["W_top"] for r in grp]))
        sets.append((np.exp(x), m, n, s2))
    (Hn, mn, nn, s2n), (Hg, mg, ng, s2g) = sets
    out = []
    for k, h in enumerate(Hn):
        j = int(np.argmin(np.abs(Hg - h)))
        if abs(Hg[j] - h) <= h_match * h:
            ratio = math.exp(mn[k] - mg[j])
            out.append(dict(H=float(h), H_gravity=float(Hg[j]), runs=[int(nn[k]), int(ng[j])], ratio=ratio,
                            ratio_err=ratio * math.sqrt(s2n / nn[k] + s2g / ng[j])))
    return out


def gravity_ratio(series, h_match):
    """W_top without / with gravity for pairs of runs whose H agree within h_match (relative);
    also the ratio of the prefactors of fits with the slope fixed at 2/3."""
    nog = [r for r in series if not r["gravity"]]
    yes = [r for r in series if r["gravity"]]
    pairs = []
    for a in nog:
        best = min(yes, key=lambda b: abs(b["H"] - a["H"]), default=None)
        if best is not None and abs(best["H"] - a["H"]) <= h_match * a["H"]:
            ratio = a["W_top"] / best["W_top"]
            err = ratio * math.hypot(a["W_top_err"] / a["W_top"], best["W_top_err"] / best["W_top"])
            pairs.append(dict(run=a["label"], run_gravity=best["label"], H=a["H"],
                              H_gravity=best["H"], ratio=ratio, ratio_err=err))
    out = dict(pairs=pairs, per_height=height_ratios(nog, yes, h_match))
    if pairs:
        out["mean_ratio"] = float(np.mean([p["ratio"] for p in pairs]))
    if nog and yes:
        c = [float(np.mean([math.log(r["W_top"]) - 2.0 / 3.0 * math.log(r["H"]) for r in grp]))
             for grp in (nog, yes)]
        out["ratio_fixed_slope_2_3"] = math.exp(c[0] - c[1])
    return out
