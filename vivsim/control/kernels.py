"""The built-in controllers' laws and the uncertainty, compiled (vivsim.body.rk4 calls them
inside the body's RK4, so a controlled step makes no Python call per stage).

Each law is the arithmetic of its Python class (vivsim.control.smc, .nn, .classical,
.external) operation for operation, in the same order, so a compiled run gives the Python
one's bits (tests/control/test_kernels.py). A controller hands its constants over once
(`kernel()`: a code, float and int parameters, the network's arrays) and, per fluid step,
what `begin_step` latched (`latched()`: sensor noise, the sampled lift and command, the
held command).

Codes: NONE (no controller acts: u = 0), SLIDING (smc, nn-simple, nn-composite), PID, LQR,
HELD (external, policy: a command held over the step).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NONE, SLIDING, PID, LQR, HELD = 0, 1, 2, 3, 4
#: latched(): indices of the sensor noise on y and y', the sampled lift and command
#: (the paper variant's network inputs) and the held command
NOISE_Y, NOISE_V, LIFT, U_IN, COMMAND = 0, 1, 2, 3, 4
#: the sliding family's float parameters, in order
SLIDING_FLOATS = ("lambda", "k_C", "Gamma", "lambda_D", "k_SE", "k_D", "mass", "stiffness",
                  "damping", "b", "start", "reference_rate", "max_force", "leakage",
                  "input_filter")  # fmt: skip
#: and its integer ones: saturation on, then the offsets of z's parts (-1: absent)
SLIDING_INTS = ("limited", "w", "neurons", "estimator", "filter", "chi", "reference",
                "n_states")  # fmt: skip
def has_kernel(controller) -> bool:
    """Whether the controller's own class (not a subclass of it) sets `compiled_law`: its
    law is the kernel's exactly (a subclass may change it, and then runs in Python)."""
    return bool(type(controller).__dict__.get("compiled_law", False))


EMPTY = np.zeros(0)
NO_CENTRES = np.zeros((0, 4))
#: the kernel and latched values of no controller, and no uncertainty
NO_CONTROLLER = (NONE, EMPTY, np.zeros(1, dtype=np.int64), NO_CENTRES, EMPTY, EMPTY)
NO_LATCHED = np.zeros(5)
NO_UNCERTAINTY = np.zeros(8)


@njit(cache=True)
def saturate(u, limited, limit):
    """min(max(u, -limit), limit) as Python's builtins evaluate it (NaN passes through)."""
    if not limited:
        return u
    v = -limit if -limit > u else u
    return limit if limit < v else v


@njit(cache=True)
def soft_reference(tau, y0, v0, w):
    """vivsim.control.smc.soft_reference."""
    a = v0 + w * y0
    g = math.exp(-w * tau)
    return (y0 + a * tau) * g, (v0 - w * a * tau) * g, (w * w * a * tau - w * (a + v0)) * g


@njit(cache=True)
def activations(y, vy, u, lift, centres, widths, scales):
    """vivsim.control.rbf.RBFNetwork.activations."""
    x0, x1, x2, x3 = y / scales[0], vy / scales[1], u / scales[2], lift / scales[3]
    n = widths.size
    mu = np.empty(n)
    for i in range(n):
        d0, d1 = x0 - centres[i, 0], x1 - centres[i, 1]
        d2, d3 = x2 - centres[i, 2], x3 - centres[i, 3]
        d2sum = ((d0 * d0 + d1 * d1) + d2 * d2) + d3 * d3
        mu[i] = math.exp(-d2sum / (2.0 * (widths[i] * widths[i])))
    return mu


