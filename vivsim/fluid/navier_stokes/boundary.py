"""Boundary values of a Navier-Stokes step, compiled (NavierStokes.advance / _step).

Each is a few operations on one row of n_theta values. As numpy expressions they were
~20 calls of 1-15 us a step (~0.1 ms, 5-8 % of the default-grid step, serial on any
thread count); `step_boundary` makes them all in one call, with numpy's expressions in
numpy's order, so the same bits: the flux balance's sums are numpy's pairwise summation
(`pairwise_sum`).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def rigid_velocity(vx, vy, cos_c, sin_c, cos_f, sin_f):
    """A rigid translation (vx, vy) in the grid's components: (radial at theta_c,
    tangential at theta_c, tangential at theta_f)."""
    n = cos_c.size
    radial_c, tangential_c, tangential_f = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        radial_c[i] = vx * cos_c[i] + vy * sin_c[i]
        tangential_c[i] = -vx * sin_c[i] + vy * cos_c[i]
        tangential_f[i] = -vx * sin_f[i] + vy * cos_f[i]
    return radial_c, tangential_c, tangential_f


@njit(cache=True)
def outer_boundary(ur, ut, ut_outer, dt, outflow_c, outflow_f, dr_outer, delta_outer,
                   inflow_c, inflow_f, freestream_ur, freestream_ut):
    """The outer boundary's values at t + dt: the free stream where inflow_c/inflow_f,
    else convective outflow du/dt + U_n du/dr = 0 (upwind), outflow_* = max(U cos, 0).

    ur at theta_c (the outer face row, from the last two face rows); ut at theta_f (from
    the last cell row across delta_outer). Not yet flux-balanced (flux_balance).
    """
    nr, n = ut.shape
    ur_b, ut_b = np.empty(n), np.empty(n)
    for i in range(n):
        if inflow_c[i]:
            ur_b[i] = freestream_ur[i]
        else:
            ur_b[i] = ur[nr, i] - dt * outflow_c[i] * (ur[nr, i] - ur[nr - 1, i]) / dr_outer
        if inflow_f[i]:
            ut_b[i] = freestream_ut[i]
        else:
            ut_b[i] = ut_outer[i] - dt * outflow_f[i] * (ut_outer[i] - ut[nr - 1, i]) / delta_outer
    return ur_b, ut_b


@njit(cache=True)
def _block_sum(a, start, n):
    """numpy's sum of a block of at most 128: 8 interleaved partial sums, then the rest."""
    if n < 8:
        total = 0.0
        for i in range(start, start + n):
            total += a[i]
        return total
    r0, r1, r2, r3 = a[start], a[start + 1], a[start + 2], a[start + 3]
    r4, r5, r6, r7 = a[start + 4], a[start + 5], a[start + 6], a[start + 7]
    for i in range(start + 8, start + n - n % 8, 8):
        r0, r1, r2, r3 = r0 + a[i], r1 + a[i + 1], r2 + a[i + 2], r3 + a[i + 3]
        r4, r5, r6, r7 = r4 + a[i + 4], r5 + a[i + 5], r6 + a[i + 6], r7 + a[i + 7]
    total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    for k in range(start + n - n % 8, start + n):
        total += a[k]
    return total


@njit(cache=True)
def pairwise_sum(a, start, n):
    """a[start:start + n].sum() as numpy sums a contiguous float64 row, so the same bits:
    blocks of at most 128 (`_block_sum`), longer rows halved (at a multiple of 8) and the
    halves' sums added. numpy recurses; this walks the same tree with an explicit stack
    (Numba's cache cannot hold a recursive function)."""
    if n <= 128:
        return _block_sum(a, start, n)
    first, size = np.empty(64, np.int64), np.empty(64, np.int64)
    stage, left = np.zeros(64, np.int64), np.empty(64)
    depth, first[0], size[0] = 0, start, n
    while True:
        if size[depth] > 128:  # descend into the left half
            stage[depth] = 1
            half = size[depth] // 2 - (size[depth] // 2) % 8
            first[depth + 1], size[depth + 1], stage[depth + 1] = first[depth], half, 0
            depth += 1
            continue
        value = _block_sum(a, first[depth], size[depth])
        depth -= 1
        while depth >= 0 and stage[depth] == 2:  # a right half: combine, go up
            value = left[depth] + value
            depth -= 1
        if depth < 0:
            return value
        left[depth], stage[depth] = value, 2  # a left half: now the right one
        half = size[depth] // 2 - (size[depth] // 2) % 8
        first[depth + 1], size[depth + 1] = first[depth] + half, size[depth] - half
        stage[depth + 1] = 0
        depth += 1


@njit(cache=True)
def flux_balance(outer_ur, wall_ur, r_wall, r_outer, outflow, n_out):
    """Shift outer_ur where `outflow` (n_out cells) so that the net volume flux through the
    domain is zero (the pure-Neumann Poisson problem's compatibility), in place."""
    net = r_outer * pairwise_sum(outer_ur, 0, outer_ur.size) - r_wall * pairwise_sum(
        wall_ur, 0, wall_ur.size)
    if n_out and abs(net) > 0.0:
        shift = net / (r_outer * n_out)
        for i in range(outer_ur.size):
            if outflow[i]:
                outer_ur[i] = outer_ur[i] - shift


@njit(cache=True)
def step_boundary(ur, ut, ut_outer, mesh_velocity, wall_velocity, dt, trig, outer, flux):
    """All boundary values of one step, in one call: the mesh velocity at t_n (components
    as rigid_velocity's), the wall's u_r, u_theta and the outer boundary's at t + dt
    (flux-balanced). mesh_velocity, wall_velocity: (vx, vy) of the body at t_n and the
    wall velocity taken for t + dt; trig = (cos, sin at theta_c, at theta_f); outer =
    outer_boundary's constants; flux = (r_wall, r_outer, outflow, n_out)."""
    cos_c, sin_c, cos_f, sin_f = trig
    mesh = rigid_velocity(mesh_velocity[0], mesh_velocity[1], cos_c, sin_c, cos_f, sin_f)
    wall_ur, _, wall_ut = rigid_velocity(wall_velocity[0], wall_velocity[1], cos_c, sin_c,
                                         cos_f, sin_f)
    outer_ur, outer_ut = outer_boundary(ur, ut, ut_outer, dt, *outer)
    flux_balance(outer_ur, wall_ur, *flux)
    return mesh, wall_ur, wall_ut, outer_ur, outer_ut
