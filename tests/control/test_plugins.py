"""Plug-in controllers (issue 16): an entry point in the group vivsim.controllers makes
`controller.kind: NAME` work without editing vivsim; its options are validated by its model.

The plug-in package tests/plugin_pkg is 'installed' by a dist-info directory with its
entry_points.txt on sys.path, which importlib.metadata discovers like a pip install."""

import sys

import numpy as np
import pytest
from conftest import ROOT, WAKE_FREE

from vivsim.cli import app
from vivsim.common.errors import ScenarioError
from vivsim.control.base import PAPER_PLANT, Controller
from vivsim.control.parameters import ControllerParameters, allowed_kinds
from vivsim.control.registry import build
from vivsim.scenario import load_text
from vivsim.simulation.loop import Simulation

PLUGIN = ROOT / "tests" / "plugin_pkg"
SCENARIO = WAKE_FREE.replace("time: {end: 40.0}", "time: {end: 30.0}") + (
    "controller: {kind: toy-damper, start: 20.0, options: {gain: 3.0}}\n"
)


@pytest.fixture
def installed(tmp_path, monkeypatch):
    dist = tmp_path / "site" / "vivsim_toy_plugin-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: vivsim-toy-plugin\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[vivsim.controllers]\ntoy-damper = vivsim_toy_plugin:ToyDamper\n"
        "builds-nothing = vivsim_toy_plugin:returns_none\nfaulty = vivsim_toy_plugin:Faulty\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    monkeypatch.syspath_prepend(str(PLUGIN))
    yield
    sys.modules.pop("vivsim_toy_plugin", None)


def test_a_plugin_kind_is_unknown_until_installed():
    assert "toy-damper" not in allowed_kinds()
    with pytest.raises(ScenarioError, match=r"controller.kind: 'toy-damper' is not allowed; allowed: none, smc"):
        load_text(SCENARIO)


def test_an_installed_plugin_runs_a_wake_oscillator_scenario(installed):
    assert allowed_kinds()[-1] == "toy-damper" and "faulty" in allowed_kinds()
    c = build(
        ControllerParameters(kind="toy-damper", start=0.0, options={"gain": 3.0}), PAPER_PLANT
    )
    assert isinstance(c, Controller) and c.c == pytest.approx(3.0 * 1.571 * PAPER_PLANT.omega_n)
    sim = Simulation(load_text(SCENARIO))
    sim.run()
    ts = sim.timeseries()
    on = ts["t"] > 20.0
    assert np.all(ts["u"][~on] == 0.0) and np.any(ts["u"][on] != 0.0)
    free = Simulation(load_text(WAKE_FREE.replace("time: {end: 40.0}", "time: {end: 30.0}")))
    free.run()
    late = ts["t"] > 27.0
    assert np.max(np.abs(ts["y"][late])) < np.max(np.abs(free.timeseries()["y"][late]))


def test_plugin_options_are_validated_by_its_model(installed):
    with pytest.raises(ScenarioError, match=r"controller.options \(toy-damper\): .*gain"):
        load_text(SCENARIO.replace("gain: 3.0", "gain: -1.0"))
    with pytest.raises(ScenarioError, match="controller.options"):
        load_text(SCENARIO.replace("gain: 3.0", "gian: 3.0"))


def test_a_factory_that_builds_no_controller_is_exit_2_naming_the_plugin(installed, runner,
                                                                      write_scenario):
    text = SCENARIO.replace("kind: toy-damper", "kind: builds-nothing").replace(
        ", options: {gain: 3.0}", "")
    result = runner.invoke(app, ["run", str(write_scenario(text)), "--out",
                                 str(write_scenario("", "x.txt").parent / "o.h5"), "-q"])
    assert result.exit_code == 2, result.output
    line = result.output.strip()
    assert len(line.splitlines()) == 1 and "'builds-nothing'" in line and "None" in line


def test_a_plugins_own_exception_is_named_as_the_plugins(installed, runner, write_scenario):
    text = SCENARIO.replace("kind: toy-damper", "kind: faulty")
    result = runner.invoke(app, ["run", str(write_scenario(text)), "--out",
                                 str(write_scenario("", "x.txt").parent / "o.h5"), "-q"])
    assert result.exit_code == 1, result.output
    line = result.output.strip()
    assert len(line.splitlines()) == 1 and "internal error" not in line
    assert "controller plug-in 'faulty' failed while running evaluate: ZeroDivisionError" in line
