"""The projection's pointwise kernels on the polar MAC grid (NavierStokes step 3).

The divergence of the predicted velocity (the Poisson right-hand side), the correction
u <- u - dt grad(phi) on the interior faces, and the pressure update p + phi. The discrete
divergence and gradient are adjoint (navier_stokes.poisson.poisson_coefficients), so
the projected field is divergence-free to round-off. Rows run in parallel (prange), each row
by the same code whatever the thread count.
"""

from __future__ import annotations

from numba import njit, prange

from vivsim.fluid.navier_stokes.convection import FASTMATH


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def divergence(ur, ut, r_f, r_c, dr, dth, out, per=1.0):
    """Discrete divergence per unit area of every cell, divided by `per` (the projection
    passes dt: the Poisson right-hand side in the same pass; 1 changes no bit)."""
    nr, n = ut.shape
    for j in prange(nr):
        a, b = 1.0 / (r_c[j] * dr[j]), 1.0 / (r_c[j] * dth)
        for i in range(n - 1):
            radial = (r_f[j + 1] * ur[j + 1, i] - r_f[j] * ur[j, i]) * a - ut[j, i] * b
            out[j, i] = (radial + ut[j, i + 1] * b) / per
        radial = (r_f[j + 1] * ur[j + 1, n - 1] - r_f[j] * ur[j, n - 1]) * a - ut[j, n - 1] * b
        out[j, n - 1] = (radial + ut[j, 0] * b) / per
    return out


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def add_into(a, b, out):
    """out <- a + b (the pressure update p + phi), rows in parallel."""
    for j in prange(a.shape[0]):
        for i in range(a.shape[1]):
            out[j, i] = a[j, i] + b[j, i]
    return out


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def project(ur, ut, phi, delta, r_c, dth, scale):
    """u <- u - scale * grad(phi) on the interior faces (boundary normal velocities kept)."""
    nr, n = ut.shape
    for j in prange(1, nr):
        a = scale / delta[j]
        for i in range(n):
            ur[j, i] -= a * (phi[j, i] - phi[j - 1, i])
    for j in prange(nr):
        b = scale / (r_c[j] * dth)
        ut[j, 0] -= b * (phi[j, 0] - phi[j, n - 1])
        for i in range(1, n):
            ut[j, i] -= b * (phi[j, i] - phi[j, i - 1])


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def project_with_pressure(ur, ut, phi, delta, r_c, dth, scale, p, p_new):
    """project, and p_new <- p + phi (add_into) in the same pass over phi's rows."""
    nr, n = ut.shape
    for j in prange(nr):
        if j > 0:
            a = scale / delta[j]
            for i in range(n):
                ur[j, i] -= a * (phi[j, i] - phi[j - 1, i])
        b = scale / (r_c[j] * dth)
        ut[j, 0] -= b * (phi[j, 0] - phi[j, n - 1])
        for i in range(1, n):
            ut[j, i] -= b * (phi[j, i] - phi[j, i - 1])
        for i in range(n):
            p_new[j, i] = p[j, i] + phi[j, i]
