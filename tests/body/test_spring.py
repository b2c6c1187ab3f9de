"""The spring-mounted cylinder's integrator against exact spring-mass-damper solutions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vivsim.body.base import LinearForce
from vivsim.body.spring import Axis, SpringMountedCylinder

pytestmark = pytest.mark.verification

MASS, K = 1.571, 2.48  # the paper's cylinder
OMEGA = math.sqrt(K / MASS)
NO_FORCE = LinearForce.constant(0.0, 0.0)


def integrate(structure, q0, dt, t_end, forces=NO_FORCE):
    q, z = np.array(q0, float), np.zeros(0)
    n = round(t_end / dt)
    for k in range(n):
        q, z, _ = structure.advance(k * dt, dt, q, z, forces, 0.0)
    return q


def test_free_undamped_phase_error_over_100_periods():
    """y(t) = y0 cos(w t): phase error < 1e-6 rad over 100 periods at the default sub-stepping,
    with dt = 0.0167 s (the wake oscillator's auto step at Re 150, the largest vivsim uses)."""
    s = SpringMountedCylinder(MASS, Axis(True, K, 0.0), Axis(True, K, 0.0))
    period = 2 * math.pi / OMEGA
    dt = period / round(period / (1 / 60))
    t_end = 100 * period
    x, y, vx, vy = integrate(s, [0.0, 0.1, 0.0, 0.0], dt, t_end)
    phase = math.atan2(-vy / OMEGA, y)  # exact: 0 (mod 2 pi) after whole periods
    assert abs(phase) < 1e-6
    assert math.hypot(y, vy / OMEGA) == pytest.approx(0.1, rel=1e-8)  # energy conserved


def test_damped_decay_matches_exact_envelope():
    zeta = 0.05
    c = 2 * zeta * math.sqrt(K * MASS)
    s = SpringMountedCylinder(MASS, Axis(False, K, c), Axis(True, K, c))
    t_end = 20.0
    _, y, _, vy = integrate(s, [0.0, 0.1, 0.0, 0.0], 0.01, t_end)
    wd = OMEGA * math.sqrt(1 - zeta**2)
    exact = (
        0.1
        * math.exp(-zeta * OMEGA * t_end)
        * (math.cos(wd * t_end) + zeta / math.sqrt(1 - zeta**2) * math.sin(wd * t_end))
    )
    assert y == pytest.approx(exact, abs=1e-9)


def test_observed_order_is_four():
    s = SpringMountedCylinder(MASS, Axis(False, K, 0.0), Axis(True, K, 0.0), substeps=1)
    t_end = 10.0
    errors = []
    for dt in (0.2, 0.1, 0.05):
        y = integrate(s, [0, 0.1, 0, 0], dt, t_end)[1]
        errors.append(abs(y - 0.1 * math.cos(OMEGA * t_end)))
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert min(orders) > 3.8, orders


def test_constant_force_static_deflection_and_locked_axis():
    """A held force F on an undamped axis: y = F/K (1 - cos w t); the x axis is not free."""
    s = SpringMountedCylinder(MASS, Axis(False, K, 0.0), Axis(True, K, 0.0))
    f = LinearForce.constant(1.0, 0.3)
    t_end = 7.0
    x, y, vx, vy = integrate(s, [0, 0, 0, 0], 0.01, t_end, f)
    assert x == 0.0 and vx == 0.0
    assert y == pytest.approx(0.3 / K * (1 - math.cos(OMEGA * t_end)), abs=1e-10)


def test_implicit_added_mass_lowers_the_frequency():
    """A fluid force -m_a a (pure added mass: G = F + m_a a* = 0) treated implicitly: the axis
    oscillates at sqrt(K / (m + m_a)), stably even for m_a = 10 m (m* = 0.1)."""
    for m_a in (0.785, 15.71):
        s = SpringMountedCylinder(MASS, Axis(False, K, 0.0), Axis(True, K, 0.0))
        y = integrate(s, [0, 0.1, 0, 0.0], 0.01, 10.0, LinearForce.constant(0.0, 0.0, m_a))[1]
        assert y == pytest.approx(0.1 * math.cos(math.sqrt(K / (MASS + m_a)) * 10.0), abs=1e-8)


def test_linear_force_ramp_is_integrated_exactly():
    """G(t) = F1 t / T over one fluid step of length T: exact y for a ramp load (from rest)."""
    s = SpringMountedCylinder(MASS, Axis(False, K, 0.0), Axis(True, K, 0.0), substeps=50)
    T, F1 = 2.0, 0.4
    y = integrate(s, [0, 0, 0, 0], T, T, LinearForce(0.0, 0.0, 0.0, F1))[1]
    exact = F1 / (K * T) * (T - math.sin(OMEGA * T) / OMEGA)
    assert y == pytest.approx(exact, rel=1e-7)


def test_free_vibration_fast_path_equals_the_general_rk4_bit_for_bit():
    """Without a controller or an uncertainty, `advance` integrates on floats
    (SpringMountedCylinder._free_rk4); it must give the general RK4's (`_rk4` over `_rhs`) bits, with
    added mass, damping, a force ramp, one axis locked or both free, and a -0.0 in z."""
    from vivsim.body.rk4 import rk4_step as _rk4

    rng = np.random.default_rng(7)
    for x_free in (True, False):
        s = SpringMountedCylinder(MASS, Axis(x_free, 3.1, 0.07), Axis(True, K, 0.03))
        for _ in range(400):  # rounding differences of a reordering show in ~3 % of cases
            q = rng.standard_normal(4)
            force = LinearForce(*rng.standard_normal(4), added_mass=abs(rng.standard_normal()))
            dt, z = 0.0049 + 0.01 * rng.random(), np.array([-0.0, 1.5])
            fast_q, fast_z, fast_values = s.advance(0.3, dt, q, z, force, 0.0)
            slow_q, slow_z, h = q, z, dt / s.substeps
            for k in range(s.substeps):
                slow_q, slow_z = _rk4(s._rhs, 0.3 + k * h, h, k / s.substeps,
                                      1.0 / s.substeps, slow_q, slow_z, force)  # fmt: skip
            assert np.array_equal(fast_q, slow_q) and fast_q.dtype == slow_q.dtype
            assert np.array_equal(fast_z, slow_z)
            assert np.signbit(fast_z[0]) == np.signbit(slow_z[0])
            assert fast_values == s.values(0.3 + dt, slow_q, slow_z, force, 1.0)


def test_held_body_skips_rk4_with_the_general_rk4s_bits():
    """A body with no free axis (`dof: []`) is not integrated; `advance` must still give
    what the general RK4 (`_rk4` over `_rhs`) gives it, -0.0 turned into 0.0 included."""
    from vivsim.body.rk4 import rk4_step as _rk4

    rng = np.random.default_rng(11)
    s = SpringMountedCylinder(MASS, Axis(False, 3.1, 0.07), Axis(False, K, 0.03))
    for _ in range(50):
        q = np.concatenate([[-0.0], rng.standard_normal(3)])
        force = LinearForce(*rng.standard_normal(4), added_mass=abs(rng.standard_normal()))
        dt, z = 0.0049 + 0.01 * rng.random(), np.array([-0.0, 1.5])
        held_q, held_z, held_values = s.advance(0.3, dt, q, z, force, 0.0)
        slow_q, slow_z, h = q, z, dt / s.substeps
        for k in range(s.substeps):
            slow_q, slow_z = _rk4(s._rhs, 0.3 + k * h, h, k / s.substeps, 1.0 / s.substeps,
                                  slow_q, slow_z, force)  # fmt: skip
        assert np.array_equal(held_q, slow_q) and np.array_equal(held_z, slow_z)
        assert np.signbit(held_q[0]) == np.signbit(slow_q[0]) == False  # noqa: E712
        assert held_values == s.values(0.3 + dt, slow_q, slow_z, force, 1.0)
