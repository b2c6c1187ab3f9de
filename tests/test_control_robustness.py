"""Actuator saturation, sensor noise and checkpoint/restore on the synthetic plant.

Plant: paper structure, lift 0.8 sin(w_n t), the paper's uncertainty on from t = 0, controller
from t = 0 at y = 0.6 D (taken as the free-vibration amplitude: the synthetic plant has no
fluid nonlinearity to saturate the amplitude). Suppression = 1 - max|y|(t >= 20 s) / 0.6.
Measured (seed 1): without limits smc 95.2 %, nn-simple 95.9 %, nn-composite 99.5 %;
max_force = 2 N/m (the unsaturated command peaks at 15.5 N/m at switch-on and at 1.96 N/m
after 20 s): 95.2 / 95.8 / 99.5 %; max_force = 1.8 N/m: 92.8 / 94.2 / 97.8 %; sensor noise
std 0.02 (D and m/s): 95.0 / 94.9 / 99.0 %.
"""

import numpy as np
import pytest
from control_plant import OMEGA_N, PAPER_PLANT, simulate, suppression

from vivsim.control import make_controller
from vivsim.control.uncertainty import Uncertainty

UNC = Uncertainty(start=0.0)
KINDS = ("smc", "nn-simple", "nn-composite")


def _lift(t):
    return 0.8 * np.sin(OMEGA_N * t)


def _delta(t, y, vy, u, u_prev, lift_held):
    return UNC.delta(t, y, u)


def _run(kind, **kw):
    c = make_controller(kind, plant=PAPER_PLANT, start=0.0, gains={}, **kw)
    return simulate(c, t_end=40.0, y0=0.6, lift=_lift, delta=_delta)


def _supp(r):
    return suppression(0.6, r.y[r.t >= 20.0])


@pytest.mark.parametrize("kind", KINDS)
def test_saturated_actuator_still_suppresses(kind):
    r = _run(kind, max_force=2.0)
    assert np.abs(r.u).max() == pytest.approx(2.0)  # the limit really acts, and holds
    assert _supp(r) > (98.0 if kind == "nn-composite" else 90.0)


@pytest.mark.parametrize("kind", KINDS)
def test_noisy_sensor_still_suppresses(kind):
    r = _run(kind, sensor_noise=0.02)
    assert _supp(r) > (98.0 if kind == "nn-composite" else 90.0)


def test_tight_saturation_degrades_but_is_bounded():
    """Below the holding force (~2 N/m) suppression drops, gracefully, not to divergence."""
    full, tight = _run("nn-composite", max_force=2.0), _run("nn-composite", max_force=1.8)
    assert _supp(tight) < _supp(full)
    assert _supp(tight) > 90.0


def test_noise_changes_the_run_and_is_reproducible():
    a, b = _run("smc", sensor_noise=0.02, seed=4), _run("smc", sensor_noise=0.02, seed=4)
    c = _run("smc", sensor_noise=0.02, seed=5)
    np.testing.assert_array_equal(a.y, b.y)
    assert not np.array_equal(a.y, c.y)


@pytest.mark.parametrize("kind", KINDS)
def test_checkpoint_resumes_bit_for_bit(kind):
    """10 steps straight equal 5 steps + state()/restore() into a fresh controller + 5."""
    kw = dict(plant=PAPER_PLANT, start=0.0, gains={}, sensor_noise=0.05, max_force=3.0, seed=2)
    sim = dict(t_end=1.0, dt=0.05, y0=0.6, lift=_lift, delta=_delta)
    straight = simulate(make_controller(kind, **kw), steps=10, **sim)
    first_ctrl = make_controller(kind, **kw)
    first = simulate(first_ctrl, steps=5, **sim)
    saved = {k: v.copy() for k, v in first_ctrl.state().items()}
    fresh = make_controller(kind, **kw)
    fresh.restore(saved)
    second = simulate(fresh, steps=5, state=first.final, **sim)
    for name in ("t", "y", "vy", "u", "delta_hat"):
        np.testing.assert_array_equal(getattr(straight, name)[6:], getattr(second, name)[1:])
    np.testing.assert_array_equal(straight.y[5], second.y[0])
    np.testing.assert_array_equal(straight.z[5:], second.z)
    assert not np.array_equal(straight.y[6:], first.y[:5])  # it moved
    assert all(isinstance(v, np.ndarray) for v in saved.values())
