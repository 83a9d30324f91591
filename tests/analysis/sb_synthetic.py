"""Synthetic split-bottom run files with known fields, written in the format of
tools/lib/delassus_tools/sb/fields.py, built here independently of the analysis code.

Fields (lengths in R_max, the file in SI):
  v_y = v_shear erf((x - x_c) / (sqrt(2) W(z))) + noise, W(z) = W_top sqrt(1 - (1 - z/H)^2)
        (or W_top (z/H)^p with width_power=p);
  (v_x, v_z) = a_k v_shear f(x, z) (cos phi, sin phi) in window k: a vortex of largest magnitude
        exactly a_k v_shear at the cell (x0, z0);
  sigma = P(z) S / S_zz with S the tensor of the paper's Eq. (4) (eq-stress) in the frame (u', y, v')
        turned by alpha from the strain-rate frame (u, y, v) of the exact v_y: sigma_u'u' = 1,
        sigma_yy = ratio_yu, sigma_v'v' = ratio_vu, sigma_u'y = tau; so sigma_zz = P(z) exactly,
        P = pressure (+ rho_bulk g (H - z) with gravity), times (1 + stress_noise xi) per cell;
  mass = rho_bulk dx dz ly (times the filled fraction of the cell below H).
"""
import math

import h5py
import numpy as np
from scipy.special import erf

R = 1e-3
VS = 0.007
G = 9.81


def width_profile(z, H, W_top, width_power=None):
    s = np.clip(z / H, 0.0, 1.0)
    if width_power is not None:
        return W_top * s ** width_power
    return W_top * np.sqrt(1.0 - (1.0 - s) ** 2)


