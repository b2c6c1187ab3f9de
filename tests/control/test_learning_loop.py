"""The learning loops' damping (vivsim.control.learning_loop): the linearised eigenvalues
against their closed form and against the integrated controller's ringing, and the
figures its docstring and docs/models/controllers.md quote."""

import math

import numpy as np
import pytest
from plant import PAPER_PLANT, make, simulate

from vivsim.common.reference import load_reference
from vivsim.control.learning_loop import (
    activation_energy,
    damping_warnings,
    loop_damping,
    smallest_k_se,
)

pytestmark = pytest.mark.verification

MINIMUM = load_reference()["physics_checks"]["min_damping_ratio"]


@pytest.mark.parametrize("k, mu2", [(1.5, 8.45), (0.7, 3.0), (3.0, 1.0)])
def test_equal_gains_factor_into_the_closed_form(k, mu2):
    """With k_SE = k_C = k the polynomial is (p + k)(p^2 + k p + Gamma |mu|^2 (1 + k_D)); a
    loop with real poles only (overdamped) has 1."""
    gains = {"k_C": k, "k_SE": k, "Gamma": 1.5, "k_D": 6.0}
    d = loop_damping(gains, mu2, composite=True)
    assert d.damping_ratio == pytest.approx(k / (2 * math.sqrt(1.5 * mu2 * 7.0)), rel=1e-9)
    simple = loop_damping(gains, mu2, composite=False)
    assert simple.damping_ratio == pytest.approx(min(1.0, k / (2 * math.sqrt(1.5 * mu2))),
                                                 rel=1e-9)


class Step:
    """Delta = 0.3 m/s^2 from t0 on: a disturbance that starts the loop ringing."""

    start = 0.0

    def __init__(self, t0: float):
        self.t0 = t0

    def delta(self, t, y, u):
        return 0.3 if t >= self.t0 else 0.0


def _ringing(controller) -> tuple[float, float]:
    """(angular frequency, decay rate) of s_D after the step, from the integrated loop."""
    r = simulate(controller, t_end=60.0, dt=0.01, y0=0.0, uncertainty=Step(20.0))
    est = r.z[:, controller.layout["estimator"]]
    s_d = (est[:, 1] - r.vy) + controller.gains["lambda_D"] * (est[:, 0] - r.y)
    keep = r.t >= 20.0
    t, x = r.t[keep], s_d[keep]
    spectrum = np.abs(np.fft.rfft(x - x.mean(), 8 * x.size))
    omega = 2 * np.pi * np.fft.rfftfreq(8 * x.size, 0.01)[np.argmax(spectrum[1:]) + 1]
    peaks = [i for i in range(1, x.size - 1) if abs(x[i]) > abs(x[i - 1]) and abs(x[i]) >= abs(x[i + 1])]
    early = t[peaks] < 40.0
    sigma = -np.polyfit(t[peaks][early], np.log(np.abs(x[peaks][early])), 1)[0]
    return float(omega), float(sigma)


@pytest.mark.parametrize("variant, zeta", [("paper", 0.0156), ("robust", 0.0796)])
def test_the_linearisation_predicts_the_integrated_loop(variant, zeta):
    """The composite controller on the paper's plant rings after a step in Delta at the
    predicted frequency and decays at the predicted rate: |mu|^2 at rest, constant
    activations. The paper variant's figure is the 'about 0.02' of the paper's gains."""
    c = make("nn-composite", variant=variant)
    d = loop_damping(c.gains, activation_energy(c.network), composite=True)
    assert d.damping_ratio == pytest.approx(zeta, abs=5e-4)
    omega, sigma = _ringing(c)
    assert omega == pytest.approx(d.frequency * math.sqrt(1 - d.damping_ratio**2), rel=0.03)
    assert sigma == pytest.approx(d.damping_ratio * d.frequency, rel=0.15)


def test_paper_gains_warn_and_name_the_remedy():
    c = make("nn-composite", variant="paper")
    assert c.gains["k_SE"] == 0.01
    (line,) = damping_warnings(c, MINIMUM)
    assert "damping ratio 0.016 < 0.1" in line and "raise controller.gains.k_SE to" in line
    k_se = smallest_k_se(c.gains, activation_energy(c.network), MINIMUM)
    fixed = make("nn-composite", variant="paper", gains={"k_SE": k_se})
    assert damping_warnings(fixed, MINIMUM) == []


def test_default_gains():
    """The robust default (k_SE = k_C) is damped 0.080 for composite learning, below the
    0.1 threshold: it warns too (docs/models/controllers.md); simple learning's loop, 0.21,
    does not; k_SE = 2 1/s, the remedy the warning names, brings composite learning above."""
    composite = make("nn-composite")
    assert composite.gains["k_SE"] == composite.gains["k_C"] == 1.5
    mu2 = activation_energy(composite.network)
    assert mu2 == pytest.approx(8.45, abs=0.01)
    assert loop_damping(composite.gains, mu2, True).damping_ratio == pytest.approx(0.0796, abs=5e-4)
    assert "raise controller.gains.k_SE to 2 1/s" in damping_warnings(composite, MINIMUM)[0]
    assert damping_warnings(make("nn-composite", gains={"k_SE": 2.0}), MINIMUM) == []
    simple = make("nn-simple")
    assert loop_damping(simple.gains, activation_energy(simple.network), False).damping_ratio == (
        pytest.approx(0.21, abs=0.005))
    assert damping_warnings(simple, MINIMUM) == []
    assert PAPER_PLANT.mass == 1.571
