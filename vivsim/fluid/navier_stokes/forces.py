"""Fluid force on the cylinder from the wall pressure and the wall shear stress.

Both are evaluated from the velocity relative to the wall, u' = u - V: the rigid
translation V has no strain, so it carries no viscous stress, and with u' = 0 on the
wall (no slip, no penetration, hence du'_r/dr = 0 by continuity) the only viscous
stress left on the wall is tau_r_theta = mu du'_theta/dr.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def wall_pressure(p, r_c, r_wall, i):
    """Pressure on the wall below cell column i, linearly extrapolated from two centres."""
    h = (r_c[0] - r_wall) / (r_c[1] - r_c[0])
    return p[0, i] - h * (p[1, i] - p[0, i])


@njit(cache=True)
def wall_shear_stress(ut, vt_f, r_c, r_wall, mu, i):
    """mu du'_theta/dr on the wall at theta_f[i]: the solver's own wall viscous flux.

    The half-cell difference u'_theta(r_c[0]) / (r_c[0] - R) is the flux the momentum
    equation of the first cell uses, so it is second-order accurate as a flux (verified
    on Taylor-Couette flow); a one-sided quadratic through the first two centres would
    differentiate their O(h^2) error and converge at first order only.
    """
    return mu * (ut[0, i] - vt_f[i]) / (r_c[0] - r_wall)


@njit(cache=True)
def wall_force(p, ut, vt_f, r_c, r_wall, theta_c, theta_f, dth, mu):
    """(fx_pressure, fy_pressure, fx_viscous, fy_viscous) on the body, per unit span.

    Pressure acts along -e_r on the body (n = e_r points into the fluid); the shear stress
    along +e_theta = (-sin, cos).
    """
    trig = trig_table(theta_c) + trig_table(theta_f)
    return wall_force_tabulated(p, ut, vt_f, r_c, r_wall, trig, dth, mu)


@njit(cache=True)
def trig_table(theta):
    """(cos theta, sin theta) by math.cos/math.sin (numpy's SIMD versions may differ in
    the last bit), the tables of wall_force_tabulated."""
    c, s = np.empty_like(theta), np.empty_like(theta)
    for i in range(theta.size):
        c[i] = math.cos(theta[i])
        s[i] = math.sin(theta[i])
    return c, s


@njit(cache=True)
def wall_force_tabulated(p, ut, vt_f, r_c, r_wall, trig, dth, mu):
    """wall_force with trig = (cos theta_c, sin theta_c, cos theta_f, sin theta_f) given
    (trig_table's, as wall_force makes them: the same bits)."""
    cos_c, sin_c, cos_f, sin_f = trig
    px = py = vx = vy = 0.0
    for i in range(cos_c.size):
        pw = wall_pressure(p, r_c, r_wall, i)
        px -= pw * cos_c[i]
        py -= pw * sin_c[i]
        tau = wall_shear_stress(ut, vt_f, r_c, r_wall, mu, i)
        vx -= tau * sin_f[i]
        vy += tau * cos_f[i]
    ds = r_wall * dth
    return px * ds, py * ds, vx * ds, vy * ds
