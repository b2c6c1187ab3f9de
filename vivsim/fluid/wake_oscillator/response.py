"""The wake oscillator's free response over many reduced velocities at once (pure kernel).

`vivsim calibrate` fits the wake coefficients to Navier-Stokes sweeps; each trial of the
fit integrates the coupled body-wake system of vivsim.fluid.wake_oscillator (the
equations in its docstring, with the body's added mass moved to the left-hand side as
the structure does) for every Ur of the sweep. The loop in vivsim.simulation integrates
the same equations, staggered, at second order in dt; this kernel uses one RK4 over the
whole state, which agrees with it to O(dt^2) (tests/test_calibration.py).

State per point: x, y, x', y', q, q'. Units are vivsim's (D = U = rho = 1).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _rhs(s, out, epsilon, coupling, cl0, omega_f, stall_damping, cd0, mass, k_x, k_y,
         c_x, c_y, in_line):  # fmt: skip
    x, y, vx, vy, q, qd = s[0], s[1], s[2], s[3], s[4], s[5]
    ay = (0.25 * cl0 * q - stall_damping * vy - c_y * vy - k_y * y) / mass
    ax = 0.0
    if in_line:
        u_rel = 1.0 - vx
        ax = (0.5 * cd0 * math.hypot(u_rel, vy) * u_rel - c_x * vx - k_x * x) / mass
    out[0], out[1], out[2], out[3], out[4] = vx, vy, ax, ay, qd
    out[5] = -epsilon * omega_f * (q * q - 1.0) * qd - omega_f**2 * q + coupling * ay


@njit(cache=True)
def free_response(epsilon, coupling, k_x, k_y, c_x, c_y, cl0, strouhal, stall, cd0,
                  added_mass, mass, in_line, t_end, dt, t_window):  # fmt: skip
    """Free response from rest (q = 2, the fixed cylinder's limit cycle) of each point.

    epsilon, coupling, k_x, k_y, c_x, c_y: arrays, one entry per point (coefficients
    already scaled to the point's Ur); the rest are scalars (added_mass in kg, i.e.
    C_M rho pi D^2 / 4). Over t >= t_end - t_window: returns y_max (max |y|), the in-line
    half peak-to-peak x', and f_y, the mean frequency of y's upward zero crossings.
    """
    n = epsilon.size
    y_max, x_amp, f_y = np.zeros(n), np.zeros(n), np.zeros(n)
    omega_f = 2.0 * math.pi * strouhal
    stall_damping = stall * omega_f
    total = mass + added_mass
    steps = int(round(t_end / dt))
    first = steps - int(round(t_window / dt))
    work = np.zeros((6, 6))
    s, k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4], work[5]
    for p in range(n):
        s[:] = 0.0
        s[4] = 2.0
        x_lo, x_hi, y_hi = math.inf, -math.inf, 0.0
        crossings, t_first, t_last = 0, 0.0, 0.0
        args = (epsilon[p], coupling[p], cl0, omega_f, stall_damping, cd0, total,
                k_x[p], k_y[p], c_x[p], c_y[p], in_line)  # fmt: skip
        for i in range(steps):
            y_old = s[1]
            _rhs(s, k1, *args)
            tmp[:] = s + 0.5 * dt * k1
            _rhs(tmp, k2, *args)
            tmp[:] = s + 0.5 * dt * k2
            _rhs(tmp, k3, *args)
            tmp[:] = s + dt * k3
            _rhs(tmp, k4, *args)
            s += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if not math.isfinite(s[4]):
                break
            if i >= first:
                y_hi = max(y_hi, abs(s[1]))
                x_lo, x_hi = min(x_lo, s[0]), max(x_hi, s[0])
                if y_old < 0.0 <= s[1]:
                    t_cross = (i + y_old / (y_old - s[1])) * dt  # linear in the step
                    if crossings == 0:
                        t_first = t_cross
                    t_last = t_cross
                    crossings += 1
        if not math.isfinite(s[4]):  # diverged: no response to report
            y_max[p], x_amp[p], f_y[p] = math.nan, math.nan, math.nan
            continue
        y_max[p] = y_hi
        x_amp[p] = 0.5 * (x_hi - x_lo)
        f_y[p] = (crossings - 1) / (t_last - t_first) if crossings > 1 else 0.0
    return y_max, x_amp, f_y
