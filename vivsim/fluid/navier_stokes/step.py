"""The projection step's array work in one Numba call (NavierStokes._step).

The step is a dozen passes over the grid (vivsim.fluid.navier_stokes, steps 1-3): CFL
maximum, explicit terms, predictor right-hand sides, the two Crank-Nicolson solves,
divergence, Poisson solve, projection. Called one by one from Python, each pays a
dispatch and its temporaries an allocation, ~0.3 ms a step on the default grid, which no
thread count shortens. `projection_step` calls the same kernels from compiled code: each
still runs its own loops on the current threads, with the same arithmetic. The step's
intermediate arrays live in a work space made once per grid (`work_space`), so a step
allocates only its five new fields.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from vivsim.fluid.navier_stokes.convection import (
    momentum_terms,
    pad_theta_1d,
    padded_with_cfl_rate,
)
from vivsim.fluid.navier_stokes.poisson import (
    fourier_tridiagonal_solve_into,
    solve_two,
    spectrum_space,
)
from vivsim.fluid.navier_stokes.predictor import predictor_rhs
from vivsim.fluid.navier_stokes.projection import divergence, project_with_pressure


@njit(cache=True)
def projection_step(fields, boundary, mesh_velocity, geometry, laplacians, solvers,
                    scalars, quick, threads, source, work, out):
    """One step's fields; returns the CFL number per unit dt of the fields at t_n.

    fields = (ur, ut, p, hr_prev, ht_prev) at t_n; boundary = (ut_wall, ut_outer) of t_n,
    then (wall_ur, outer_ur, wall_ut, outer_ut) of t_n+1; mesh_velocity = (vr_c, vt_c,
    vt_f); geometry = (r_f, r_c, r_m, dr, delta, dtheta); laplacians = (lo, mid, hi, eth)
    of the u_r, then of the u_theta separable Laplacian; solvers = (lo, inv, cp) of the
    u_r, u_theta and Poisson solvers; scalars = (nu, c1, c2, dt, a = dt nu / 2);
    quick: QUICK (else central) convection; threads: the Poisson solve's blocks; source =
    (s_r, s_t), added as dt * s where not empty; work = work_space(ur, ut), overwritten.
    out = (hr, ht, ur_new, ut_new, p_new), overwritten (hr's rows 0 and n_r with 0).
    """
    ur, ut, p, hr_prev, ht_prev = fields
    ut_wall, ut_outer, wall_ur, outer_ur, wall_ut, outer_ut = boundary
    vr_c, vt_c, vt_f = mesh_velocity
    r_f, r_c, r_m, dr, delta, dth = geometry
    nu, c1, c2, dt, a = scalars
    hr, ht, ur_new, ut_new, p_new = out
    pad_ur, pad_ut, rhs_r, rhs_t, div, phi, hat_r, hat_t, hat_p = work
    nr, n = ut.shape
    rate = padded_with_cfl_rate(ur, ut, vr_c, vt_c, dr, r_c, dth, pad_ur, pad_ut)
    hr[0] = 0.0  # the boundary rows of hr, which no term reaches: kept at 0
    hr[nr] = 0.0
    momentum_terms((pad_ur, pad_ut),
                   (ut_wall, ut_outer),
                   (pad_theta_1d(vr_c), pad_theta_1d(vt_c), pad_theta_1d(vt_f)), geometry,
                   nu, quick, hr, ht)
    predictor_rhs((ur, ut), (hr, hr_prev, ht, ht_prev), p, c1, c2, dt, a, laplacians[:4],
                  laplacians[4:], (delta, r_c, dth), boundary, rhs_r, rhs_t)
    source_r, source_t = source
    if source_r.size:
        rhs_r += dt * source_r[1:nr]
        rhs_t += dt * source_t
    solve_two((rhs_r, solvers[0], solvers[1], solvers[2], hat_r),
              (rhs_t, solvers[3], solvers[4], solvers[5], hat_t), ur_new[1:nr], ut_new)
    ur_new[0] = wall_ur
    ur_new[nr] = outer_ur
    divergence(ur_new, ut_new, r_f, r_c, dr, dth, div, dt)
    fourier_tridiagonal_solve_into(div, solvers[6], solvers[7], solvers[8], True, threads,
                                   hat_p, phi)
    project_with_pressure(ur_new, ut_new, phi, delta, r_c, dth, dt, p, p_new)
    return rate


@njit(cache=True)
def work_space(ur, ut):
    """The intermediate arrays of projection_step on the grid of (ur, ut): the periodic
    copies, predictor right-hand sides, divergence, pressure correction and the three
    solves' spectra."""
    nr, n = ut.shape
    rhs_r = np.empty((nr - 1, n))
    return (np.empty((nr + 1, n + 4)), np.empty((nr, n + 4)), rhs_r, np.empty((nr, n)),
            np.empty((nr, n)), np.empty((nr, n)), spectrum_space(rhs_r), spectrum_space(ut),
            spectrum_space(ut))