def write_run(path, *, lx=80.0, ly=25.0, H=25.6, W_top=6.0, xc=40.3, dx=1.0, dz=1.0,
              noise=0.003, n_windows=8, dlambda=20.0, lambda0=100.0, gravity=False,
              pressure=None, density=2400.0, phi=0.6, alpha_deg=5.0, ratio_vu=0.9,
              ratio_yu=1.0, tau=-0.35, stress_noise=0.002, ortho_amp=0.005, seed=1,
              width_power=None, complete=1, with_fields=True, with_windows=True,
              sigma_sign=1.0, window_H=True, H_attr=None, window_W_top=None, prepare_rows=0):
    """Writes the file and returns the truth (a dict) the analysis should recover.
    window_W_top: optional function of a window's mid lambda giving that window's W_top (a
    transient); the stresses keep the frame of W_top. prepare_rows: time-series rows before the
    shear (lambda 0, the piston still at twice H, as while the gas is compressed)."""
    rng = np.random.default_rng(seed)
    H_attr = H if H_attr is None else H_attr     # /fields H; the windows' H override it
    pressure = (25.0 if gravity else 500.0) if pressure is None else pressure
    x = np.arange(dx / 2, lx, dx)
    z = np.arange(dz / 2, H + 2 * dz, dz)
    Z, X = np.meshgrid(z, x, indexing="ij")
    Wz = width_profile(Z, H, W_top, width_power)
    Wz = np.maximum(Wz, 1e-3)
    arg = (X - xc) / (math.sqrt(2.0) * Wz)
    vy = erf(arg)
    # exact gradient of v_y / v_shear: d/dx and d/dz (through W(z)), by central differences of W
    dW = (width_profile(Z + 1e-6, H, W_top, width_power)
          - width_profile(Z - 1e-6, H, W_top, width_power)) / 2e-6
    gauss = 2.0 / math.sqrt(math.pi) * np.exp(-arg ** 2)
    gx = gauss / (math.sqrt(2.0) * Wz)
    gz = gauss * (-(X - xc) / (math.sqrt(2.0) * Wz ** 2)) * dW
    th = np.arctan2(gz, gx) + math.radians(alpha_deg)
    eu = np.stack([np.cos(th), np.zeros_like(th), np.sin(th)], -1)
    ey = np.zeros_like(eu)
    ey[..., 1] = 1.0
    ev = np.stack([-np.sin(th), np.zeros_like(th), np.cos(th)], -1)
    outer = lambda a, b: a[..., :, None] * b[..., None, :]
    S = (outer(eu, eu) + ratio_yu * outer(ey, ey) + ratio_vu * outer(ev, ev)
         + tau * (outer(eu, ey) + outer(ey, eu)))
    rho_b = phi * density
    P = pressure + (rho_b * G * (H - Z) * R if gravity else 0.0)
    fill = np.clip((H - (Z - dz / 2)) / dz, 0.0, 1.0)
    mass = rho_b * (dx * R) * (dz * R) * (ly * R) * fill
    # orthogonal vortex around the cell (x0, z0), magnitude f <= 1 with f = 1 there
    ix0, iz0 = int(np.argmin(np.abs(x - lx / 2))), int(np.argmin(np.abs(z - H / 2)))
    x0, z0 = x[ix0], z[iz0]
    f = np.exp(-((X - x0) ** 2 + (Z - z0) ** 2) / (2 * 5.0 ** 2))
    phi_ang = np.arctan2(Z - z0, X - x0) + math.pi / 2
    amps = ortho_amp * rng.standard_normal(n_windows)
    truth = dict(lx=lx, H=H, W_top=W_top, xc=xc, gravity=gravity, pressure=pressure,
                 rho_bulk=rho_b, alpha_deg=alpha_deg, ratio_vu=ratio_vu, ratio_yu=ratio_yu,
                 ortho_amps=amps, z=z, x=x, fill=fill, width_power=width_power,
                 sigma_zz_slope_Pa_per_m=(-rho_b * G if gravity else 0.0),
                 sigma_zz_at_H=pressure)
    with h5py.File(path, "w") as h:
        h.attrs["complete"] = np.int64(complete)
        h.create_dataset("options", data=np.bytes_(
            f"-case_type split_bottom -sb_lx {lx * R} -sb_vshear {VS} -sb_gravity {int(gravity)}"))
        ts = h.create_group("timeseries")
        lam = np.concatenate([np.zeros(prepare_rows), np.linspace(0.0, lambda0 + n_windows * dlambda, 50)])
        ts["step"] = np.arange(len(lam))
        ts["lambda"] = lam
        ts["t"] = lam * R / (2 * VS)
        ts["piston_z"] = np.where(np.arange(len(lam)) < prepare_rows, 2 * H * R, H * R)
        ts["n_contacts"] = np.full(len(lam), 1000)
        ts["fc_iterations"] = np.full(len(lam), 50)
        ts["fc_residual"] = np.full(len(lam), 1e-6)
        if not with_fields:
            return truth
        fg = h.create_group("fields")
        for k, v in dict(lx=lx * R, ly=ly * R, r_max=R, r_min=0.8 * R, v_shear=VS, gravity=int(gravity),
                         pressure=pressure, H=H_attr * R, density=density, n_grains=1234).items():
            fg.attrs[k] = v
        fg["x"] = x * R
        fg["z"] = z * R
        if not with_windows:
            return truth
        for k in range(n_windows):
            g = fg.create_group(f"window_{k}")
            g.attrs["lambda_begin"] = lambda0 + k * dlambda
            g.attrs["lambda_end"] = lambda0 + (k + 1) * dlambda
            if window_H:
                g.attrs["H"] = H * R
            v = np.zeros(X.shape + (3,))
            vy_k = vy
            if window_W_top is not None:
                Wk = np.maximum(width_profile(Z, H, window_W_top(lambda0 + (k + 0.5) * dlambda), width_power), 1e-3)
                vy_k = erf((X - xc) / (math.sqrt(2.0) * Wk))
            v[..., 1] = vy_k + noise * rng.standard_normal(X.shape)
            v[..., 0] = amps[k] * f * np.cos(phi_ang)
            v[..., 2] = amps[k] * f * np.sin(phi_ang)
            v[iz0, ix0, 0], v[iz0, ix0, 2] = amps[k], 0.0
            occupied = (fill > 0)[..., None]
            g["v"] = np.where(occupied, v, np.nan) * VS     # as the simulator: NaN where empty
            Pk = P * (1.0 + stress_noise * rng.standard_normal(X.shape))
            sig = (Pk / S[..., 2, 2])[..., None, None] * S
            g["sigma"] = sigma_sign * np.where(occupied[..., None], sig, 0.0)
            g["mass"] = mass
    return truth
