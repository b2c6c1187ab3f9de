"""Scenario loading: defaults, derived values, and a table of bad inputs (exit 2, one line)."""

from __future__ import annotations

import math

import pytest
from conftest import WAKE_FREE

from vivsim.cli import app
from vivsim.common.units import DISPLACED_MASS
from vivsim.scenario import derive, load_text


def test_derived_values_of_the_paper_cylinder():
    d = derive(load_text(WAKE_FREE).scenario)
    # Paper table 'Parameters of the Cylinder Model': m = 1.571, K = 2.48, Ur = 5, m* = 2.
    assert d.mass_ratio == pytest.approx(2.0, rel=1e-3)
    assert d.reduced_velocity == pytest.approx(5.0, rel=1e-3)
    assert d.natural_frequency == pytest.approx(math.sqrt(2.48 / 1.571) / (2 * math.pi))
    assert d.b == pytest.approx(1 / 1.571)
    assert d.nu == pytest.approx(1 / 150)


def test_mass_ratio_and_reduced_velocity_form():
    text = WAKE_FREE.replace(
        "mass: 1.571, stiffness: 2.48", "mass_ratio: 2.56, reduced_velocity: 4"
    )
    text = text.replace("dof: [x, y],", "dof: [y], damping_ratio: 0.01,")
    d = derive(load_text(text).scenario)
    assert d.mass == pytest.approx(2.56 * DISPLACED_MASS)
    assert d.natural_frequency == pytest.approx(0.25)
    assert d.damping_y == pytest.approx(2 * 0.01 * math.sqrt(d.stiffness_y * d.mass))


def test_fixed_cylinder_needs_no_mass():
    s = load_text(WAKE_FREE.replace("dof: [x, y], mass: 1.571, stiffness: 2.48", "dof: []"))
    assert s.scenario.structure.dof == []


def test_defaults_are_the_spec_defaults():
    s = load_text(WAKE_FREE.replace("fluid: {model: wake-oscillator}\n", "")).scenario
    assert s.fluid.model == "navier-stokes" and s.fluid.dt == "auto"
    assert s.time.sample_every == 0.05 and s.controller is None and s.uncertainty is None


# (label, YAML text, the key or phrase the one-line message must name)
BAD = [
    ("malformed yaml", "name: [unclosed\n", "malformed YAML"),
    ("empty file", "", "empty"),
    ("a list", "- 1\n- 2\n", "list"),
    ("a scalar", "just text\n", "str"),
    ("unknown top key", WAKE_FREE + "flwo: 1\n", "flwo"),
    ("typo suggests", WAKE_FREE.replace("stiffness: 2.48", "stifness: 2.48"), "did you mean 'stiffness'"),
    ("wrong type", WAKE_FREE.replace("reynolds: 150", "reynolds: fast"), "flow.reynolds"),
    ("string number", WAKE_FREE.replace("reynolds: 150", "reynolds: '150'"), "flow.reynolds"),
    ("nan", WAKE_FREE.replace("reynolds: 150", "reynolds: .nan"), "flow.reynolds"),
    ("inf", WAKE_FREE.replace("end: 40.0", "end: .inf"), "time.end"),
    ("negative Re", WAKE_FREE.replace("reynolds: 150", "reynolds: -5"), "flow.reynolds"),
    ("zero mass", WAKE_FREE.replace("mass: 1.571", "mass: 0"), "structure.mass"),
    ("negative stiffness", WAKE_FREE.replace("stiffness: 2.48", "stiffness: -1"), "structure.stiffness"),
    ("non-positive end", WAKE_FREE.replace("end: 40.0", "end: 0"), "time.end"),
    ("both masses", WAKE_FREE.replace("mass: 1.571", "mass: 1.571, mass_ratio: 2"), "mass_ratio"),
    ("no stiffness", WAKE_FREE.replace(", stiffness: 2.48", ""), "stiffness"),
    ("unknown model", WAKE_FREE.replace("wake-oscillator", "lattice-boltzmann"), "fluid.model"),
    ("unknown kind", WAKE_FREE + "controller: {kind: mpc}\n", "controller.kind"),
    ("options of a built-in kind", WAKE_FREE + "controller: {kind: pid, options: {a: 1}}\n", "controller.options"),
    ("unknown pid key", WAKE_FREE + "controller: {kind: pid, pid: {kpp: 1}}\n", "kpp"),
    ("n_theta not a multiple of 4", WAKE_FREE.replace("model: wake-oscillator", "grid: {n_theta: 66}"), "multiple of 4"),
    ("cfl above the limit", WAKE_FREE.replace("model: wake-oscillator", "model: wake-oscillator, cfl: 1.5"), "fluid.cfl"),
    ("grid too coarse", WAKE_FREE.replace("model: wake-oscillator", "grid: {n_theta: 8}"), "n_theta"),
    ("negative dt", WAKE_FREE.replace("model: wake-oscillator", "model: wake-oscillator, dt: -0.1"), "fluid.dt"),
    ("missing name", WAKE_FREE.replace("name: wake-free\n", ""), "name"),
    ("missing time", WAKE_FREE.replace("time: {end: 40.0}\n", ""), "time"),
    ("bad dof", WAKE_FREE.replace("dof: [x, y]", "dof: [z]"), "structure.dof"),
    ("repeated dof", WAKE_FREE.replace("dof: [x, y]", "dof: [y, y]"), "structure.dof"),
    ("no actuator", WAKE_FREE + "controller: {kind: smc}\nuncertainty: {actuator_fraction: -1}\n",
     "actuator_fraction"),
    ("controller after end", WAKE_FREE + "controller: {kind: smc, start: 50}\n", "controller.start"),
    ("duplicate key", WAKE_FREE + "name: again\n", "duplicate key 'name'"),
    ("bad name", WAKE_FREE.replace("name: wake-free", "name: ../evil"), "name"),
    ("unknown nested gain", WAKE_FREE + "controller: {kind: smc, gains: {gamma: 1}}\n", "gamma"),
]  # fmt: skip


@pytest.mark.parametrize("label,text,needle", BAD, ids=[b[0] for b in BAD])
def test_bad_scenario_exits_2_with_one_line(runner, write_scenario, tmp_path, label, text, needle):
    path = write_scenario(text)
    out_dir = tmp_path / "out"
    result = runner.invoke(app, ["run", str(path), "--out", str(out_dir)])
    assert result.exit_code == 2, result.output
    message = result.output.strip()
    assert "Traceback" not in message
    assert len(message.splitlines()) == 1, message
    assert needle in message, message
    assert not out_dir.exists() or not any(out_dir.iterdir())


def test_missing_file_exits_2(runner, tmp_path):
    result = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2 and "does not exist" in result.output


def test_validate_prints_resolved_scenario_and_derived(runner, write_scenario):
    result = runner.invoke(app, ["validate", str(write_scenario(WAKE_FREE))])
    assert result.exit_code == 0, result.output
    for needle in (
        "sample_every: 0.05",
        "mass ratio m* (-): 2.00026",
        "reduced velocity Ur (-): 5.00083",
        "time step dt (s)",
        "b = 1/m",
    ):
        assert needle in result.output
