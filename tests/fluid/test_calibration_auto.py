"""`fluid.wake.calibration: auto` (the default): the packaged calibration whose validity
covers the scenario's Re, m* and dof, else the generic coefficients with one warning;
`null` keeps the generic ones silently; a name or file works as before."""

from __future__ import annotations

import json

import h5py
import pytest
import yaml

from vivsim.cli import app
from vivsim.common.reference import load_reference
from vivsim.fluid.wake_oscillator.calibration_files import (
    calibration_coefficients,
    calibration_path,
    read_calibration,
    validity,
)
from vivsim.fluid.wake_oscillator.parameters import WakeOscillatorParameters
from vivsim.scenario import load_text, with_overrides
from vivsim.scenario.packaged import names, path_of
from vivsim.scenario.physics import physics_warnings
from vivsim.simulation.loop import Simulation

#: the paper's cylinder (Re 150, m 1.571 kg, K 2.48 N/m: m* 2.0, Ur 5, 2-DOF), no calibration key
PAPER = """\
name: paper-wake
flow: {reynolds: 150}
fluid: {model: wake-oscillator}
structure: {dof: [x, y], mass: 1.571, stiffness: 2.48}
time: {end: 200.0}
output: {fields_every: 0, checkpoint_every: 0}
"""
GENERIC = WakeOscillatorParameters()  # no scenario: auto stays open, Facchinetti's values


def _wake(text: str, **overrides):
    return with_overrides(load_text(text), **overrides).scenario.fluid.wake


def test_auto_picks_the_packaged_calibration_for_the_paper_cylinder():
    wake = _wake(PAPER)
    assert wake.calibration == "paper-re150" and wake.picked_by_auto
    named = _wake(PAPER.replace("{model: wake-oscillator}",
                                "{model: wake-oscillator, wake: {calibration: paper-re150}}"))
    assert wake.model_dump() == named.model_dump() and not named.picked_by_auto
    assert physics_warnings(load_text(PAPER).scenario) == []
    # as if named: the same resolved scenario and inputs, so the same result
    explicit = load_text(PAPER.replace("{model: wake-oscillator}",
                                       "{model: wake-oscillator, wake: {calibration: paper-re150}}"))
    assert load_text(PAPER).content_hash == explicit.content_hash


