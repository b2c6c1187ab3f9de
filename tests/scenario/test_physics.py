"""Physics warnings (vivsim.scenario.physics): each one, as one line naming the cause and
the remedy, in `vivsim validate` (and its --json) and `vivsim run`; the packaged scenarios
raise only those listed here; warnings never change a result."""

from __future__ import annotations

import json

import pytest
from conftest import WAKE_FREE, WAKE_NN

from vivsim.cli import app
from vivsim.scenario import load_text, with_overrides
from vivsim.scenario.packaged import names, path_of
from vivsim.scenario.physics import lift_amplitude, physics_warnings
from vivsim.simulation.loop import Simulation

NS = WAKE_FREE.replace("fluid: {model: wake-oscillator}", "fluid: {model: navier-stokes}")


def warned(text: str, **changes) -> list[str]:
    lines = physics_warnings(with_overrides(load_text(text), **changes).scenario)
    assert all("\n" not in line for line in lines)
    return lines


def only(lines: list[str], start: str) -> str:
    (line,) = [x for x in lines if x.startswith(start)]
    return line


@pytest.mark.parametrize("re, words", [
    (30.0, ("below the onset of vortex shedding", "steady", "use Re >= 47")),
    (250.0, ("three-dimensional in reality (Williamson 1996)", "use Re <= 190")),
], ids=["steady", "3-d"])
def test_reynolds_outside_the_2d_laminar_range(re, words):
    line = only(warned(NS, **{"flow.reynolds": re}), "flow.reynolds")
    assert all(w in line for w in words), line
    for inside in (47.0, 150.0, 190.0):
        assert not [x for x in warned(NS, **{"flow.reynolds": inside}) if "flow.reynolds" in x]


def test_a_grid_coarser_than_the_convergence_study():
    """The study's coarsest grid is 168 x 116 at Re 150, r_outer 40 (results/REPORT.md
    table 2): below it a warning naming the grid to use; n_r follows ln(2 r_outer), both
    counts sqrt(Re / 150) above Re 150."""
    grid = "fluid.grid.n_theta"
    line = only(warned(NS, **{grid: 128, "fluid.grid.n_r": 88, "fluid.grid.r_outer": 20.0}),
                "fluid.grid")
    assert "128 x 88" in line and "use at least fluid.grid.n_theta 168 and n_r 98" in line
    assert warned(NS) == []  # the default 256 x 176
    assert warned(NS, **{grid: 168, "fluid.grid.n_r": 116}) == []
    line = only(warned(NS, **{grid: 168, "fluid.grid.n_r": 116, "flow.reynolds": 190.0}),
                "fluid.grid")
    assert "scaled by sqrt(Re / 150) to Re 190" in line and "n_theta 190 and n_r 131" in line
    assert warned(WAKE_FREE, **{grid: 32, "fluid.grid.n_r": 16}) == []  # the wake model: no grid


def test_poorly_damped_learning_loops():
    """The paper's gains (k_SE = 0.01) give the composite loop a damping ratio of about
    0.02 and warn; so does the robust default's k_SE = k_C (0.08); k_SE = 2 and simple
    learning do not (vivsim.control.learning_loop; tests/control/test_learning_loop.py)."""
    paper = {"controller.variant": "paper", "controller.gains.k_SE": 0.01}
    line = only(warned(WAKE_NN, **paper), "controller (nn-composite)")
    assert "damping ratio 0.016 < 0.1" in line and "raise controller.gains.k_SE" in line
    assert "damping ratio 0.08 < 0.1" in only(warned(WAKE_NN), "controller (nn-composite)")
    assert warned(WAKE_NN, **{"controller.gains.k_SE": 2.0}) == []
    assert warned(WAKE_NN, **{"controller.kind": "nn-simple"}) == []
    assert warned(WAKE_NN, **{"controller.kind": "smc"}) == []


