"""Samples at k * sample_every inside a time step (vivsim.sampling): the time step is the
model's own, and the interpolation has the order it claims."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vivsim.scenario import load_text
from vivsim.simulation import sampling
from vivsim.simulation.loop import Simulation

pytestmark = pytest.mark.verification

WAKE = """
name: sampling
flow: {reynolds: 150}
fluid: {model: wake-oscillator, dt: DT}
structure: {dof: [x, y], mass: 1.571, stiffness: 2.48, initial: {y: 0.1}}
time: {end: 30.0, sample_every: 0.05}
output: {fields_every: 0, checkpoint_every: 0}
"""


def _run(dt) -> Simulation:
    sim = Simulation(load_text(WAKE.replace("DT", str(dt))))
    sim.run()
    return sim


@pytest.mark.parametrize("name,order", [("y", 4), ("vy", 4), ("cl", 2)])
def test_interpolation_order_on_a_sine(name, order):
    """Midpoint error over a step h of sin (y, Hermite with slope vy), cos (vy, Hermite with
    slope ay) and a linearly interpolated series (cl): h^4/384 and h^2/8 to leading order,
    so the observed order over h and h/2 is 4, 4 and 2."""
    def error(h, t0=0.3):
        def at(t):
            return {"y": math.sin(t), "vy": math.cos(t), "ay": -math.sin(t), "cl": math.sin(t)}

        mid = sampling.interpolate(at(t0), at(t0 + h), 0.5, h)
        return abs(mid[name] - at(t0 + h / 2)[name])

    assert math.log2(error(0.02) / error(0.01)) == pytest.approx(order, abs=0.1)


def test_due_samples_of_a_step():
    # dt 0.02 against sample_every 0.05: the step ending at 0.06 completes 0.05 only
    assert list(sampling.due(1, 0.05, 0.06, 0.02, 30.0)) == [1]
    assert list(sampling.due(2, 0.05, 0.08, 0.02, 30.0)) == []
    assert list(sampling.due(2, 0.05, 0.1, 0.02, 30.0)) == [2]  # round-off at a step's end
    assert list(sampling.due(0, 0.05, 0.2, 0.2, 0.12)) == [0, 1, 2]  # stops at time.end


def test_time_step_is_not_shortened_for_the_output():
    sim = Simulation(load_text(WAKE.replace("DT", "0.03")))
    assert sim.dt == 0.03  # 0.1 shortened it to 0.025, a divisor of sample_every
    sim = Simulation(load_text(WAKE.replace("dt: DT", "dt: auto")))
    assert sim.dt == sim.fluid.stable_dt()


def test_samples_are_uniform_and_match_a_fine_run():
    """dt = 0.03 (no divisor of 0.05): samples at exactly k * 0.05, and y within the
    scheme's own error of a run with dt = 0.01 (which puts every sample on a step's end):
    the difference shrinks at second order when dt halves (0.03 -> 0.015)."""
    fine = _run(0.005).timeseries()
    errors = []
    for dt in (0.03, 0.015):
        ts = _run(dt).timeseries()
        np.testing.assert_allclose(ts["t"], 0.05 * np.arange(len(ts["t"])), rtol=0, atol=1e-12)
        assert len(ts["t"]) == len(fine["t"])
        errors.append(np.max(np.abs(ts["y"] - fine["y"])))
    assert math.log2(errors[0] / errors[1]) > 1.8, errors


def test_a_sample_on_a_step_end_is_that_steps_state():
    """dt = 0.01 divides 0.05: every sample is a step's end, bit for bit."""
    sim = Simulation(load_text(WAKE.replace("DT", "0.01")))
    ys = []
    for k in range(1, 101):
        sim.run(end=0.05 * k)
        ys.append(sim.state.y)
    straight = _run(0.01).timeseries()
    np.testing.assert_array_equal(straight["y"][1:101], ys)
