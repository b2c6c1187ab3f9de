"""Right-hand sides of the Crank-Nicolson / Adams-Bashforth 2 momentum predictor.

For each velocity component (interior unknowns only),

    rhs = u^n + dt (-(c1 H^n - c2 H^(n-1)) - grad p^(n-1/2)) + a L u^n + a L_b u_b^(n+1)

with a = dt nu / 2, L the separable viscous operator (coefficients lo, mid, hi, eth as in
vivsim.fluid.poisson) applied with the boundary values of t_n, and L_b u_b^(n+1) the part
of L u* that involves the known boundary values of t_n+1. One fused loop per component
instead of a dozen array temporaries; the rows run in parallel (prange), each row by the
same code whatever the thread count.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .ns_convection import FASTMATH


@njit(cache=True, inline="always")
def _ur_point(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta, j, im, i, ip):
    k = j - 1
    lap = (lo[k] * ur[j - 1, i] + mid[k] * ur[j, i] + hi[k] * ur[j + 1, i]
           + eth[k] * (ur[j, ip] - 2.0 * ur[j, i] + ur[j, im]))
    h = c1 * hr[j, i] - c2 * hr_prev[j, i]
    grad_p = (p[j, i] - p[j - 1, i]) / delta[j]
    return ur[j, i] + dt * (-h - grad_p) + a * lap


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def predictor_rhs_ur(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta,
                     wall_new, outer_new, out):
    """out[j - 1] for the interior radial faces j = 1..n_r-1; row 0/n_r of ur are the
    boundary values of t_n. The periodic ends are done apart so the inner loop vectorises."""
    nr, n = p.shape
    for j in prange(1, nr):
        row = out[j - 1]
        row[0] = _ur_point(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta,
                           j, n - 1, 0, 1)
        for i in range(1, n - 1):
            row[i] = _ur_point(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta,
                               j, i - 1, i, i + 1)
        row[n - 1] = _ur_point(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta,
                               j, n - 2, n - 1, 0)
    for i in range(n):
        out[0, i] += a * lo[0] * wall_new[i]
        out[nr - 2, i] += a * hi[nr - 2] * outer_new[i]
    return out


@njit(cache=True, inline="always")
def _ut_point(ut, ht, ht_prev, p, c1, c2, dt, a, lo, mid, hi, eth, r_c, dth, below, above,
              j, im, i, ip):
    lap = (lo[j] * below[i] + mid[j] * ut[j, i] + hi[j] * above[i]
           + eth[j] * (ut[j, ip] - 2.0 * ut[j, i] + ut[j, im]))
    h = c1 * ht[j, i] - c2 * ht_prev[j, i]
    grad_p = (p[j, i] - p[j, im]) / (r_c[j] * dth)
    return ut[j, i] + dt * (-h - grad_p) + a * lap


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def predictor_rhs_ut(ut, ht, ht_prev, p, c1, c2, dt, a, lo, mid, hi, eth, r_c, dth,
                     wall_old, outer_old, wall_new, outer_new, out):
    """out[j] for all u_theta rows; the first/last rows reach the wall/outer boundary. The
    periodic ends are done apart so the inner loop vectorises."""
    nr, n = ut.shape
    for j in prange(nr):
        below = ut[j - 1] if j > 0 else wall_old
        above = ut[j + 1] if j < nr - 1 else outer_old
        row = out[j]
        row[0] = _ut_point(ut, ht, ht_prev, p, c1, c2, dt, a, lo, mid, hi, eth, r_c, dth,
                           below, above, j, n - 1, 0, 1)
        for i in range(1, n - 1):
            row[i] = _ut_point(ut, ht, ht_prev, p, c1, c2, dt, a, lo, mid, hi, eth, r_c,
                               dth, below, above, j, i - 1, i, i + 1)
        row[n - 1] = _ut_point(ut, ht, ht_prev, p, c1, c2, dt, a, lo, mid, hi, eth, r_c,
                               dth, below, above, j, n - 2, n - 1, 0)
    for i in range(n):
        out[0, i] += a * lo[0] * wall_new[i]
        out[nr - 1, i] += a * hi[nr - 1] * outer_new[i]
    return out


def laplacian_ur_coefficients(mesh):
    """Separable part of (lap u)_r = lap u_r - u_r/r^2 on the interior radial faces."""
    j = np.arange(1, mesh.n_r)
    lo = mesh.r_c[j - 1] / (mesh.r_m[j] * mesh.delta[j] * mesh.dr[j - 1])
    hi = mesh.r_c[j] / (mesh.r_m[j] * mesh.delta[j] * mesh.dr[j])
    mid = -(lo + hi) - 1.0 / mesh.r_f[j] ** 2
    return lo, mid, hi, 1.0 / (mesh.r_f[j] * mesh.dtheta) ** 2


def laplacian_ut_coefficients(mesh):
    """Separable part of (lap u)_th = lap u_th - u_th/r^2; the end rows reach the boundary."""
    lo = mesh.r_f[:-1] / (mesh.r_c * mesh.dr * mesh.delta[:-1])
    hi = mesh.r_f[1:] / (mesh.r_c * mesh.dr * mesh.delta[1:])
    mid = -(lo + hi) - 1.0 / mesh.r_c**2
    return lo, mid, hi, 1.0 / (mesh.r_c * mesh.dtheta) ** 2
