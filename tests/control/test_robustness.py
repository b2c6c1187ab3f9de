"""Actuator saturation, sensor noise and checkpoint/restore on the synthetic plant.

Plant: paper structure, lift 0.8 sin(w_n t) with the potential added mass, the paper's
uncertainty on from t = 0, controller from t = 0 at y = 0.6 D (taken as the free-vibration
amplitude: the synthetic plant has no fluid nonlinearity to saturate the amplitude), the
robust variant unless named. Suppression = 1 - max|y|(t >= 20 s) / 0.6.
"""

import numpy as np
import pytest
from plant import OMEGA_N, PAPER_PLANT, make, simulate, suppression

from vivsim.common.units import DISPLACED_MASS
from vivsim.control.uncertainty import Uncertainty
from vivsim.control.variants import resolve_variant

UNC = Uncertainty(start=0.0)
KINDS = ("smc", "nn-simple", "nn-composite")


def _lift(t):
    return 0.8 * np.sin(OMEGA_N * t)


def _run(kind, t_end=40.0, uncertainty=UNC, **kw):
    c = make(kind, **kw)
    return simulate(c, t_end=t_end, y0=0.6, lift=_lift, uncertainty=uncertainty,
                    added_mass=DISPLACED_MASS)  # fmt: skip


def _supp(r, after=20.0):
    return suppression(0.6, r.y[r.t >= after])


def test_saturated_actuator_still_suppresses():
    """|u| <= 1.8 N/m, below the unsaturated peak (2.0-2.2 N/m: lift 0.8 plus m Delta)."""
    runs = {kind: _run(kind, max_force=1.8) for kind in KINDS}
    for r in runs.values():
        assert np.abs(r.u).max() == pytest.approx(1.8)  # the limit really acts, and holds
        assert _supp(r) > 90.0
    assert _supp(runs["nn-composite"]) > _supp(runs["smc"]) + 2.0


def test_saturation_at_the_peak_lift_does_not_wind_up_the_network():
    """Nominal plant, |u| <= 0.9 N/m, 1.1x the peak lift: the paper's step switch-on
    saturates the actuator for seconds and its weights wind up (the network then fights
    the saturated loop: a residual of ~0.08 D); the robust variant's soft switch-on and
    augmented error keep composite learning above 99.9 %, and without the augmented error
    the residual is several times larger."""
    kw = dict(uncertainty=None, max_force=0.9, t_end=60.0)
    robust = _run("nn-composite", **kw)
    paper = _run("nn-composite", variant="paper", **kw)
    no_aw = _run("nn-composite", variant=resolve_variant("robust", anti_windup=False), **kw)
    for r in (robust, paper, no_aw):
        assert np.abs(r.u).max() == pytest.approx(0.9)
    assert _supp(robust, after=30.0) > 99.9
    assert _supp(paper, after=30.0) < 95.0
    y_on, y_off = (np.abs(r.y[r.t >= 30.0]).max() for r in (robust, no_aw))
    assert y_on < 0.5 * y_off, (y_on, y_off)


@pytest.mark.parametrize("kind", KINDS)
def test_noisy_sensor_still_suppresses(kind):
    r = _run(kind, sensor_noise=0.02)
    assert _supp(r) > (98.0 if kind == "nn-composite" else 90.0)


def test_tight_saturation_degrades_but_is_bounded():
    """Below the peak holding force (~2 N/m) suppression drops, gracefully, not to
    divergence (1.6 N/m gave 87.8 % against 99.4 % unsaturated)."""
    full, tight = _run("nn-composite"), _run("nn-composite", max_force=1.6)
    assert _supp(tight) < _supp(full) - 5.0
    assert _supp(tight) > 80.0


def test_noise_changes_the_run_and_is_reproducible():
    a, b = _run("smc", sensor_noise=0.02, seed=4), _run("smc", sensor_noise=0.02, seed=4)
    c = _run("smc", sensor_noise=0.02, seed=5)
    np.testing.assert_array_equal(a.y, b.y)
    assert not np.array_equal(a.y, c.y)


@pytest.mark.parametrize("variant", ["paper", "robust"])
@pytest.mark.parametrize("kind", KINDS)
def test_checkpoint_resumes_bit_for_bit(kind, variant):
    """10 steps straight equal 5 steps + state()/restore() into a fresh controller + 5."""
    kw = dict(plant=PAPER_PLANT, start=0.0, gains={}, sensor_noise=0.05, max_force=3.0, seed=2,
              variant=variant)  # fmt: skip
    sim = dict(t_end=1.0, dt=0.05, y0=0.6, lift=_lift, uncertainty=UNC, added_mass=0.5)
    straight = simulate(make(kind, **kw), steps=10, **sim)
    first_ctrl = make(kind, **kw)
    first = simulate(first_ctrl, steps=5, **sim)
    saved = {k: v.copy() for k, v in first_ctrl.state().items()}
    fresh = make(kind, **kw)
    fresh.restore(saved)
    second = simulate(fresh, steps=5, state=first.final, **sim)
    for name in ("t", "y", "vy", "u", "delta_hat"):
        np.testing.assert_array_equal(getattr(straight, name)[5:], getattr(second, name))
    np.testing.assert_array_equal(straight.z[5:], second.z)
    assert not np.array_equal(straight.y[6:], first.y[:5])  # it moved
    assert all(isinstance(v, np.ndarray) for v in saved.values())
