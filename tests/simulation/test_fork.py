"""Simulation.fork and sweep.run_group: controlled runs from one free-vibration state.

A fork at the controller's switch-on must equal the straight run bit for bit (the two
scenarios agree up to then), and the result file must hold the whole history."""

import numpy as np
import pytest

from vivsim.batch.sweep import run_group
from vivsim.common.errors import ScenarioError
from vivsim.output.result_file import Result
from vivsim.scenario import load, with_overrides
from vivsim.simulation.loop import Simulation

pytestmark = pytest.mark.verification

SHORT = {"time.end": 130.0, "output.checkpoint_every": 0.0}


def _scenario(name, **extra):
    return with_overrides(load(f"scenarios/wake/wake-{name}.yaml"), **SHORT, **extra)

@pytest.mark.slow

def test_fork_equals_the_straight_run_bit_for_bit():
    parent = Simulation(_scenario("free"))
    parent.run(end=100.0)
    child_scenario = _scenario("nn-composite-uncertain")
    straight = Simulation(child_scenario)
    straight.run()
    forked = parent.fork(child_scenario)
    forked.run()
    a, b = straight.timeseries(), forked.timeseries()
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    np.testing.assert_array_equal(np.array(straight.sampler.states["w_hat"]),
                                  np.array(forked.sampler.states["w_hat"]))
    assert parent.t == round(100.0 / parent.dt) * parent.dt  # untouched: fork again
    again = parent.fork(child_scenario)
    again.run()
    np.testing.assert_array_equal(again.timeseries()["y"], a["y"])


def test_fork_refuses_a_history_that_differs():
    parent = Simulation(_scenario("free"))
    parent.run(end=100.0)
    with pytest.raises(ScenarioError, match="acts earlier"):
        parent.fork(_scenario("smc", **{"controller.start": 50.0}))
    with pytest.raises(ScenarioError, match="time step"):
        parent.fork(_scenario("smc", **{"fluid.dt": 0.01}))

@pytest.mark.slow

def test_run_group_writes_complete_files_and_reuses_them(tmp_path):
    parent = _scenario("free")
    kids = [_scenario(k) for k in ("smc", "nn-simple")]
    tasks = [(k.text, str(tmp_path / f"{k.scenario.name}.h5")) for k in kids]
    first = run_group(parent.text, 100.0, tasks)
    assert all(r.ok and not r.reused for r in first), [r.error for r in first]
    straight = Simulation(kids[1])
    straight.run()
    res = Result(tmp_path / f"{kids[1].scenario.name}.h5")
    np.testing.assert_array_equal(res.timeseries["y"], straight.timeseries()["y"])
    assert res.timeseries["t"][0] == 0.0  # the free phase is in the file
    second = run_group(parent.text, 100.0, tasks)
    assert all(r.ok and r.reused for r in second)

@pytest.mark.slow

def test_fork_allows_an_uncertainty_both_runs_share():
    """The benchmark's draws start the uncertainty before the controller: the free parent
    carries it too, and the fork is then exact."""
    unc = {"uncertainty": {"start": 90.0, "stiffness_fraction": 0.1, "actuator_fraction": 0.0,
                           "disturbance": {"amplitude": 0.3, "angular_frequency": 1.0}}}
    parent = Simulation(_scenario("free", **unc))
    parent.run(end=100.0)
    child = _scenario("nn-composite", **unc)
    forked = parent.fork(child)
    forked.run()
    straight = Simulation(child)
    straight.run()
    np.testing.assert_array_equal(forked.timeseries()["y"], straight.timeseries()["y"])
    with pytest.raises(ScenarioError, match="uncertainty"):
        parent.fork(_scenario("nn-composite"))  # no uncertainty: its history differs
