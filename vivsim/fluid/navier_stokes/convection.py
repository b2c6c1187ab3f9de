"""Explicit momentum terms on the polar MAC grid: convection and the viscous coupling.

Formulation (b) of the solver: the mesh is fixed to the cylinder, which translates with
velocity V(t); the unknowns are the absolute (inertial-frame) velocity components, which
are advected by the velocity relative to the mesh, w = u - V:

    du/dt + (w . grad) u = -grad p + nu lap u        (div u = div w = 0)

In polar components, with div w = 0,

    (w.grad u)_r  = (1/r) d(r w_r u_r)/dr + (1/r) d(w_th u_r)/dth - w_th u_th / r
    (w.grad u)_th = (1/r) d(r w_r u_th)/dr + (1/r) d(w_th u_th)/dth + w_th u_r / r

discretised as fluxes through the faces of each staggered control volume, the advected
value interpolated by QUICK (upwind-biased quadratic, Leonard 1979) or linearly
("central"). The vector Laplacian's coupling terms -(2/r^2) du_th/dth (u_r equation) and
+(2/r^2) du_r/dth (u_th equation) are returned here too: they are treated explicitly
(Adams-Bashforth) so that the implicit viscous operators stay separable (FFT + tridiagonal).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

#: the fast-math flags of the kernels: only those that never change a finite value (no
#: reassociation, FMA contraction or reciprocal approximation), so that every value is
#: the same however LLVM vectorises, inlines or splits a loop over threads: results are
#: bit-identical for any thread count and whether a kernel was compiled now or cached
FASTMATH = {"nnan", "ninf"}


@njit(cache=True, inline="always")
def face_value(f, um, uc, ud, up, quick):
    """Advected value at the face between uc (upwind side if f > 0) and ud.

    um is upstream of uc, up downstream of ud. QUICK = linear interpolation minus 1/8 of
    the upwind-side second difference (written branch-free so that loops vectorise).
    """
    lin = 0.5 * (uc + ud)
    if not quick:
        return lin
    curv = (um - 2.0 * uc + ud) if f >= 0.0 else (uc - 2.0 * ud + up)
    return lin - 0.125 * curv


@njit(cache=True)
def pad_theta(a):
    """Copy of a (rows, n) with two periodic ghost columns on each side."""
    return pad_theta_into(a, np.empty((a.shape[0], a.shape[1] + 4)))


@njit(cache=True, parallel=True)
def pad_theta_into(a, out):
    """out <- a (rows, n) with two periodic ghost columns on each side; returns out."""
    for j in prange(a.shape[0]):
        _pad_row(a, out, j)
    return out


@njit(cache=True, inline="always")
def _pad_row(a, out, j):
    """Row j of pad_theta_into."""
    n = a.shape[1]
    out[j, 2:n + 2] = a[j]
    out[j, :2] = a[j, n - 2:]
    out[j, n + 2:] = a[j, :2]


@njit(cache=True)
def pad_theta_1d(a):
    n = a.size
    out = np.empty(n + 4)
    out[2:n + 2] = a
    out[:2] = a[n - 2:]
    out[n + 2:] = a[:2]
    return out


@njit(cache=True, inline="always")
def _radial_flux_ur(U, VRC, r_f, j, c, quick):
    """Radial convective flux difference (fa qa - fb qb) of the u_r control volume at face j:
    fluxes r w_r at the cell centres above (j) and below (j - 1), QUICK where it fits."""
    nr = U.shape[0] - 1
    fa = 0.5 * (r_f[j] * (U[j, c] - VRC[c]) + r_f[j + 1] * (U[j + 1, c] - VRC[c]))
    fb = 0.5 * (r_f[j - 1] * (U[j - 1, c] - VRC[c]) + r_f[j] * (U[j, c] - VRC[c]))
    # value at centre j (between faces j, j+1): need j-1 and j+2 for QUICK
    if quick and j + 2 <= nr:
        qa = face_value(fa, U[j - 1, c], U[j, c], U[j + 1, c], U[j + 2, c], True)
    elif quick and fa >= 0.0:
        qa = face_value(fa, U[j - 1, c], U[j, c], U[j + 1, c], 0.0, True)
    else:
        qa = 0.5 * (U[j, c] + U[j + 1, c])
    if quick and j >= 2:
        qb = face_value(fb, U[j - 2, c], U[j - 1, c], U[j, c], U[j + 1, c], True)
    elif quick and fb < 0.0:
        qb = face_value(fb, 0.0, U[j - 1, c], U[j, c], U[j + 1, c], True)
    else:
        qb = 0.5 * (U[j - 1, c] + U[j, c])
    return fa * qa - fb * qb


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def radial_momentum_terms(padded, velocity, geometry, nu, quick, hr):
    """hr <- (w.grad u)_r + (2 nu / r^2) du_th/dth on the interior radial faces j = 1..n_r-1;
    each u_r control volume spans r_c[j-1]..r_c[j], theta_f[i]..theta_f[i+1]."""
    for j in prange(1, padded[1].shape[0]):
        _radial_row(padded, velocity, geometry, nu, quick, hr, j)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _radial_row(padded, velocity, geometry, nu, quick, hr, j):
    U, T = padded
    VRC, VTC, VTF = velocity
    r_f, r_c, r_m, dr, delta, dth = geometry
    n = T.shape[1] - 4
    weight = (r_f[j] - r_c[j - 1]) / delta[j]  # linear interpolation of u_th to r_f[j]
    for i in range(n):
        c = i + 2  # column in the padded copies
        conv = _radial_flux_ur(U, VRC, r_f, j, c, quick) / (r_m[j] * delta[j])
        # angular faces theta_f[i] (left) and theta_f[i+1] (right), u_th interpolated to r_f[j]
        utl = T[j - 1, c] + weight * (T[j, c] - T[j - 1, c])
        utr = T[j - 1, c + 1] + weight * (T[j, c + 1] - T[j - 1, c + 1])
        wl = utl - VTF[c]
        wr = utr - VTF[c + 1]
        ql = face_value(wl, U[j, c - 2], U[j, c - 1], U[j, c], U[j, c + 1], quick)
        qr = face_value(wr, U[j, c - 1], U[j, c], U[j, c + 1], U[j, c + 2], quick)
        conv += (wr * qr - wl * ql) / (r_m[j] * dth)
        # curvature (centrifugal) term
        utc = 0.5 * (utl + utr)
        conv -= (utc - VTC[c]) * utc / r_f[j]
        # viscous coupling -(2/r^2) du_th/dth, moved to the explicit side
        coupling = -2.0 * (utr - utl) / (dth * r_f[j] ** 2)
        hr[j, i] = conv - nu * coupling


@njit(cache=True, inline="always")
def _radial_flux_ut(U, T, VRC, ut_wall, ut_outer, r_f, r_c, delta, j, c, quick):
    """Radial convective flux difference (fa qa - fb qb) of the u_th control volume of row
    j: fluxes r w_r at faces j (below) and j+1 (above), averaged in theta."""
    nr = T.shape[0]
    i = c - 2
    fb = 0.5 * r_f[j] * (U[j, c - 1] - VRC[c - 1] + U[j, c] - VRC[c])
    fa = 0.5 * r_f[j + 1] * (U[j + 1, c - 1] - VRC[c - 1] + U[j + 1, c] - VRC[c])
    if j == 0:
        qb = ut_wall[i]
    elif quick and j >= 2 and j + 1 < nr:
        qb = face_value(fb, T[j - 2, c], T[j - 1, c], T[j, c], T[j + 1, c], True)
    else:
        qb = T[j - 1, c] + (r_f[j] - r_c[j - 1]) / delta[j] * (T[j, c] - T[j - 1, c])
    if j == nr - 1:
        qa = ut_outer[i]
    elif quick and j >= 1 and j + 2 < nr:
        qa = face_value(fa, T[j - 1, c], T[j, c], T[j + 1, c], T[j + 2, c], True)
    else:
        qa = T[j, c] + (r_f[j + 1] - r_c[j]) / delta[j + 1] * (T[j + 1, c] - T[j, c])
    return fa * qa - fb * qb


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def angular_momentum_terms(padded, boundary, velocity, geometry, nu, quick, ht):
    """ht <- (w.grad u)_th - (2 nu / r^2) du_r/dth; each u_th control volume spans
    r_f[j]..r_f[j+1], theta_c[i-1]..theta_c[i]."""
    for j in prange(padded[1].shape[0]):
        _angular_row(padded, boundary, velocity, geometry, nu, quick, ht, j)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def momentum_terms(padded, boundary, velocity, geometry, nu, quick, hr, ht):
    """hr, ht <- (w.grad)u - nu * (vector-Laplacian coupling) for u_r (interior faces) and
    u_th: radial_momentum_terms and angular_momentum_terms in one pass over the rows.

    padded = pad_theta copies of ur (n_r+1, n) and ut (n_r, n); boundary = (ut_wall,
    ut_outer), u_th on the wall and the outer boundary; velocity = pad_theta_1d copies of
    the mesh velocity's components (vr_c, vt_c, vt_f) at theta_c (r, theta) and at theta_f
    (theta); geometry = (r_f, r_c, r_m, dr, delta, dtheta) of the grid. hr has the shape of
    ur (rows 0 and n_r unused), ht that of ut. The rows whose QUICK stencils lie wholly
    inside the grid (all but two at each end) take the branch-free row bodies, which
    vectorise (2.6x faster than the general ones, with the same arithmetic)."""
    nr = padded[1].shape[0]
    for j in prange(nr):
        if quick and 2 <= j <= nr - 3:
            _radial_row_interior(padded, velocity, geometry, nu, hr, j)
            _angular_row_interior(padded, velocity, geometry, nu, ht, j)
            continue
        if j > 0:
            _radial_row(padded, velocity, geometry, nu, quick, hr, j)
        _angular_row(padded, boundary, velocity, geometry, nu, quick, ht, j)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _angular_row(padded, boundary, velocity, geometry, nu, quick, ht, j):
    U, T = padded
    ut_wall, ut_outer = boundary
    VRC, VTC, VTF = velocity
    r_f, r_c, r_m, dr, delta, dth = geometry
    n = T.shape[1] - 4
    for i in range(n):
        c = i + 2
        radial = _radial_flux_ut(U, T, VRC, ut_wall, ut_outer, r_f, r_c, delta, j, c, quick)
        conv = radial / (r_c[j] * dr[j])
        # angular fluxes at the cell centres theta_c[i-1] (left) and theta_c[i] (right)
        wl = 0.5 * (T[j, c - 1] + T[j, c]) - VTC[c - 1]
        wr = 0.5 * (T[j, c] + T[j, c + 1]) - VTC[c]
        ql = face_value(wl, T[j, c - 2], T[j, c - 1], T[j, c], T[j, c + 1], quick)
        qr = face_value(wr, T[j, c - 1], T[j, c], T[j, c + 1], T[j, c + 2], quick)
        conv += (wr * qr - wl * ql) / (r_c[j] * dth)
        # curvature (Coriolis-like) term, u_r averaged to the u_th point
        urc_l = 0.5 * (U[j, c - 1] + U[j + 1, c - 1])
        urc_r = 0.5 * (U[j, c] + U[j + 1, c])
        conv += (T[j, c] - VTF[c]) * 0.5 * (urc_l + urc_r) / r_c[j]
        coupling = 2.0 * (urc_r - urc_l) / (dth * r_c[j] ** 2)
        ht[j, i] = conv - nu * coupling


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _radial_row_interior(padded, velocity, geometry, nu, hr, j):
    """_radial_row with QUICK on a row whose stencils need no boundary (2 <= j <= n_r - 2):
    the same arithmetic, with the row slices and factors taken out of the loop."""
    U, T = padded
    VRC, VTC, VTF = velocity
    r_f, r_c, r_m, dr, delta, dth = geometry
    n = T.shape[1] - 4
    weight = (r_f[j] - r_c[j - 1]) / delta[j]
    Um2, Um1, U0, Up1, Up2 = U[j - 2], U[j - 1], U[j], U[j + 1], U[j + 2]
    Tm1, T0 = T[j - 1], T[j]
    rf_below, rf, rf_above = r_f[j - 1], r_f[j], r_f[j + 1]
    radial_volume, angular_volume = r_m[j] * delta[j], r_m[j] * dth
    for i in range(n):
        c = i + 2
        fa = 0.5 * (rf * (U0[c] - VRC[c]) + rf_above * (Up1[c] - VRC[c]))
        fb = 0.5 * (rf_below * (Um1[c] - VRC[c]) + rf * (U0[c] - VRC[c]))
        qa = face_value(fa, Um1[c], U0[c], Up1[c], Up2[c], True)
        qb = face_value(fb, Um2[c], Um1[c], U0[c], Up1[c], True)
        conv = (fa * qa - fb * qb) / radial_volume
        utl = Tm1[c] + weight * (T0[c] - Tm1[c])
        utr = Tm1[c + 1] + weight * (T0[c + 1] - Tm1[c + 1])
        wl = utl - VTF[c]
        wr = utr - VTF[c + 1]
        ql = face_value(wl, U0[c - 2], U0[c - 1], U0[c], U0[c + 1], True)
        qr = face_value(wr, U0[c - 1], U0[c], U0[c + 1], U0[c + 2], True)
        conv += (wr * qr - wl * ql) / angular_volume
        utc = 0.5 * (utl + utr)
        conv -= (utc - VTC[c]) * utc / rf
        coupling = -2.0 * (utr - utl) / (dth * rf**2)
        hr[j, i] = conv - nu * coupling


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _angular_row_interior(padded, velocity, geometry, nu, ht, j):
    """_angular_row with QUICK on a row whose stencils need no boundary (2 <= j <= n_r - 3)."""
    U, T = padded
    VRC, VTC, VTF = velocity
    r_f, r_c, r_m, dr, delta, dth = geometry
    n = T.shape[1] - 4
    Tm2, Tm1, T0, Tp1, Tp2 = T[j - 2], T[j - 1], T[j], T[j + 1], T[j + 2]
    U0, Up1 = U[j], U[j + 1]
    rf, rf_above, rc = r_f[j], r_f[j + 1], r_c[j]
    radial_volume, angular_volume = rc * dr[j], rc * dth
    for i in range(n):
        c = i + 2
        fb = 0.5 * rf * (U0[c - 1] - VRC[c - 1] + U0[c] - VRC[c])
        fa = 0.5 * rf_above * (Up1[c - 1] - VRC[c - 1] + Up1[c] - VRC[c])
        qb = face_value(fb, Tm2[c], Tm1[c], T0[c], Tp1[c], True)
        qa = face_value(fa, Tm1[c], T0[c], Tp1[c], Tp2[c], True)
        conv = (fa * qa - fb * qb) / radial_volume
        wl = 0.5 * (T0[c - 1] + T0[c]) - VTC[c - 1]
        wr = 0.5 * (T0[c] + T0[c + 1]) - VTC[c]
        ql = face_value(wl, T0[c - 2], T0[c - 1], T0[c], T0[c + 1], True)
        qr = face_value(wr, T0[c - 1], T0[c], T0[c + 1], T0[c + 2], True)
        conv += (wr * qr - wl * ql) / angular_volume
        urc_l = 0.5 * (U0[c - 1] + Up1[c - 1])
        urc_r = 0.5 * (U0[c] + Up1[c])
        conv += (T0[c] - VTF[c]) * 0.5 * (urc_l + urc_r) / rc
        coupling = 2.0 * (urc_r - urc_l) / (dth * rc**2)
        ht[j, i] = conv - nu * coupling


# The simple loops below keep the periodic wrap out of the inner loop (the last or first
# column is done apart), so that it vectorises. The kernels of a step run their radial rows
# in parallel (prange; the thread count is NavierStokes `threads`).


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _cfl_row_rate(ur, ut, vr_c, vt_c, dr, r_c, dth, j):
    """Row j's max of |w_r|/dr + |w_th|/(r dth) (max_cfl_rate)."""
    n = ut.shape[1]
    a, b = 1.0 / dr[j], 1.0 / (r_c[j] * dth)
    worst = 0.0
    for i in range(n - 1):
        wr = 0.5 * (ur[j, i] + ur[j + 1, i]) - vr_c[i]
        wt = 0.5 * (ut[j, i] + ut[j, i + 1]) - vt_c[i]
        worst = max(worst, abs(wr) * a + abs(wt) * b)
    wr = 0.5 * (ur[j, n - 1] + ur[j + 1, n - 1]) - vr_c[n - 1]
    wt = 0.5 * (ut[j, n - 1] + ut[j, 0]) - vt_c[n - 1]
    return max(worst, abs(wr) * a + abs(wt) * b)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _max_of_rows(row_worst):
    """The rows' maxima, in order (a max is exact: no thread count changes it)."""
    worst = 0.0
    for j in range(row_worst.size):
        worst = max(worst, row_worst[j])
    return worst


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def max_cfl_rate(ur, ut, vr_c, vt_c, dr, r_c, dth):
    """max over cells of |w_r|/dr + |w_th|/(r dth): the CFL number per unit time step.

    Each row's maximum is taken apart (rows in parallel), then the rows' in order: a max
    is exact, so the result does not depend on the thread count."""
    nr = ut.shape[0]
    row_worst = np.zeros(nr)
    for j in prange(nr):
        row_worst[j] = _cfl_row_rate(ur, ut, vr_c, vt_c, dr, r_c, dth, j)
    return _max_of_rows(row_worst)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def padded_with_cfl_rate(ur, ut, vr_c, vt_c, dr, r_c, dth, pad_ur, pad_ut):
    """max_cfl_rate, and pad_theta_into(ur, pad_ur), pad_theta_into(ut, pad_ut), in one
    pass over the rows (the step reads ur and ut once for the three)."""
    nr = ut.shape[0]
    row_worst = np.zeros(nr)
    for j in prange(nr + 1):
        _pad_row(ur, pad_ur, j)
        if j < nr:
            _pad_row(ut, pad_ut, j)
            row_worst[j] = _cfl_row_rate(ur, ut, vr_c, vt_c, dr, r_c, dth, j)
    return _max_of_rows(row_worst)


@njit(cache=True)
def vorticity_centres(ur, ut, ut_wall, ut_outer, r_f, r_c, delta, dth, out):
    """Vorticity (1/r) d(r u_th)/dr - (1/r) du_r/dth at the corners, averaged to cell centres."""
    nr, n = ut.shape
    for j in range(nr):
        for i in range(n):
            ip = i + 1 if i < n - 1 else 0
            acc = 0.0
            for jj in (j, j + 1):
                for ii in (i, ip):
                    below = r_f[0] * ut_wall[ii] if jj == 0 else r_c[jj - 1] * ut[jj - 1, ii]
                    above = r_f[nr] * ut_outer[ii] if jj == nr else r_c[jj] * ut[jj, ii]
                    curl = (above - below) / delta[jj] - (ur[jj, ii] - ur[jj, ii - 1]) / dth
                    acc += curl / r_f[jj]
            out[j, i] = 0.25 * acc
    return out
