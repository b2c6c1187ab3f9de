"""The predicted disturbance rejection (vivsim.control.rejection): for `smc` the linear
closed loop is exact, so its residual amplitude must match the integrated loop (the
structure's RK4 with the controller, a prescribed lift and the paper's uncertainty); the
learning laws' loop reduces to the nominal one; and `vivsim validate` warns where the
prediction falls below reference.yaml's min_suppression."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from plant import PAPER_PLANT, make, simulate

from vivsim.cli import app
from vivsim.common.reference import load_reference
from vivsim.control.rejection import closed_loop, residual
from vivsim.control.uncertainty import Uncertainty

pytestmark = pytest.mark.verification

LIFT, SHEDDING = 0.26, 2 * math.pi * 0.184  # N/m, rad/s: the fixed cylinder at Re 150


def _loop(kind, gains, actuator, stiffness=-0.2, bandwidth=0.0):
    p = PAPER_PLANT
    return closed_loop(kind, gains, p.mass, p.stiffness, p.damping, p.b, p.stiffness,
                       stiffness, actuator, bandwidth)  # fmt: skip


@pytest.mark.parametrize("actuator, omega", [(-0.5, 1.0), (0.3, 4.0)])
def test_smc_residual_matches_the_integrated_loop(actuator, omega):
    """Each input alone (a disturbance, or the lift through the actuator error), run to
    its steady state (the loop's slowest pole decays faster than 1 1/s): the amplitude
    of y over the last 25 s is |H(j w)| times the input's amplitude, to 1 % (the RK4 at
    dt = 0.01 s and the window's sampling of the peak)."""
    c = make("smc", variant="paper")
    loop = _loop("smc", c.gains, actuator)
    assert max(np.linalg.eigvals(loop.A).real) < -1.0  # e^-20 of the start-up left at 20 s
    for amp, lift in ((0.5, 0.0), (0.0, LIFT)):
        unc = Uncertainty(start=0.0, stiffness_fraction=-0.2, actuator_fraction=actuator,
                          amplitude=amp, angular_frequency=omega,
                          stiffness=PAPER_PLANT.stiffness, b=PAPER_PLANT.b)  # fmt: skip
        run = simulate(make("smc", variant="paper"), t_end=45.0, dt=0.01, y0=0.0,
                       lift=lambda t, a=lift: a * math.sin(SHEDDING * t), uncertainty=unc)
        measured = np.max(np.abs(run.y[run.t >= 20.0]))
        r = residual(loop, amp, omega, lift, SHEDDING)
        predicted = r.disturbance if amp else r.lift
        assert measured == pytest.approx(predicted, rel=0.01), (amp, lift)


def test_smc_without_actuator_error_cancels_the_lift():
    """With the actuator exact (d2 = 0) the command cancels the measured lift."""
    c = make("smc", variant="paper")
    assert _loop("smc", c.gains, 0.0).response(SHEDDING)[1] < 1e-12


def test_a_converged_network_leaves_the_nominal_loop():
    """For the learning laws the state-dependent uncertainty is learned: the loop does not
    depend on the stiffness fraction, the lift does not reach y, and the actuator error
    only scales the learning bandwidth by 1 + d2."""
    g = make("nn-composite", variant="robust").gains
    a = _loop("nn-composite", g, -0.4, stiffness=-0.2, bandwidth=10.0)
    b = _loop("nn-composite", g, 0.0, stiffness=0.0, bandwidth=6.0)
    for w in (0.3, 1.2, 5.0):
        assert a.response(w)[1] == 0.0
        assert a.response(w)[0] == pytest.approx(b.response(w)[0], rel=1e-12)
    assert a.stable


def test_simple_learning_matches_its_closed_form():
    """Nominal simple learning: s = p d / (p^2 + k_C p + G), y = s / (p + lambda)."""
    g = make("nn-simple", variant="robust").gains
    loop = _loop("nn-simple", g, 0.0, stiffness=0.0, bandwidth=12.0)
    for w in (0.25, 1.0, 8.0):
        p = 1j * w
        exact = abs(p / (p * p + g["k_C"] * p + 12.0) / (p + g["lambda"]))
        assert loop.response(w)[0] == pytest.approx(exact, rel=1e-10)


def test_validate_warns_where_the_prediction_is_below_the_threshold(runner, tmp_path):
    """Simple learning against a fast disturbance (4 rad/s, ~3 omega_n) is predicted below
    98 %; the paper's uncertain case is not."""
    target = load_reference()["physics_checks"]["min_suppression"]
    keys = {"uncertainty.disturbance.angular_frequency": "4.0",
            "uncertainty.actuator_fraction": "0.3"}  # fmt: skip
    sets = [a for k, v in keys.items() for a in ("--set", f"{k}={v}")]
    res = runner.invoke(app, ["validate", "paper-nn-simple-uncertain", "--json", *sets])
    assert res.exit_code == 0, res.output
    (line,) = [w for w in json.loads(res.stdout)["warnings"] if "predicted suppression" in w]
    predicted = float(line.split("uncertainty is ")[1].split(" %")[0])
    assert predicted < target and "4 rad/s" in line and "actuator_fraction 0.3" in line
    res = runner.invoke(app, ["validate", "paper-nn-simple-uncertain", "--json"])
    assert not [w for w in json.loads(res.stdout)["warnings"] if "predicted suppression" in w]


def test_the_input_filter_lets_the_lift_through_the_actuator_error():
    """The robust variant's filtered network inputs: with an exact actuator (d2 = 0), or a
    filter time constant going to zero, the loop is the unfiltered one; with both, the
    lift reaches y, more where the filter lags more (a higher frequency)."""
    g = make("nn-composite", variant="robust").gains
    p = PAPER_PLANT

    def loop(actuator, tau):
        return closed_loop("nn-composite", g, p.mass, p.stiffness, p.damping, p.b,
                           p.stiffness, -0.2, actuator, 10.0, tau)  # fmt: skip

    plain = loop(-0.4, 0.0)
    for w in (0.3, 1.2, 5.0):
        assert loop(0.0, 0.1).response(w) == pytest.approx(loop(0.0, 0.0).response(w), rel=1e-9)
        assert loop(-0.4, 1e-7).response(w)[0] == pytest.approx(plain.response(w)[0], rel=1e-4)
        assert loop(-0.4, 1e-7).response(w)[1] < 1e-5
    filtered = loop(-0.4, 0.1)
    assert filtered.stable and filtered.states[-1] == "bu0_f"
    low, high = filtered.response(0.3)[1], filtered.response(5.0)[1]
    assert 0.0 < low < high