def test_auto_runs_the_paper_cylinder_at_the_solvers_amplitude(runner, write_scenario, tmp_path):
    """The acceptance: `vivsim run` of the paper's cylinder on the wake oscillator, no
    calibration key, gives y_max/D within 10 % of the Navier-Stokes solver's 0.6172
    (vivsim/data/reference.yaml navier_stokes.paper_free), where the generic coefficients
    give 0.24; and prints no warning."""
    out = tmp_path / "auto.h5"
    result = runner.invoke(app, ["run", str(write_scenario(PAPER)), "--out", str(out), "-q",
                                 "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout.strip().splitlines()[-1])["summary"]
    solver = load_reference()["navier_stokes"]["paper_free"]["y_max"]
    assert summary["y_max"] == pytest.approx(solver, rel=0.10)
    assert summary["warnings"] == "" and "warning:" not in result.output


def test_validity_states_the_fitted_ranges():
    """The packaged file's Ur range is its targets' (the fitted points); Re and m* cover
    the fit's 150 and 2.56 and the paper's cylinder, m* 2.0."""
    doc = read_calibration("paper-re150")
    v = validity("paper-re150")
    assert v.reduced_velocity == (min(doc["targets"]["ur"]), max(doc["targets"]["ur"]))
    assert v.covers(150.0, 2.56, ["x", "y"]) and v.covers(150.0, 2.0, ["x", "y"])
    assert not v.covers(150.0, 2.0, ["y"]) and not v.covers(160.0, 2.0, ["x", "y"])
    assert not v.covers(150.0, 1.9, ["x", "y"]) and not v.covers(150.0, 3.0, ["x", "y"])


def test_a_file_without_validity_holds_at_its_targets(tmp_path):
    doc = read_calibration("paper-re150")
    del doc["validity"]
    path = tmp_path / "old.yaml"
    path.write_text(yaml.safe_dump(doc))
    v = validity(str(path))
    assert v.reynolds == pytest.approx((148.5, 151.5)) and v.dof == ("x", "y")
    assert v.mass_ratio == pytest.approx((2.56 * 0.99, 2.56 * 1.01))


@pytest.mark.parametrize("changes, what", [
    ({"flow.reynolds": 100.0}, "Re 100, m* 2, dof [x, y]"),
    ({"structure.mass": 5.0}, "Re 150, m* 6.366, dof [x, y]"),
    ({"structure.dof": ["y"]}, "Re 150, m* 2, dof [y]"),
], ids=["re", "mass", "dof"])
def test_auto_outside_every_validity_warns_once(changes, what):
    """No packaged calibration covers it: the generic coefficients, and one line that says
    how to calibrate; an override re-picks (the key stays auto)."""
    loaded = with_overrides(load_text(PAPER), **changes)
    wake = loaded.scenario.fluid.wake
    assert wake.auto_found_none and wake.model_dump(exclude={"calibration"}) == (
        GENERIC.model_dump(exclude={"calibration"}))
    (line,) = physics_warnings(loaded.scenario)
    assert line.startswith(f"fluid.wake.calibration: auto found no packaged calibration for {what}")
    assert "vivsim calibrate --reynolds" in line and "\n" not in line
    back = with_overrides(loaded, **{"flow.reynolds": 150.0, "structure.mass": 1.571,
                                     "structure.dof": ["x", "y"]})  # fmt: skip
    assert back.scenario.fluid.wake.calibration == "paper-re150"


def test_auto_outside_warns_in_the_run_and_its_result(runner, write_scenario, tmp_path):
    """`vivsim run` prints the line once and the result file holds it: the summary's
    `warnings` (with the metrics' own in `metric_warnings`) and the root `warnings`."""
    text = PAPER.replace("reynolds: 150", "reynolds: 100").replace("end: 200.0", "end: 20.0")
    out = tmp_path / "re100.h5"
    result = runner.invoke(app, ["run", str(write_scenario(text)), "--out", str(out), "-q"])
    assert result.exit_code == 0, result.output
    assert result.output.count("warning: fluid.wake.calibration: auto found no") == 1
    (line,) = physics_warnings(load_text(text).scenario)
    with h5py.File(out) as h5:
        assert str(h5["summary"].attrs["warnings"]).startswith(line)
        assert json.loads(h5.attrs["warnings"]) == [line]
        assert line not in str(h5["summary"].attrs["metric_warnings"])


def test_null_keeps_the_generic_coefficients_without_a_warning():
    text = PAPER.replace("{model: wake-oscillator}",
                         "{model: wake-oscillator, wake: {calibration: null}}")
    loaded = load_text(text)
    wake = loaded.scenario.fluid.wake
    assert wake.calibration is None and not wake.auto_found_none and wake.A == 12.0
    assert physics_warnings(loaded.scenario) == []
    sim = Simulation(with_overrides(loaded, **{"flow.reynolds": 100.0, "time.end": 5.0}))
    assert sim.warnings == []


def test_an_explicit_name_or_file_is_unchanged(tmp_path):
    """A name, or a file, fills the coefficients the scenario leaves unset, as before."""
    coefficients = calibration_coefficients("paper-re150")
    path = tmp_path / "mine.yaml"
    path.write_text(calibration_path("paper-re150").read_text())
    for name in ("paper-re150", str(path)):
        wake = _wake(PAPER.replace("{model: wake-oscillator}",
                                   f"{{model: wake-oscillator, wake: {{calibration: '{name}', "
                                   "A: 9.0}}"))  # fmt: skip
        assert wake.calibration == name and not wake.picked_by_auto and wake.A == 9.0
        assert wake.cl0 == coefficients["cl0"] and wake.coupling_by_ur is None  # own A wins


def test_navier_stokes_scenarios_leave_the_wake_section_as_before():
    """For another fluid model auto picks nothing: `calibration` resolves to null, the
    value the scenario's hash has always held, so stored Navier-Stokes results stay valid."""
    for name in names():
        s = load_text(path_of(name).read_text()).scenario
        if s.fluid.model != "wake-oscillator":
            assert s.fluid.wake.calibration is None and s.fluid.wake.model_fields_set == set()
