#!/usr/bin/python3
"""The independent residual of the solver tests (tools/lib/delassus_tools/fc/fclib.py) checked
on its own: the cone projection satisfies Moreau's decomposition (P z in K, z - P z in the polar
cone, orthogonal), the natural map vanishes at closed-form solutions (stick, take-off, slide)
and not elsewhere, and W r from the CSR equals the dense product."""
import os

import numpy as np

from delassus_tools import fc
import harness


def independent_residual():
    rng = np.random.default_rng(7)
    n = 2000
    z = rng.standard_normal((n, 3)) * rng.choice([1e-3, 1, 1e3], size=(n, 1))
    z[:10, 1:] = 0  # purely normal
    mu = rng.uniform(0.05, 1.5, n)
    p = fc.fclib.project_cone(z, mu)
    w = z - p
    pn, pt = p[:, 0], np.hypot(p[:, 1], p[:, 2])
    wn, wt = w[:, 0], np.hypot(w[:, 1], w[:, 2])
    scale = np.linalg.norm(z, axis=1) + 1e-300
    assert np.all(pt <= mu * pn + 1e-12 * scale), "P z outside K"
    assert np.all(mu * wt <= -wn + 1e-12 * scale), "z - P z outside the polar cone"
    assert np.all(np.abs(np.sum(p * w, axis=1)) <= 1e-12 * scale ** 2), "P z not orthogonal to z - P z"
    assert np.allclose(fc.fclib.project_cone(p, mu), p, rtol=0, atol=1e-12 * scale.max()), "not idempotent"

    # One contact, W = I, u = r + q: closed-form solutions.
    I = fc.fclib.Problem(3, np.arange(4), np.arange(3), np.ones(3), None, None, "I")
    cases = [  # (q, mu, solution r)
        (np.array([-1.0, 0.2, 0.0]), 0.5, np.array([1.0, -0.2, 0.0])),   # stick: 0.2 <= 0.5
        (np.array([1.0, 3.0, -2.0]), 0.5, np.zeros(3)),                  # take-off
        (np.array([-1.0, 2.0, 0.0]), 0.5, np.array([1.0, -0.5, 0.0])),   # slide: r_T = -mu r_N u_T/|u_T|
    ]
    for q, m, r in cases:
        I.q, I.mu = q, np.array([m])
        s, plain, e, u = fc.fclib.residuals(I, r)
        assert e < 1e-15, f"natural map {e} at the solution for q = {q}"
        for d in (np.array([1e-3, 0, 0]), np.array([0, 1e-3, 0])):
            assert fc.fclib.residuals(I, r + d)[2] > 1e-4, f"natural map ~0 away from the solution, q = {q}"

    # A problem from the shared set: CSR product = dense product; an overflowing r keeps its scale.
    path = os.path.join(os.environ.get("DELASSUS_FCLIB_DIR", "../shared/fclib"), "Confeti-ex13-Fc3D-SBM.hdf5")
    prob = fc.fclib.read_problem(path)
    x = rng.standard_normal(prob.n)
    assert np.allclose(prob.matvec(x), prob.dense() @ x, rtol=0, atol=1e-12 * np.abs(prob.dense()).sum())
    big = 1e160 * rng.standard_normal(prob.n)
    s = fc.fclib.residuals(prob, big)[0]
    assert np.isfinite(s) and s > 1e-3, f"overflowing r gave scaled residual {s}"
    print("OK")


class IndependentResidual(harness.TestCase):
    def test_cone_natural_map_and_product(self):
        independent_residual()


if __name__ == "__main__":
    harness.main()
