"""The Lyapunov functions of the paper's proofs decrease when Delta = W^T mu exactly.

The synthetic Delta is W^T mu(X) for a known W, at the very inputs X the network sees at
each stage (recorded by a subclass), and the controller senses the lift the body feels, so
the approximation error is zero and, along the exact solution,
    simple:    V = (s^2 + W~^T W~ / Gamma)/2,               V' = -k_C s^2
    composite: V = (s^2 + k_D s_D^2 + W~^T W~ / Gamma)/2,   V' = -k_C s^2 - k_D k_SE s_D^2.
Both variants are checked: the paper's, and the robust one without its e-modification
(leakage 0; the soft switch-on only moves the reference inside s).
"""

import numpy as np
import pytest
from plant import OMEGA_N, PAPER_PLANT, simulate

from vivsim.control.nn import NNCompositeController, NNSimpleController
from vivsim.control.smc import sliding_surface
from vivsim.control.variants import resolve_variant

pytestmark = pytest.mark.verification


def _recording(cls):
    class Recording(cls):
        def _estimate(self, y, vy, lift, z):
            delta_hat, mu = super()._estimate(y, vy, lift, z)
            self.last_mu = mu
            return delta_hat, mu

    return Recording


class NetworkDelta:
    """Delta = W_true^T mu at the controller's current stage inputs."""

    start = 0.0

    def __init__(self, controller, w_true):
        self.controller, self.w_true = controller, w_true

    def delta(self, t, y, u):
        mu = getattr(self.controller, "last_mu", None)  # None before the first evaluation
        return 0.0 if mu is None else float(self.w_true @ mu)


def _run(kind: str, dt: float, variant: str):
    cls = {"nn-simple": NNSimpleController, "nn-composite": NNCompositeController}[kind]
    v = resolve_variant(variant, leakage=0.0)
    c = _recording(cls)(PAPER_PLANT, start=0.0, gains={"k_SE": 0.01}, seed=3, variant=v)
    n = c.network.neurons
    w_true = np.random.default_rng(7).normal(0.0, 1.0, n)
    r = simulate(c, t_end=40.0, dt=dt, y0=0.6, uncertainty=NetworkDelta(c, w_true),
                 lift=lambda t: 0.8 * np.sin(OMEGA_N * t))  # fmt: skip
    g = c.gains
    ref = np.array([c.reference(t, z) for t, z in zip(r.t, r.z)])
    s = sliding_surface(r.y - ref[:, 0], r.vy - ref[:, 1], g["lambda"])
    w_err = r.z[:, c.layout["w"]] - w_true
    V = 0.5 * (s**2 + np.sum(w_err**2, axis=1) / g["Gamma"])
    dissipation = g["k_C"] * s**2
    if kind == "nn-composite":
        est = r.z[:, c.layout["estimator"]]
        s_d = (est[:, 1] - r.vy) + g["lambda_D"] * (est[:, 0] - r.y)
        V += 0.5 * g["k_D"] * s_d**2
        dissipation += g["k_D"] * g["k_SE"] * s_d**2
    return r, V, dissipation


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["paper", "robust"])
@pytest.mark.parametrize("kind", ["nn-simple", "nn-composite"])
def test_lyapunov_function_is_non_increasing(kind, variant):
    dt = 0.01
    r, V, diss = _run(kind, dt, variant)
    dV = np.diff(V)
    assert dV.max() <= 1e-8 * V[0], dV.max()  # tolerance: RK4 error per step
    # and it really falls (the test can fail); with the soft switch-on s(0) = 0, so V(0) is
    # the weight error alone, which falls only as fast as the excitation allows
    assert V[-1] < (0.5 if variant == "paper" else 0.95) * V[0], (V[0], V[-1])
    # V(t) - V(0) = -int_0^t dissipation, the identity of the proof (trapezoid in time)
    lost = np.cumsum(0.5 * dt * (diss[1:] + diss[:-1]))
    assert np.max(np.abs((V[1:] - V[0]) + lost)) < 1e-3 * V[0]

@pytest.mark.slow

def test_lyapunov_identity_error_is_integration_error():
    """Halving dt shrinks the per-step mismatch with -dissipation*dt ~8x (trapezoid, O(dt^3))."""
    err = []
    for dt in (0.02, 0.01):
        r, V, diss = _run("nn-simple", dt, "paper")
        err.append(np.max(np.abs(np.diff(V) + 0.5 * dt * (diss[1:] + diss[:-1]))))
    assert 5.0 < err[0] / err[1] < 12.0, err
