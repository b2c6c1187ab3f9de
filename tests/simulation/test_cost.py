"""Issue 12, item 8: a run's steps and memory are estimated from the scenario alone, before
anything is allocated; absurd step counts and memory beyond the machine's are exit 2;
`vivsim validate` allocates no solver and prints the estimated memory and wall time."""

from __future__ import annotations

import math
import tracemalloc

import pytest
from conftest import WAKE_FREE, WAKE_NN

from vivsim.cli import app
from vivsim.common.errors import ScenarioError
from vivsim.scenario import load_text
from vivsim.simulation import cost as resources
from vivsim.simulation import runner
from vivsim.simulation.loop import Simulation

pytestmark = pytest.mark.reliability

NS = WAKE_FREE.replace("model: wake-oscillator",
                       "grid: {n_theta: 48, n_r: 32, r_outer: 10}").replace("end: 40.0", "end: 2.0")
GRID = WAKE_FREE.replace("model: wake-oscillator", "grid: {n_theta: NT, n_r: NR}")


@pytest.mark.parametrize("text", [
    WAKE_FREE, WAKE_NN, NS, NS.replace("r_outer: 10}", "r_outer: 10}, cfl: 0.3"),
    WAKE_FREE.replace("model: wake-oscillator", "model: wake-oscillator, dt: 0.013"),
    NS.replace("n_theta: 48, n_r: 32", "n_theta: 256, n_r: 176").replace("10}", "40}"),
], ids=["wake", "wake-nn", "ns", "ns-cfl", "fixed-dt", "ns-default-grid"])
def test_estimated_dt_and_steps_are_the_simulations(text):
    loaded = load_text(text)
    est = resources.estimate(loaded.scenario)
    sim = Simulation(loaded)
    assert est.dt == pytest.approx(sim.dt, rel=1e-12) and est.steps == sim.n_steps


def test_memory_estimate_covers_what_a_run_allocates():
    loaded = load_text(GRID.replace("NT", "128").replace("NR", "96")
                       .replace("end: 40.0", "end: 1.0"))  # fmt: skip
    # imports, compilation and per-process caches (FFT plans, whichever FFT module this
    # worker's thread count selects) are not the run's: one warm-up of the same run first
    warm = Simulation(loaded)
    warm.run(end=2 * warm.dt)
    warm.checkpoint_arrays(), warm.fluid.fields()
    del warm
    tracemalloc.start()
    sim = Simulation(loaded)
    sim.run(end=10 * sim.dt)
    sim.checkpoint_arrays(), sim.fluid.fields()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    est = resources.estimate(loaded.scenario)
    assert peak < est.memory_bytes - resources.MEMORY_BASE
    assert est.memory_bytes < resources.MEMORY_BASE + 4 * peak  # and not absurdly above


def test_absurd_step_count_is_exit_2(runner, write_scenario):
    text = WAKE_FREE.replace("model: wake-oscillator", "model: wake-oscillator, dt: 1.0e-300")
    result = runner.invoke(app, ["validate", str(write_scenario(text))])
    assert result.exit_code == 2, result.output
    assert "fluid.dt" in result.output and "at most 1e+09 steps" in result.output


def test_memory_beyond_the_machine_is_exit_2_before_allocating(runner, write_scenario, tmp_path,
                                                               monkeypatch):
    def boom(*args, **kwargs):
        raise AssertionError("the solver was built")

    monkeypatch.setattr("vivsim.fluid.navier_stokes.model.NavierStokes.__init__", boom)
    path = write_scenario(GRID.replace("NT", "1000000").replace("NR", "1000000")
                          .replace("end: 40.0", "end: 1.0"))  # fmt: skip
    for command in (["validate", str(path)], ["run", str(path), "--out", str(tmp_path / "o")]):
        result = runner.invoke(app, command)
        assert result.exit_code == 2, result.output
        line = result.output.strip()
        assert len(line.splitlines()) == 1 and "Traceback" not in line
        assert "fluid.grid: n_theta = 1000000, n_r = 1000000" in line
        assert "of memory" in line and "available" in line
    assert not (tmp_path / "o").exists()


def test_check_names_the_limit():
    s = load_text(WAKE_FREE).scenario
    with pytest.raises(ScenarioError, match="time.sample_every.*of memory.*1 kB is available"):
        resources.check(s, available=1e3)
    from vivsim.simulation.loop import Simulation

    assert resources.check(s, available=1e12).steps == Simulation(load_text(WAKE_FREE)).n_steps


def test_run_checks_resources_before_building_the_solver(tmp_path, monkeypatch):
    monkeypatch.setattr(resources, "available_memory", lambda: 1e3)
    monkeypatch.setattr(runner, "Simulation", None)  # building it would fail loudly
    with pytest.raises(ScenarioError, match="of memory"):
        runner.run(load_text(WAKE_FREE), out=tmp_path / "x.h5")
    assert not any(tmp_path.iterdir())


def test_validate_allocates_no_solver_and_prints_the_cost(runner, write_scenario, monkeypatch):
    def boom(*args, **kwargs):
        raise AssertionError("validate built the solver")

    monkeypatch.setattr("vivsim.simulation.loop.Simulation.__init__", boom)
    monkeypatch.setattr("vivsim.fluid.navier_stokes.model.NavierStokes.__init__", boom)
    path = write_scenario(GRID.replace("NT", "100000").replace("NR", "176"))
    tracemalloc.start()
    result = runner.invoke(app, ["validate", str(path)])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    if result.exit_code == 2:  # a machine with less than ~6 GB free refuses it: fine too
        assert "of memory" in result.output
    else:
        assert result.exit_code == 0, result.output
        for needle in ("memory: ", "wall time: ", "disk: ", "time step dt (s)", "steps: "):
            assert needle in result.output
    assert peak < 20e6


def test_estimate_of_any_float_never_raises():
    for dt in (5e-324, 1e-308, 1e-300, 1e-12):
        text = WAKE_FREE.replace("model: wake-oscillator", f"model: wake-oscillator, dt: {dt!r}")
        with pytest.raises(ScenarioError, match="steps"):
            resources.check(load_text(text).scenario)
    est = resources.estimate(load_text(GRID.replace("NT", str(2**40)).replace("NR", "16")
                                       .replace("end: 40.0", "end: 1.0e-6")
                                       .replace("time: {", "time: {sample_every: 1.0e-7, ")
                                       ).scenario)  # fmt: skip
    assert math.isfinite(est.memory_bytes)
