"""The controlled residual converges as dt -> 0 (time-consistent sensing, vivsim.control.base).

Synthetic plant (vivsim's SpringMountedCylinder): paper structure, lift 0.8 sin(w_n t) with the
potential added mass (the sensed lift goes through the loop that the structure resolves),
the paper's uncertainty, controller from t = 0 at y = 0.6 D, 30 s. Error: max |y(t) -
y_ref(t)| on a common 0.04 s grid against dt = 0.0025 s. Measured today, robust variant,
dt = 0.02 / 0.01 / 0.005 s: nn-composite 1.4e-6 / 3.9e-7 / 7.8e-8 (orders 1.9, 2.3: second
order, set by the force history's linear interpolation); the paper variant, whose network
sees u and f_L one step late, 1.6e-2 / 1.2e-2 / 1.0e-2 (order < 0.5: the residual is the
lag's, not the controller's).
"""

import numpy as np
import pytest
from plant import OMEGA_N, make, simulate

from vivsim.common.units import DISPLACED_MASS
from vivsim.control.uncertainty import Uncertainty

pytestmark = pytest.mark.verification

DTS = (0.02, 0.01, 0.005)
REFERENCE_DT = 0.0025
GRID = 0.04


def _y(kind, variant, dt):
    c = make(kind, variant=variant)
    r = simulate(c, t_end=30.0, dt=dt, y0=0.6, lift=lambda t: 0.8 * np.sin(OMEGA_N * t),
                 uncertainty=Uncertainty(start=0.0), added_mass=DISPLACED_MASS)  # fmt: skip
    return r.y[:: int(round(GRID / dt))]


def _errors(kind, variant):
    ref = _y(kind, variant, REFERENCE_DT)
    return np.array([np.max(np.abs(_y(kind, variant, dt) - ref)) for dt in DTS])


@pytest.mark.parametrize("kind", ["smc", "nn-simple", "nn-composite"])
def test_robust_residual_converges_at_second_order(kind):
    err = _errors(kind, "robust")
    orders = np.log2(err[:-1] / err[1:])
    assert np.all(orders > 1.8), (err, orders)
    assert err[-1] < 1e-6 * 0.6  # and it is small against the free amplitude


def test_paper_variant_residual_is_set_by_the_one_step_delay():
    """The paper variant's network sees u and f_L of the step's start: its closed loop
    differs from the continuous one by far more than the robust variant's and does not
    converge at the scheme's order (documents why the robust variant is the default)."""
    paper, robust = _errors("nn-composite", "paper"), _errors("nn-composite", "robust")
    assert np.all(paper > 1e3 * robust), (paper, robust)
    assert np.log2(paper[0] / paper[-1]) / 2 < 1.0  # worse than first order over 4x in dt
