"""The architecture's rules, checked: one source for every default and unit, a loop that
knows neither the file format nor a model's internals, files and functions kept small."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest

import vivsim
from vivsim.common.units import UNITS
from vivsim.control.parameters import CONTROLLER_KINDS, ControllerParameters
from vivsim.control.registry import entries as controller_entries
from vivsim.control.sliding_parameters import DEFAULT_GAINS, Gains
from vivsim.control.uncertainty import DisturbanceParameters, Uncertainty, UncertaintyParameters
from vivsim.fluid.registry import names as fluid_names
from vivsim.fluid.navier_stokes import parameters as ns_parameters
from vivsim.fluid.navier_stokes.model import NavierStokes
from vivsim.fluid.wake_oscillator.model import WakeOscillator
from vivsim.fluid.wake_oscillator.parameters import WakeOscillatorParameters
from vivsim.scenario import DERIVED_QUANTITIES, Fluid
from vivsim.scenario import key_table as docs

PACKAGE = Path(vivsim.__file__).parent


def _table_defaults() -> dict[str, str]:
    return {key: default for key, default, _ in docs._rows(docs.Scenario)}


def test_key_table_defaults_are_the_components_own():
    """The README's generated table shows, for every key, the default that the component
    which reads it declares; the runtime classes take theirs from the same place."""
    table = _table_defaults()
    ns = inspect.signature(NavierStokes).parameters
    assert table["fluid.cfl"] == f"{ns_parameters.DEFAULT_CFL:g}" == f"{ns['cfl'].default:g}"
    for k in ("n_theta", "n_r", "r_outer"):
        assert table[f"fluid.grid.{k}"] == f"{ns_parameters.DEFAULT_GRID[k]:g}"
        assert ns[k].default == ns_parameters.DEFAULT_GRID[k]
    assert table["fluid.convection"] == ns["convection"].default
    assert table["fluid.model"] == fluid_names()[0] == Fluid().model
    wake = WakeOscillator()
    for name, field in WakeOscillatorParameters.model_fields.items():
        shown = "none" if field.default is None else f"{field.default:.10g}"
        assert table[f"fluid.wake.{name}"] == shown
    defaults = WakeOscillatorParameters().model_dump()
    runtime_wake = {"epsilon": wake.epsilon, "A": wake.A, "cl0": wake.cl0,
                    "strouhal": wake.strouhal, "cd0": wake.cd0,
                    "added_mass_coefficient": wake.cm, "stall": wake.stall}  # fmt: skip
    assert runtime_wake == {k: defaults[k] for k in runtime_wake}
    runtime = Uncertainty()
    for name in ("start", "stiffness_fraction", "actuator_fraction"):
        assert getattr(runtime, name) == UncertaintyParameters.model_fields[name].default
        assert table[f"uncertainty.{name}"] == f"{getattr(runtime, name):.10g}"
    for name in ("amplitude", "angular_frequency"):
        assert getattr(runtime, name) == DisturbanceParameters.model_fields[name].default
    for name, value in Gains().as_dict().items():
        assert DEFAULT_GAINS[name] == value
        assert table[f"controller.gains.{name}"] == ("none" if value is None else f"{value:.10g}")
    assert table["controller.start"] == f"{ControllerParameters().start:.10g}"


def test_allowed_values_come_from_the_registries():
    from vivsim.control.parameters import allowed_kinds

    assert set(CONTROLLER_KINDS) == {"none", *controller_entries()} <= set(allowed_kinds())
    with pytest.raises(ValueError, match="allowed: none, smc"):
        ControllerParameters(kind="not-a-controller")
    model = Fluid.model_fields["model"].annotation
    assert model.__args__ == fluid_names()
    assert ns_parameters.Grid.model_fields["n_theta"].metadata[0].ge == (
        ns_parameters.SCENARIO_MIN_GRID["n_theta"])
    assert all(ns_parameters.SCENARIO_MIN_GRID[k] >= ns_parameters.MIN_GRID[k]
               for k in ns_parameters.MIN_GRID)  # a scenario never asks for what cannot run


@pytest.mark.parametrize("quantity", ["stiffness", "mass", "force"])
def test_one_unit_for_each_quantity(quantity):
    """The key table, the derived values and the result file write the same unit."""
    unit = UNITS[quantity]
    descriptions = {key: desc for key, _, desc in docs._rows(docs.Scenario)}
    keys = {"stiffness": "structure.stiffness", "mass": "structure.mass",
            "force": "controller.max_force"}  # fmt: skip
    assert descriptions[keys[quantity]].endswith(f"({unit})")
    derived = {"stiffness": ("stiffness_x", "stiffness_y"), "mass": ("mass",), "force": ()}
    assert all(DERIVED_QUANTITIES[name][1] == unit for name in derived[quantity])
    from vivsim.output.schema import TIMESERIES

    if quantity == "force":
        assert TIMESERIES["fy"][0] == TIMESERIES["u"][0] == unit
    assert DERIVED_QUANTITIES["b"][1] == UNITS["b"]
    assert TIMESERIES["controllability_det"][0] == UNITS["b_squared"]


def _tree(relative: str) -> ast.Module:
    return ast.parse((PACKAGE / relative).read_text(encoding="utf-8"))


def test_the_loop_knows_no_file_format_and_probes_nothing():
    tree = _tree("simulation/loop.py")
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert "io" not in imported and not any(m and m.endswith(".io") for m in imported)
    step = next(n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and n.name == "step")
    calls = {n.func.id for n in ast.walk(step) if isinstance(n, ast.Call)
             and isinstance(n.func, ast.Name)}  # fmt: skip
    assert not calls & {"getattr", "hasattr"}
    private = [n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)
               and n.attr.startswith("_") and not n.attr.startswith("__")
               and isinstance(n.value, ast.Attribute) and n.value.attr == "body"]
    assert private == []  # the body's public API only


def test_files_and_functions_are_small():
    """No module over 400 lines, no function over 60 (the brief's 'Shape of the code')."""
    long_files, long_functions = [], []
    for path in sorted(PACKAGE.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        if len(text.splitlines()) > 400:
            long_files.append(path.name)
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                if node.end_lineno - node.lineno + 1 > 60:
                    long_functions.append(f"{path.name}:{node.name}")
    assert long_files == [] and long_functions == []