def test_a_calibration_outside_its_fitted_range():
    """paper-re150 was fitted at Ur 3-9 and holds for m* 2-2.56: a scenario naming it
    outside them is warned, with the `vivsim calibrate` command that covers it."""
    named = WAKE_FREE.replace("{model: wake-oscillator}",
                              "{model: wake-oscillator, wake: {calibration: paper-re150}}")
    line = only(warned(named, **{"structure.stiffness": 0.5}), "fluid.wake.calibration")
    assert "Ur 3-9" in line and "Ur 11.14 lies outside it" in line
    assert "vivsim calibrate --reynolds 150 --mass-ratio 2 --dof x,y --ur 3:12" in line
    line = only(warned(named, **{"structure.mass": 4.0}), "fluid.wake.calibration")
    assert "m* 2-2.56" in line and "m* 5.093" in line
    assert warned(named) == []


def test_an_actuator_limit_below_the_peak_lift():
    """Below the fixed cylinder's lift amplitude (C_L 0.50 at Re 150, the low end of Qu et
    al.'s band, x rho U^2 D / 2 = 0.25 N/m) no controller can hold the body."""
    assert lift_amplitude(150.0) == pytest.approx(0.50) and lift_amplitude(30.0) == 0.0
    assert lift_amplitude(125.0) == pytest.approx(0.41) and lift_amplitude(400.0) == 0.66
    smc = {"controller.kind": "smc"}
    line = only(warned(WAKE_NN, **smc, **{"controller.max_force": 0.2}), "controller.max_force")
    assert "0.25 N/m" in line and "raise controller.max_force above 0.25 N/m" in line
    assert warned(WAKE_NN, **smc, **{"controller.max_force": 0.3}) == []


#: every packaged scenario's physics warnings, by their first words: the robust default's
#: composite learning is damped 0.08 (below 0.1: docs/models/controllers.md); ns-demo's
#: grid is coarser than the convergence study's
EXPECTED = {
    "demo": ["controller (nn-composite)"],
    "ns-demo": ["fluid.grid 128 x 88", "controller (nn-composite)"],
    "paper-nn-composite": ["controller (nn-composite)"],
    "paper-nn-composite-uncertain": ["controller (nn-composite)"],
    "wake/wake-nn-composite": ["controller (nn-composite)"],
    "wake/wake-nn-composite-uncertain": ["controller (nn-composite)"],
}


@pytest.mark.parametrize("name", names())
def test_the_packaged_scenarios_raise_only_the_expected(name):
    lines = physics_warnings(load_text(path_of(name).read_text()).scenario)
    expected = EXPECTED.get(name, [])
    assert len(lines) == len(expected), lines
    assert all(line.startswith(start) for line, start in zip(lines, expected)), lines


def test_validate_prints_them_and_its_json_holds_them(runner, write_scenario):
    path = write_scenario(NS.replace("reynolds: 150", "reynolds: 250"))
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 0, result.output
    assert result.output.count("warning: flow.reynolds 250 is above 190") == 1
    result = runner.invoke(app, ["validate", str(path), "--json"])
    doc = json.loads(result.stdout)
    assert doc["warnings"] == physics_warnings(load_text(path.read_text()).scenario)
    assert doc["warnings"][0].startswith("flow.reynolds 250")


def test_run_prints_them_once_and_they_never_change_the_result(runner, write_scenario, tmp_path,
                                                              monkeypatch):
    """`vivsim run` prints each once; the same run with the warnings suppressed gives the
    same numbers, and only the summary's warnings differ."""
    text = WAKE_NN.replace("time: {end: 60.0}", "time: {end: 40.0}")
    path = write_scenario(text)
    result = runner.invoke(app, ["run", str(path), "--out", str(tmp_path / "a.h5"), "-q"])
    assert result.exit_code == 0, result.output
    assert result.output.count("warning: controller (nn-composite)") == 1
    warned_run = Simulation(load_text(text))
    warned_run.run()
    import vivsim.simulation.loop as loop

    monkeypatch.setattr(loop, "physics_warnings", lambda s, controller=None: [])
    quiet = Simulation(load_text(text))
    quiet.run()
    a, b = warned_run.summary(), quiet.summary()
    assert a["warnings"].startswith("controller (nn-composite)")
    assert b["warnings"] == b["metric_warnings"] == a["metric_warnings"]
    numbers = [repr({k: v for k, v in s.items() if k != "warnings"}) for s in (a, b)]
    assert numbers[0] == numbers[1]  # repr: NaN (no controlled window here) equals NaN
