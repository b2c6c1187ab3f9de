"""Hand-computed values of the numerical kernels and of the metric definitions.

Each case is small enough to work out on paper; the expected numbers are derived in the
comments, not copied from a run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vivsim.fluid.navier_stokes.convection import face_value
from vivsim.fluid.navier_stokes.forces import wall_force
from vivsim.fluid.navier_stokes.grid import PolarGrid
from vivsim.fluid.navier_stokes.predictor import (
    laplacian_ur_coefficients,
    laplacian_ut_coefficients,
    predictor_rhs_ur,
    predictor_rhs_ut,
)
from vivsim.post.metrics import (
    dominant_frequency,
    extrema_amplitude,
    is_saturated,
    saturation_time,
    settling_time,
)

pytestmark = pytest.mark.verification


# -- QUICK face values ------------------------------------------------------------------------
def test_face_value_hand_values():
    # um, uc, ud, up = 1, 2, 4, 8: linear 3; f >= 0 subtracts (um - 2uc + ud)/8 = 1/8,
    # f < 0 subtracts (uc - 2ud + up)/8 = 2/8; central is linear
    assert face_value(1.0, 1.0, 2.0, 4.0, 8.0, True) == 2.875
    assert face_value(-1.0, 1.0, 2.0, 4.0, 8.0, True) == 2.75
    assert face_value(1.0, 1.0, 2.0, 4.0, 8.0, False) == 3.0


@pytest.mark.parametrize("f", [1.0, -1.0])
def test_quick_is_exact_for_quadratics(f):
    # x^2 at x = -1, 0, 1, 2: the face at x = 1/2 has 1/4, from either upwind side
    assert face_value(f, 1.0, 0.0, 1.0, 4.0, True) == pytest.approx(0.25, abs=1e-15)


# -- the wall force ---------------------------------------------------------------------------
def _grid(n_theta=32):
    return PolarGrid(n_theta, 8, 5.0, None)


def test_wall_force_of_a_cosine_pressure():
    """p = cos(theta) everywhere: F_x = -R sum cos^2 dtheta = -pi R (the midpoint rule is
    exact for this trigonometric polynomial), F_y = 0; no shear, no viscous force."""
    g = _grid()
    p = np.tile(np.cos(g.theta_c), (g.n_r, 1))
    ut = np.zeros((g.n_r, g.n_theta))
    px, py, vx, vy = wall_force(p, ut, np.zeros(g.n_theta), g.r_c, g.r_f[0], g.theta_c,
                                g.theta_f, g.dtheta, 0.01)  # fmt: skip
    assert px == pytest.approx(-math.pi * 0.5, rel=1e-13)
    assert abs(py) < 1e-14 and vx == 0.0 and vy == 0.0


def test_wall_force_of_a_sine_shear():
    """u_theta = sin(theta_f) in the first row, wall at rest: tau = mu sin / h with
    h = r_c0 - R, so F_x = -sum tau sin R dtheta = -mu pi R / h, F_y = 0; no pressure."""
    g, mu = _grid(), 0.01
    ut = np.zeros((g.n_r, g.n_theta))
    ut[0] = np.sin(g.theta_f)
    px, py, vx, vy = wall_force(np.zeros((g.n_r, g.n_theta)), ut, np.zeros(g.n_theta), g.r_c,
                                g.r_f[0], g.theta_c, g.theta_f, g.dtheta, mu)  # fmt: skip
    h = g.r_c[0] - g.r_f[0]
    assert vx == pytest.approx(-mu * math.pi * 0.5 / h, rel=1e-13)
    assert abs(vy) < 1e-15 and px == 0.0 and py == 0.0


# -- the predictor's right-hand sides -------------------------------------------------------------
def test_predictor_rhs_of_rest_with_a_linear_pressure():
    """u = 0, boundary values 0, H = h0 (AB2 weights 1.5, -0.5 with H^(n-1) = h1), p = r:
    rhs = -dt (1.5 h0 - 0.5 h1) - dt dp/dr for u_r, with dp/dr = 1 exactly (p is linear
    in r, the difference is over the centre spacing); for u_theta dp/dtheta = 0."""
    g, dt, h0, h1 = _grid(), 0.01, 2.0, 4.0
    ur = np.zeros((g.n_r + 1, g.n_theta))
    ut = np.zeros((g.n_r, g.n_theta))
    p = np.tile(g.r_c[:, None], (1, g.n_theta))
    zero = np.zeros(g.n_theta)
    out = predictor_rhs_ur(ur, np.full_like(ur, h0), np.full_like(ur, h1), p, 1.5, 0.5, dt,
                           0.3, *laplacian_ur_coefficients(g), g.delta, zero, zero,
                           np.empty((g.n_r - 1, g.n_theta)))  # fmt: skip
    np.testing.assert_allclose(out, -dt * (1.5 * h0 - 0.5 * h1) - dt, rtol=1e-13)
    out = predictor_rhs_ut(ut, np.full_like(ut, h0), np.full_like(ut, h1), p, 1.5, 0.5, dt, 0.3,
                           *laplacian_ut_coefficients(g), g.r_c, g.dtheta, zero, zero, zero,
                           zero, np.empty_like(ut))  # fmt: skip
    np.testing.assert_allclose(out, -dt * (1.5 * h0 - 0.5 * h1), rtol=1e-13)


def test_predictor_rhs_carries_the_new_boundary_value():
    """u = 0, H = 0, p = 0, a wall value w at t_n+1: only the first row changes, by
    a lo[0] w (the part of the implicit operator that involves the known boundary)."""
    g, a, w = _grid(), 0.2, 3.0
    ur = np.zeros((g.n_r + 1, g.n_theta))
    zero_p = np.zeros((g.n_r, g.n_theta))
    lo, mid, hi, eth = laplacian_ur_coefficients(g)
    out = predictor_rhs_ur(ur, ur, ur, zero_p, 1.0, 0.0, 0.01, a, lo, mid, hi, eth, g.delta,
                           np.full(g.n_theta, w), np.zeros(g.n_theta),
                           np.empty((g.n_r - 1, g.n_theta)))  # fmt: skip
    np.testing.assert_allclose(out[0], a * lo[0] * w, rtol=1e-14)
    assert not out[1:].any()


# -- metric definitions ----------------------------------------------------------------------------
def test_extrema_amplitude_about_the_mean():
    # 3 + 2 cos(pi k / 2) = 5, 3, 1, 3, ...: the mean is 3, every extremum is 2 away
    s = 3.0 + 2.0 * np.cos(np.pi * np.arange(40) / 2)  # whole periods: the mean is 3
    assert extrema_amplitude(s) == pytest.approx(2.0, abs=1e-12)


def test_dominant_frequency_of_a_sine():
    t = np.arange(0.0, 100.0, 0.05)
    assert dominant_frequency(t, np.sin(2 * math.pi * 0.2 * t)) == pytest.approx(0.2, rel=1e-3)


def test_settling_time_of_an_exponential_decay():
    """|e^-t| drops below 0.02 at t = ln 50 = 3.912; on samples every 0.01 the first sample
    below it is the next multiple of 0.01 after ln 50."""
    t = np.arange(0.0, 10.0, 0.01)
    expected = math.ceil(math.log(50.0) / 0.01) * 0.01
    assert settling_time(t, np.exp(-t), 0.0, 0.02) == pytest.approx(expected, abs=1e-9)
    assert math.isnan(settling_time(t, np.ones_like(t), 0.0, 0.02))  # never settles


def test_saturation_time_of_a_growing_oscillation():
    """Envelope 1 - e^(-t/tau): it reaches 95 % of its final level at tau ln 20; the test
    returns the first peak at or after it, so within one half-period (peaks of |y|)."""
    tau, f = 10.0, 1.0
    t = np.arange(0.0, 200.0, 0.01)
    y = (1.0 - np.exp(-t / tau)) * np.sin(2 * math.pi * f * t)
    sat = saturation_time(t, y)
    assert tau * math.log(20.0) <= sat <= tau * math.log(20.0) + 0.5 / f + 0.01
    assert is_saturated(t, y)
    assert not is_saturated(t[:150], y[:150])  # fewer than 6 peaks: cannot be told
