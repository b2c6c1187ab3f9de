"""RK4 over one fluid step: the general integrator of the body and its controller, and the
compiled free-vibration case (no controller, no uncertainty), bit for bit the same."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _free_rhs(x, y, vx, vy, s, m, m_a, x_axis, y_axis, g):
    """Structure._rhs without a controller or an uncertainty (u = 0, Delta = 0 kept in its
    sums, so the operations are the same): (x', y', x'', y'') at the fraction s."""
    x_free, kx, cx = x_axis
    y_free, ky, cy = y_axis
    gx0, gy0, gx1, gy1 = g
    gx, gy = gx0 + s * (gx1 - gx0), gy0 + s * (gy1 - gy0)
    ax = ay = 0.0
    if x_free:
        ax = (gx - cx * vx - kx * x) / (m + m_a)
    if y_free:
        ay = (gy + 0.0 + m * 0.0 - cy * vy - ky * y) / (m + m_a)
    return (vx if x_free else 0.0), (vy if y_free else 0.0), ax, ay


@njit(cache=True)
def free_vibration_rk4(q, h, n, m, m_a, x_axis, y_axis, g):
    """n classical RK4 substeps of length h of the free spring-mass system (no controller,
    no uncertainty) under the linear force g = (gx0, gy0, gx1, gy1) over the fluid step;
    x_axis, y_axis = (free, stiffness, damping). The operations of `_rk4` over
    Structure._rhs in their order (no fast-math: none is merged or reordered)."""
    x, y, vx, vy = q[0], q[1], q[2], q[3]
    for k in range(n):
        s, ds = k / n, 1.0 / n
        a1, b1, c1, d1 = _free_rhs(x, y, vx, vy, s, m, m_a, x_axis, y_axis, g)
        a2, b2, c2, d2 = _free_rhs(x + h / 2 * a1, y + h / 2 * b1, vx + h / 2 * c1,
                                   vy + h / 2 * d1, s + ds / 2, m, m_a, x_axis, y_axis, g)
        a3, b3, c3, d3 = _free_rhs(x + h / 2 * a2, y + h / 2 * b2, vx + h / 2 * c2,
                                   vy + h / 2 * d2, s + ds / 2, m, m_a, x_axis, y_axis, g)
        a4, b4, c4, d4 = _free_rhs(x + h * a3, y + h * b3, vx + h * c3, vy + h * d3, s + ds,
                                   m, m_a, x_axis, y_axis, g)
        x = x + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        y = y + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
        vx = vx + h / 6 * (c1 + 2 * c2 + 2 * c3 + c4)
        vy = vy + h / 6 * (d1 + 2 * d2 + 2 * d3 + d4)
    return np.array([x, y, vx, vy])



def rk4_step(rhs, t, h, s, ds, q, z, force):
    """One classical RK4 step of length h; s, ds locate it as a fraction of the fluid step."""
    k1q, k1z, _ = rhs(t, q, z, force, s)
    k2q, k2z, _ = rhs(t + h / 2, q + h / 2 * k1q, z + h / 2 * k1z, force, s + ds / 2)
    k3q, k3z, _ = rhs(t + h / 2, q + h / 2 * k2q, z + h / 2 * k2z, force, s + ds / 2)
    k4q, k4z, _ = rhs(t + h, q + h * k3q, z + h * k3z, force, s + ds)
    q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
    z = z + h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
    return q, z