@njit(cache=True)
def _sliding(fp, ip, centres, widths, scales, latched, t, y, vy, lift, z, rates):
    """SlidingModeController.evaluate with the network of NNSimple/NNComposite where the
    layout has weights: (u, delta_hat, du_dlift, dz)."""
    lam, k_c, gamma, lam_d, k_se, k_d = fp[0], fp[1], fp[2], fp[3], fp[4], fp[5]
    m, k, c, b, start, rate = fp[6], fp[7], fp[8], fp[9], fp[10], fp[11]
    limit, leakage, tau = fp[12], fp[13], fp[14]
    limited, w0, nw, est, flt, chi, ref, n_states = (ip[0], ip[1], ip[2], ip[3], ip[4], ip[5],
                                                     ip[6], ip[7])  # fmt: skip
    ym, vym = y + latched[NOISE_Y], vy + latched[NOISE_V]
    yd = vd = ad = 0.0
    if rate > 0:
        yd, vd, ad = soft_reference(t - start, z[ref], z[ref + 1], rate)
    e, de = ym - yd, vym - vd
    s = de + lam * e
    f = (lift - c * vym - k * ym) / m
    delta_hat = 0.0
    mu = EMPTY
    if nw > 0:
        if flt >= 0:
            u_in, lift_in = z[flt], z[flt + 1]
        else:
            u_in, lift_in = latched[U_IN], latched[LIFT]
        mu = activations(ym, vym, u_in, lift_in, centres, widths, scales)
        delta_hat = np.dot(z[w0:w0 + nw], mu)
    u_cmd = (-f - delta_hat + ad - k_c * s - lam * de) / b
    u = saturate(u_cmd, limited, limit)
    slope = -1.0 / (b * m) if u == u_cmd else 0.0
    dz = np.zeros(n_states)
    if rates and nw > 0:
        eps = s - z[chi] if chi >= 0 else s
        s_d = de_d = 0.0
        if est >= 0:
            de_d = z[est + 1] - vym
            s_d = de_d + lam_d * (z[est] - ym)
            eps = eps - k_d * s_d
        leak = leakage * abs(eps)
        for i in range(nw):
            dz[w0 + i] = gamma * (mu[i] * eps - leak * z[w0 + i])
        if flt >= 0:
            u_nominal = u_cmd + delta_hat / b
            dz[flt] = (u_nominal - z[flt]) / tau
            dz[flt + 1] = (lift - z[flt + 1]) / tau
        if chi >= 0:
            dz[chi] = -k_c * z[chi] + b * (u - u_cmd)
        if est >= 0:
            dz[est] = z[est + 1]
            dz[est + 1] = f + b * u + delta_hat - k_se * s_d - lam_d * de_d
    return u, delta_hat, slope, dz


@njit(cache=True)
def _pid(fp, ip, latched, y, vy, z, rates):
    """PIDController.evaluate: z = [I, d]."""
    kp, ki, kd, tf, tracking, limit = fp[0], fp[1], fp[2], fp[3], fp[4], fp[5]
    e, de = y + latched[NOISE_Y], vy + latched[NOISE_V]
    u_cmd = -(kp * e + ki * z[0] + kd * z[1])
    u = saturate(u_cmd, ip[0], limit)
    dz = np.zeros(2)
    if rates:
        di = e
        if u != u_cmd and ki > 0 and math.isfinite(tracking):
            di -= (u - u_cmd) / (ki * tracking)
        dz[0], dz[1] = di, (de - z[1]) / tf
    return u, 0.0, 0.0, dz


@njit(cache=True)
def _lqr(fp, ip, latched, y, vy, lift, z, rates):
    """LQRController.evaluate: fp = [K_y, K_v, max_force, cancel_lift, K_a, lag]; with
    lag > 0, z = [f_a_hat]."""
    ym, vym = y + latched[NOISE_Y], vy + latched[NOISE_V]
    u_cmd = -(fp[0] * ym + fp[1] * vym)
    lagged = fp[5] > 0.0
    if lagged:
        u_cmd -= fp[4] * z[0]
    cancel = fp[3] != 0.0
    if cancel:
        u_cmd -= lift
    u = saturate(u_cmd, ip[0], fp[2])
    slope = -1.0 if cancel and u == u_cmd else 0.0
    dz = np.zeros(1 if lagged else 0)
    if rates and lagged:
        dz[0] = (u - z[0]) / fp[5]
    return u, 0.0, slope, dz


@njit(cache=True)
def evaluate(code, fp, ip, centres, widths, scales, latched, t, y, vy, lift, z, rates):
    """(u, delta_hat, du_dlift, dz) of the controller `code` at one stage."""
    if code == SLIDING:
        return _sliding(fp, ip, centres, widths, scales, latched, t, y, vy, lift, z, rates)
    if code == PID:
        return _pid(fp, ip, latched, y, vy, z, rates)
    if code == LQR:
        return _lqr(fp, ip, latched, y, vy, lift, z, rates)
    if code == HELD:
        return saturate(latched[COMMAND], ip[0], fp[0]), 0.0, 0.0, np.zeros(0)
    return 0.0, 0.0, 0.0, np.zeros(z.size)


@njit(cache=True)
def uncertainty(unc, t, y, u):
    """Uncertainty.delta: unc = [on, start, stiffness_fraction, actuator_fraction,
    amplitude, angular_frequency, K, b]; 0 where off or before start."""
    if unc[0] == 0.0 or t < unc[1]:
        return 0.0 + 0.0 + 0.0
    d1 = unc[2] * unc[6] * y
    d2u = unc[3] * unc[7] * u
    d3 = unc[4] * math.sin(unc[5] * t)
    return d1 + d2u + d3
