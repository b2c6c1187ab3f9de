"""Right-hand sides of the Crank-Nicolson / Adams-Bashforth 2 momentum predictor.

For each velocity component (interior unknowns only),

    rhs = u^n + dt (-(c1 H^n - c2 H^(n-1)) - grad p^(n-1/2)) + a L u^n + a L_b u_b^(n+1)

with a = dt nu / 2, L the separable viscous operator (coefficients lo, mid, hi, eth as in
vivsim.fluid.navier_stokes.poisson) applied with the boundary values of t_n, and
L_b u_b^(n+1) the part of L u* that involves the known boundary values of t_n+1. One fused
loop per component instead of a dozen array temporaries; the rows run in parallel
(prange), each row by the same code whatever the thread count.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from vivsim.fluid.navier_stokes.convection import FASTMATH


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
    nr = p.shape[0]
    for j in prange(1, nr):
        _ur_row(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta, wall_new,
                outer_new, out, j)
    return out


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _ur_row(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta, wall_new,
            outer_new, out, j):
    """Row j of predictor_rhs_ur (out[j - 1]), the boundary values of t_n+1 added in the
    first and last rows."""
    nr, n = p.shape
    row = out[j - 1]
    row[0] = _ur_point(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta,
                       j, n - 1, 0, 1)
    for i in range(1, n - 1):
        row[i] = _ur_point(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta,
                           j, i - 1, i, i + 1)
    row[n - 1] = _ur_point(ur, hr, hr_prev, p, c1, c2, dt, a, lo, mid, hi, eth, delta,
                           j, n - 2, n - 1, 0)
    if j == 1:
        _add_scaled(row, a * lo[0], wall_new)
    if j == nr - 1:
        _add_scaled(row, a * hi[nr - 2], outer_new)


@njit(cache=True, inline="always")
def _add_scaled(row, factor, values):
    """row += factor * values: the boundary values' part of an end row."""
    for i in range(row.size):
        row[i] += factor * values[i]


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
    for j in prange(ut.shape[0]):
        _ut_row(ut, ht, ht_prev, p, c1, c2, dt, a, lo, mid, hi, eth, r_c, dth, wall_old,
                outer_old, wall_new, outer_new, out, j)
    return out


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _ut_row(ut, ht, ht_prev, p, c1, c2, dt, a, lo, mid, hi, eth, r_c, dth, wall_old,
            outer_old, wall_new, outer_new, out, j):
    """Row j of predictor_rhs_ut, the boundary values of t_n+1 added in the end rows."""
    nr, n = ut.shape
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
    if j == 0:
        _add_scaled(row, a * lo[0], wall_new)
    if j == nr - 1:
        _add_scaled(row, a * hi[nr - 1], outer_new)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def predictor_rhs(velocity, explicit, p, c1, c2, dt, a, lap_r, lap_t, geometry, boundary,
                  out_r, out_t):
    """predictor_rhs_ur and predictor_rhs_ut in one pass over the rows (each reads the
    pressure rows the other just read). velocity = (ur, ut); explicit = (hr, hr_prev, ht,
    ht_prev); lap_r, lap_t = (lo, mid, hi, eth) of each; geometry = (delta, r_c, dtheta);
    boundary = (ut_wall, ut_outer) of t_n, then (wall_ur, outer_ur, wall_ut, outer_ut)."""
    ur, ut = velocity
    hr, hr_prev, ht, ht_prev = explicit
    delta, r_c, dth = geometry
    wall_old, outer_old, wall_ur, outer_ur, wall_ut, outer_ut = boundary
    for j in prange(ut.shape[0]):
        _ut_row(ut, ht, ht_prev, p, c1, c2, dt, a, lap_t[0], lap_t[1], lap_t[2], lap_t[3],
                r_c, dth, wall_old, outer_old, wall_ut, outer_ut, out_t, j)
        if j > 0:
            _ur_row(ur, hr, hr_prev, p, c1, c2, dt, a, lap_r[0], lap_r[1], lap_r[2],
                    lap_r[3], delta, wall_ur, outer_ur, out_r, j)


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
