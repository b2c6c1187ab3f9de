"""The compiled boundary values of a Navier-Stokes step (vivsim.fluid.ns_boundary).

They replaced numpy expressions and claim the same bits: each is compared bit for bit
with the numpy expression it replaced, and with the physics it stands for (a rigid
translation's components, zero net flux, the convective outflow's upwind difference)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vivsim.fluid.navier_stokes.boundary import (
    flux_balance,
    outer_boundary,
    pairwise_sum,
    rigid_velocity,
    step_boundary,
)
from vivsim.fluid.navier_stokes.forces import trig_table, wall_force, wall_force_tabulated
from vivsim.fluid.navier_stokes.grid import PolarGrid
from vivsim.fluid.navier_stokes.model import NavierStokes

pytestmark = pytest.mark.verification


@pytest.mark.parametrize("n", [0, 1, 7, 8, 9, 127, 128, 129, 255, 256, 257, 1000, 4099])
def test_pairwise_sum_is_numpys_sum_bit_for_bit(n):
    rng = np.random.default_rng(n)
    for _ in range(20):
        a = rng.standard_normal(n) * 10.0 ** rng.uniform(-6, 6, n)  # wide range: rounding shows
        assert pairwise_sum(a, 0, n) == a.sum()
        if n > 6:
            assert pairwise_sum(a, 3, n - 6) == a[3 : n - 3].sum()
        assert pairwise_sum(a, 0, n) == pytest.approx(math.fsum(a), rel=1e-12, abs=1e-300)


def _model():
    m = NavierStokes(150.0, n_theta=48, n_r=24)
    rng = np.random.default_rng(5)
    m.ur += 0.1 * rng.standard_normal(m.ur.shape)
    m.ut += 0.1 * rng.standard_normal(m.ut.shape)
    m.ut_outer = m.ut_outer + 0.1 * rng.standard_normal(m.ut_outer.shape)
    return m


def test_rigid_velocity_is_the_translation_in_polar_components():
    m = _model()
    cos_c, sin_c, cos_f, sin_f = m._trig
    vx, vy = 0.3, -0.7
    radial_c, tangential_c, tangential_f = rigid_velocity(vx, vy, cos_c, sin_c, cos_f, sin_f)
    # V . e_r and V . e_theta, e_r = (cos, sin), e_theta = (-sin, cos): numpy's expressions
    assert np.array_equal(radial_c, vx * cos_c + vy * sin_c)
    assert np.array_equal(tangential_c, -vx * sin_c + vy * cos_c)
    assert np.array_equal(tangential_f, -vx * sin_f + vy * cos_f)
    assert np.allclose(radial_c**2 + tangential_c**2, vx**2 + vy**2, rtol=1e-14)


def test_outer_boundary_is_free_stream_in_and_upwind_convective_out():
    m = _model()
    mesh, dt, u = m.mesh, 0.01, m.freestream
    ur_b, ut_b = outer_boundary(m.ur, m.ut, m.ut_outer, dt, *m._outer_constants)
    inflow_c, inflow_f = m._cos_c <= 0.0, m._cos_f <= 0.0
    assert np.array_equal(ur_b[inflow_c], u * m._cos_c[inflow_c])
    assert np.array_equal(ut_b[inflow_f], -u * m._sin_f[inflow_f])
    # du/dt + U cos(theta) du/dr = 0, upwind in r, explicit: residual at round-off
    out_c, out_f = ~inflow_c, ~inflow_f
    res_r = (ur_b - m.ur[-1]) / dt + u * m._cos_c * (m.ur[-1] - m.ur[-2]) / mesh.dr[-1]
    res_t = (ut_b - m.ut_outer) / dt + u * m._cos_f * (m.ut_outer - m.ut[-1]) / mesh.delta[-1]
    assert np.abs(res_r[out_c]).max() < 1e-12 and np.abs(res_t[out_f]).max() < 1e-12
    # and numpy's expression for it, bit for bit
    expect = m.ur[-1] - dt * np.maximum(u * m._cos_c, 0.0) * (m.ur[-1] - m.ur[-2]) / mesh.dr[-1]
    assert np.array_equal(ur_b[out_c], expect[out_c])


def test_flux_balance_zeroes_the_net_flux_on_the_outflow_cells_alone():
    m = _model()
    mesh = m.mesh
    r_wall, r_outer, outflow, n_out = m._flux_constants
    rng = np.random.default_rng(2)
    outer, wall = rng.standard_normal(mesh.n_theta), 0.2 * rng.standard_normal(mesh.n_theta)
    before = outer.copy()
    flux_balance(outer, wall, r_wall, r_outer, outflow, n_out)
    net = r_outer * outer.sum() - r_wall * wall.sum()
    assert abs(net) < 1e-12 * r_outer * np.abs(before).sum()
    assert np.array_equal(outer[~outflow], before[~outflow])
    shift = before[outflow] - outer[outflow]
    assert np.ptp(shift) < 1e-14 and abs(shift[0]) > 0.0  # one uniform shift
    # numpy's expression of it, bit for bit
    expect = before.copy()
    expect[outflow] -= (r_outer * before.sum() - r_wall * np.sum(wall)) / (r_outer * n_out)
    assert np.array_equal(outer, expect)


def test_step_boundary_is_its_parts():
    m = _model()
    dt, v0, v1 = 0.01, (0.1, -0.2), (0.15, -0.1)
    mesh_velocity, wall_ur, wall_ut, outer_ur, outer_ut = step_boundary(
        m.ur, m.ut, m.ut_outer, v0, v1, dt, m._trig, m._outer_constants, m._flux_constants)
    for got, expect in zip(mesh_velocity, rigid_velocity(*v0, *m._trig)):
        assert np.array_equal(got, expect)
    radial, _, tangential = rigid_velocity(*v1, *m._trig)
    assert np.array_equal(wall_ur, radial) and np.array_equal(wall_ut, tangential)
    ur_b, ut_b = outer_boundary(m.ur, m.ut, m.ut_outer, dt, *m._outer_constants)
    flux_balance(ur_b, radial, *m._flux_constants)
    assert np.array_equal(outer_ur, ur_b) and np.array_equal(outer_ut, ut_b)


def test_tabulated_wall_force_is_wall_force_bit_for_bit():
    g = PolarGrid(64, 12, 8.0, None)
    rng = np.random.default_rng(3)
    p, ut = rng.standard_normal((g.n_r, g.n_theta)), rng.standard_normal((g.n_r, g.n_theta))
    vt_f = rng.standard_normal(g.n_theta)
    args = (p, ut, vt_f, g.r_c, g.r_f[0])
    trig = trig_table(g.theta_c) + trig_table(g.theta_f)
    assert wall_force_tabulated(*args, trig, g.dtheta, 0.01) == wall_force(
        *args, g.theta_c, g.theta_f, g.dtheta, 0.01)
