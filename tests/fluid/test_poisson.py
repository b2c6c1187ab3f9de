"""The direct FFT + tridiagonal pressure Poisson solver (vivsim.fluid.poisson)."""

import numpy as np
import pytest

from vivsim.fluid.navier_stokes.grid import PolarGrid
from vivsim.fluid.navier_stokes.poisson import FourierTridiagonalSolver, poisson_coefficients

pytestmark = pytest.mark.verification

R0, R1 = 0.5, 5.0


def exact(r, th):
    """Manufactured solution with d/dr = 0 on both walls (the solver's Neumann conditions)."""
    s = np.pi * (r - R0) / (R1 - R0)
    return np.cos(s) * (1.0 + np.cos(2 * th) + 0.5 * np.sin(3 * th))


def laplacian_exact(r, th):
    """Analytic (1/r)(r f')' + f_thth / r^2 of `exact`."""
    k = np.pi / (R1 - R0)
    s = k * (r - R0)
    f, fr, frr = np.cos(s), -k * np.sin(s), -k * k * np.cos(s)
    ang = 1.0 + np.cos(2 * th) + 0.5 * np.sin(3 * th)
    ang_tt = -4 * np.cos(2 * th) - 4.5 * np.sin(3 * th)
    return (frr + fr / r) * ang + f * ang_tt / r**2


def solve(n_theta, n_r):
    g = PolarGrid(n_theta, n_r, R1, None)
    coef = poisson_coefficients(g)
    solver = FourierTridiagonalSolver(*coef, n_theta, singular=True)
    r, th = g.r_c[:, None], g.theta_c[None, :]
    area = (g.r_c * g.dr)[:, None] * np.ones((1, n_theta))
    rhs = laplacian_exact(r, th)
    rhs -= (rhs * area).sum() / area.sum()  # discrete compatibility (pure Neumann)
    phi = solver.solve(rhs)
    residual = solver.apply(phi) - rhs
    err = phi - exact(r, th)
    err -= (err * area).sum() / area.sum()  # the solution is defined up to a constant
    return np.abs(err).max(), np.abs(residual).max() / np.abs(rhs).max()


def test_poisson_second_order_and_exact_residual():
    # grids refined by 2 in both directions; the exact solution has modes k = 0, 2, 3
    errors = []
    for n in (48, 96, 192):
        err, res = solve(2 * n, n)
        errors.append(err)
        assert res < 1e-11, f"residual {res} not at round-off on {2 * n} x {n}"
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert orders.min() >= 1.9, f"observed orders {orders}, errors {errors}"


def test_poisson_solution_is_unique_up_to_a_constant():
    g = PolarGrid(32, 12, 3.0, 0.05)  # clustered wall cells
    solver = FourierTridiagonalSolver(*poisson_coefficients(g), 32, singular=True)
    rng = np.random.default_rng(0)
    phi = rng.standard_normal((12, 32))
    phi -= phi[0].mean()  # the pinned mode: zero mean on the first ring
    rhs = solver.apply(phi)
    assert solver.solve(rhs) == pytest.approx(phi, abs=1e-10)
