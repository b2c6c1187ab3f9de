"""Learning of the uncertainty on the synthetic plant (vivsim's SpringMountedCylinder, prescribed lift).

Plant: paper structure (m = 1.571 kg, K = 2.48 N/m), lift G = 0.8 sin(w_n t) with the
potential added mass m_a = rho pi D^2 / 4 (so the sensed lift goes through the loop that the
structure resolves), the controller from t = 0 at y = 0.6 D, robust variant unless named.
Measured today (seed 1, dt = 0.01 s, window 40-60 s), RMS of Delta_hat - Delta and max |y|:
- paper uncertainty: smc 0.450 / 2.9e-2, simple 0.252 / 1.7e-2, composite 0.083 / 3.7e-3;
- state-dependent uncertainty only (Delta1 = -0.3 K y, Delta2 = -0.4 b u, no Delta3):
  smc 0.235 / 1.4e-2, simple 0.104 / 6.6e-3, composite 0.034 / 1.2e-3; a bias-only network
  (one neuron of width 1e3) with the same Gamma 0.064 / 3.8e-3.
"""

import numpy as np
import pytest
from plant import OMEGA_N, make, simulate

from vivsim.common.units import DISPLACED_MASS
from vivsim.control.uncertainty import Uncertainty

#: its module fixture is built once: every test of the module runs on one worker
pytestmark = pytest.mark.xdist_group("test_learning")

PAPER_UNC = Uncertainty(start=0.0)
STATE_UNC = Uncertainty(start=0.0, stiffness_fraction=-0.3, actuator_fraction=-0.4, amplitude=0.0)
WINDOW = 4.0  # one period of the paper's disturbance Delta3


def _lift(t):
    return 0.8 * np.sin(OMEGA_N * t)


def _run(kind, uncertainty, **kw):
    c = make(kind, **kw)
    return simulate(c, t_end=60.0, y0=0.6, lift=_lift, uncertainty=uncertainty,
                    added_mass=DISPLACED_MASS)  # fmt: skip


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
    return {(kind, name): _run(kind, unc) for kind in ("smc", "nn-simple", "nn-composite")
            for name, unc in (("paper", PAPER_UNC), ("state", STATE_UNC))}  # fmt: skip


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def _late(r, key):
    late = r.t >= 40.0
    return getattr(r, key)[late]


def _error(r):
    return _rms(_late(r, "delta_hat") - _late(r, "delta"))


def test_composite_estimate_converges_to_delta(runs):
    r = runs["nn-composite", "paper"]
    ref = _rms(_late(r, "delta"))
    assert ref > 0.4  # the uncertainty is really there
    assert _error(r) < 0.25 * ref, (_error(r), ref)
    assert convergence_time(r, 0.5) < 15.0


def test_composite_learns_better_than_simple(runs):
    """The paper's claim: composite learning estimates Delta more closely than simple."""
    simple, comp = runs["nn-simple", "paper"], runs["nn-composite", "paper"]
    assert _error(simple) > 2.0 * _error(comp), (_error(simple), _error(comp))
    ymax = {k: np.abs(_late(runs[k, "paper"], "y")).max() for k in ("nn-simple", "nn-composite")}
    assert ymax["nn-composite"] < 0.5 * ymax["nn-simple"], ymax


def test_state_dependent_uncertainty_is_learned_well_below_smc(runs):
    """Delta1 and Delta2 only (no Delta3): a function of y and u that SMC leaves whole. A
    network that were only a bias would still track it, but slowly: a bias-only network
    with the same Gamma is checked to do worse than the RBF network."""
    smc, comp = runs["smc", "state"], runs["nn-composite", "state"]
    assert _rms(_late(smc, "delta")) > 0.2  # it is there, and SMC's estimate is 0
    assert _error(comp) < 0.25 * _error(smc), (_error(comp), _error(smc))
    y_smc, y_comp = (np.abs(_late(r, "y")).max() for r in (smc, comp))
    assert y_comp < 0.25 * y_smc, (y_comp, y_smc)
    bias = _run("nn-composite", STATE_UNC, neurons=1,
                input_scales={"sigma_min": 1e3, "sigma_max": 1e3})  # fmt: skip
    assert _error(comp) < 0.7 * _error(bias), (_error(comp), _error(bias))


def test_simple_learning_estimate_beats_no_estimate(runs):
    """Simple learning is slower (the paper too reports a steady error), but its estimate is
    better than smc's Delta_hat = 0, whose error is Delta itself."""
    for name in ("paper", "state"):
        r = runs["nn-simple", name]
        assert _error(r) < 0.7 * _rms(_late(r, "delta")), name


def test_estimate_is_smooth(runs):
    """No chatter: Delta_hat moves smoothly from step to step (the network's u input is the
    filtered nominal command, so the applied command never feeds back into it)."""
    for kind in ("nn-simple", "nn-composite"):
        for name in ("paper", "state"):
            assert np.abs(np.diff(_late(runs[kind, name], "delta_hat"))).max() < 0.05
