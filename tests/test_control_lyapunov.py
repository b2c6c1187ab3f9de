"""The Lyapunov functions of the paper's proofs decrease when Delta = W^T mu exactly.

The synthetic Delta is W^T mu(X) for a known W, with X = [y, y', u_prev, f_L held], the very
inputs the network sees, and the plant feels the held lift sample too, so the approximation
error epsilon is zero and, along the exact solution,
    simple:    V = (s^2 + W~^T W~ / Gamma)/2,               V' = -k_C s^2
    composite: V = (s^2 + k_D s_D^2 + W~^T W~ / Gamma)/2,   V' = -k_C s^2 - k_D k_SE s_D^2.
Measured (dt = 0.01 s, 40 s): V falls from 27.9 to 3.7 (simple) / 4.3 (composite), every step
decreases it (largest step change -6e-10 / -2e-8), and V(t) - V(0) matches -int(dissipation)
to 2.4e-3 (trapezoid quadrature error, accumulated over 4000 steps).
"""

import numpy as np
import pytest
from control_plant import OMEGA_N, PAPER_PLANT, simulate

from vivsim.control import make_controller, sliding_surface


def _run(kind: str, dt: float):
    c = make_controller(kind, plant=PAPER_PLANT, start=0.0, gains={}, seed=3)
    net, n = c.network, c.network.neurons
    w_true = np.random.default_rng(7).normal(0.0, 1.0, n)

    def delta(t, y, vy, u, u_prev, lift_held):
        return float(w_true @ net.activations(y, vy, u_prev, lift_held))

    r = simulate(
        c,
        t_end=40.0,
        dt=dt,
        y0=0.6,
        hold_lift=True,
        delta=delta,
        lift=lambda t: 0.8 * np.sin(OMEGA_N * t),
    )
    g = c.gains
    s = sliding_surface(r.y, r.vy, g["lambda"])
    w_err = r.z[:, :n] - w_true
    V = 0.5 * (s**2 + np.sum(w_err**2, axis=1) / g["Gamma"])
    dissipation = g["k_C"] * s**2
    if kind == "nn-composite":
        s_d = (r.z[:, -1] - r.vy) + g["lambda_D"] * (r.z[:, -2] - r.y)
        V += 0.5 * g["k_D"] * s_d**2
        dissipation += g["k_D"] * g["k_SE"] * s_d**2
    return r, V, dissipation


@pytest.mark.parametrize("kind", ["nn-simple", "nn-composite"])
def test_lyapunov_function_is_non_increasing(kind):
    dt = 0.01
    r, V, diss = _run(kind, dt)
    dV = np.diff(V)
    assert dV.max() <= 1e-8 * V[0], dV.max()  # tolerance: RK4 error per step
    assert V[-1] < 0.25 * V[0]  # and it really falls: the test can fail
    # V(t) - V(0) = -int_0^t dissipation, the identity of the proof (trapezoid in time)
    lost = np.cumsum(0.5 * dt * (diss[1:] + diss[:-1]))
    assert np.max(np.abs((V[1:] - V[0]) + lost)) < 1e-3 * V[0]


def test_lyapunov_identity_error_is_integration_error():
    """Halving dt shrinks the per-step mismatch with -dissipation*dt ~8x (trapezoid, O(dt^3))."""
    err = []
    for dt in (0.02, 0.01):
        r, V, diss = _run("nn-simple", dt)
        err.append(np.max(np.abs(np.diff(V) + 0.5 * dt * (diss[1:] + diss[:-1]))))
    assert 5.0 < err[0] / err[1] < 12.0, err
