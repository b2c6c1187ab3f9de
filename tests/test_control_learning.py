"""Learning of the uncertainty: Delta_hat -> Delta, composite faster than simple (paper's claim).

Plant: paper structure (m = 1.571 kg, K = 2.48 N/m), lift 0.8 sin(w_n t), the paper's uncertainty
(table 'Values of Applied Uncertainties') on from t = 0 and the controller from t = 0 at the
free-vibration amplitude y = 0.6 D. Measured (seed 1, dt = 0.01 s): convergence time (trailing
4-s RMS error of Delta_hat below 25 % of the RMS of Delta for good) composite 8.6 s, simple
never within 60 s; RMS error over 40-60 s composite ~0.05, simple ~0.31 m/s^2 (RMS Delta ~0.45).
"""

import numpy as np
import pytest
from control_plant import OMEGA_N, PAPER_PLANT, simulate

from vivsim.control import make_controller
from vivsim.control.uncertainty import Uncertainty

UNC = Uncertainty(start=0.0)
WINDOW = 4.0  # one period of the disturbance Delta3


def _lift(t):
    return 0.8 * np.sin(OMEGA_N * t)


def _delta(t, y, vy, u, u_prev, lift_held):
    return UNC.delta(t, y, u)


def convergence_time(run, fraction: float) -> float:
    """Earliest t after which the trailing-window RMS of Delta_hat - Delta stays below
    `fraction` times the trailing-window RMS of Delta; inf if it never does."""
    n = int(round(WINDOW / (run.t[1] - run.t[0])))
    ce = np.cumsum(np.r_[0.0, (run.delta_hat - run.delta) ** 2])
    cd = np.cumsum(np.r_[0.0, run.delta**2])
    ok = np.sqrt(ce[n:] - ce[:-n]) < fraction * np.sqrt(cd[n:] - cd[:-n])
    if ok[-1] == 0:
        return np.inf
    bad = np.nonzero(~ok)[0]
    return float(run.t[n + (bad[-1] + 1 if bad.size else 0)])


@pytest.fixture(scope="module")
def runs():
    out = {}
    for kind in ("nn-simple", "nn-composite"):
        c = make_controller(kind, plant=PAPER_PLANT, start=0.0, gains={}, seed=1)
        out[kind] = simulate(c, t_end=60.0, y0=0.6, lift=_lift, delta=_delta)
    return out


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def test_composite_estimate_converges_to_delta(runs):
    r = runs["nn-composite"]
    late = r.t >= 40.0
    err, ref = _rms(r.delta_hat[late] - r.delta[late]), _rms(r.delta[late])
    assert ref > 0.4  # the uncertainty is really there
    assert err < 0.15 * ref, (err, ref)
    assert convergence_time(r, 0.25) < 12.0


def test_composite_learns_faster_and_better_than_simple(runs):
    simple, comp = runs["nn-simple"], runs["nn-composite"]
    late = comp.t >= 40.0
    err_s = _rms(simple.delta_hat[late] - simple.delta[late])
    err_c = _rms(comp.delta_hat[late] - comp.delta[late])
    assert err_s > 3.0 * err_c, (err_s, err_c)
    t_s, t_c = convergence_time(simple, 0.5), convergence_time(comp, 0.5)
    assert t_s > 3.0 * t_c, (t_s, t_c)
    # the better estimate shows in the suppression: y_max from 20 s after switch-on
    ymax = {k: np.abs(r.y[r.t >= 20.0]).max() for k, r in runs.items()}
    assert ymax["nn-composite"] < 0.2 * ymax["nn-simple"], ymax


def test_simple_learning_estimate_beats_no_estimate(runs):
    """Simple learning is slow with the paper's Gamma = 1.5 (the paper too reports a steady
    error), but its estimate is still better than smc's Delta_hat = 0, whose error is Delta."""
    r = runs["nn-simple"]
    late = r.t >= 40.0
    err, ref = _rms(r.delta_hat[late] - r.delta[late]), _rms(r.delta[late])
    assert err < 0.8 * ref, (err, ref)


def test_one_step_delayed_u_does_not_chatter(runs):
    """u_prev as network input closes a discrete loop u -> Delta_hat -> u; with the default
    input scales its gain is small, so Delta_hat moves smoothly from step to step."""
    for r in runs.values():
        late = r.t >= 20.0
        assert np.abs(np.diff(r.delta_hat[late])).max() < 0.05
