"""FCLIB local problems read with h5py, and the natural-map residual recomputed with numpy.

Independent of the C++ code on purpose: the solver tests check delassus' r with this.
Problem (3 rows N, T1, T2 per contact): u = W r + q, K = {||r_T|| <= mu r_N},
e(r) = ||r - P_K(r - (u + s))||_2 with s = [mu ||u_T||, 0, 0] per contact;
Siconos' scaled error is e / max(||q||, ||r||, ||u||) (see ../shared/fclib/README.md).
"""
import os

import h5py
import numpy as np


class Problem:
    """W as compressed rows (rowptr, col, val), q, mu; W @ r by W.matvec."""

    def __init__(self, n, rowptr, col, val, q, mu, name):
        self.n, self.rowptr, self.col, self.val = n, rowptr, col, val
        self.q, self.mu, self.name = q, mu, name
        self._rows = np.repeat(np.arange(n), np.diff(rowptr))

    @property
    def contacts(self):
        return self.n // 3

    def matvec(self, r):
        return np.bincount(self._rows, weights=self.val * r[self.col], minlength=self.n)

    def dense(self):
        d = np.zeros((self.n, self.n))
        np.add.at(d, (self._rows, self.col), self.val)
        return d


def read_problem(path):
    """The local problem of an FCLIB file (W CSR nz = -2 or CSC nz = -1)."""
    with h5py.File(path, "r") as f:
        g = f["fclib_local"]
        if int(g["spacedim"][0]) != 3:
            raise ValueError(f"{path}: not a 3D problem")
        W = g["W"]
        m, n, nz = int(W["m"][0]), int(W["n"][0]), int(W["nz"][0])
        if m != n or m % 3:
            raise ValueError(f"{path}: W is {m} x {n}, expected square with 3 rows per contact")
        p, i, x = np.asarray(W["p"][:], dtype=np.int64), np.asarray(W["i"][:], dtype=np.int64), W["x"][:]
        if nz == -2:
            nnz = p[m]
            rowptr, col, val = p, i[:nnz], x[:nnz]
        elif nz == -1:  # compressed columns: transpose the index arrays
            nnz = p[n]
            cols = np.repeat(np.arange(n), np.diff(p))
            order = np.argsort(i[:nnz], kind="stable")
            col, val = cols[order], x[:nnz][order]
            rowptr = np.concatenate([[0], np.cumsum(np.bincount(i[:nnz], minlength=m))])
        else:
            raise ValueError(f"{path}: W/nz = {nz}: triplets not supported")
        q = g["vectors"]["q"][:]
        mu = g["vectors"]["mu"][:]
    name = os.path.splitext(os.path.basename(path))[0]
    return Problem(m, rowptr, col, val, q, mu, name)


def read_solution(path, group="solution"):
    """r and u of /solution (or e.g. group='guesses/1')."""
    with h5py.File(path, "r") as f:
        return f[group]["r"][:], f[group]["u"][:]


def project_cone(z, mu):
    """Euclidean projection of each row (zn, zt1, zt2) of z (nc x 3) onto K_mu."""
    z = z.copy()
    zn, zt = z[:, 0], np.hypot(z[:, 1], z[:, 2])
    inside = zt <= mu * zn
    polar = ~inside & ((mu * zt <= -zn) | (zt == 0))
    side = ~inside & ~polar
    a = (zn + mu * zt) / (1 + mu * mu)
    scale = np.where(side, mu * a / np.where(zt > 0, zt, 1), 1.0)
    z[side, 0] = a[side]
    z[:, 1] *= scale
    z[:, 2] *= scale
    z[polar] = 0
    return z


def natural_map(r, u, mu):
    """e = ||r - P_K(r - (u + s))||_2, s = [mu ||u_T||, 0, 0] per contact."""
    R, U = r.reshape(-1, 3), u.reshape(-1, 3)
    s = mu * np.hypot(U[:, 1], U[:, 2])
    z = R - U
    z[:, 0] -= s
    return norm((R - project_cone(z, mu)).ravel())


def norm(x):
    """2-norm without overflow (a diverged iterate of 1e160 must not give inf)."""
    m = float(np.max(np.abs(x))) if len(x) else 0.0
    return m * float(np.linalg.norm(x / m)) if m > 0 and np.isfinite(m) else m


def residuals(problem, r):
    """(siconos, plain, e, u) of r: e/max(|q|,|r|,|u|), e/(1+|q|), e, u = W r + q."""
    u = problem.matvec(r) + problem.q
    e = natural_map(r, u, problem.mu)
    d = max(norm(problem.q), norm(r), norm(u))
    return (e / d if d > 0 else e), e / (1 + norm(problem.q)), e, u
