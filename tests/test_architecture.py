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
from vivsim.fluid.navier_stokes import parameters as ns_parameters
from vivsim.fluid.navier_stokes.model import NavierStokes
from vivsim.fluid.registry import names as fluid_names
from vivsim.fluid.wake_oscillator.model import WakeOscillator
from vivsim.fluid.wake_oscillator.parameters import WakeOscillatorParameters
from vivsim.scenario import DERIVED_QUANTITIES, Fluid
from vivsim.scenario import key_table as docs

PACKAGE = Path(vivsim.__file__).parent


def _table_defaults() -> dict[str, str]:
    return {key: default for key, default, _ in docs._rows(docs.Scenario)}


def test_key_table_defaults_are_the_components_own():
    """The generated key table (docs/scenarios.md) shows, for every key, the default that
    the component which reads it declares; the runtime classes take theirs from the same
    place."""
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
        shown = "none" if field.default is None else (
            field.default if isinstance(field.default, str) else f"{field.default:.10g}")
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


# -- the layout ----------------------------------------------------------------------------
def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _import_graph() -> dict[str, set[str]]:
    """module -> the vivsim modules it imports, function-level imports included (a name
    imported from a package counts as the package, whose __init__ runs)."""
    modules = _modules()
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*up, *([node.module] if node.module else [])])
                for a in node.names:
                    target = f"{base}.{a.name}"
                    edges.add(target if target in modules else base)
            elif isinstance(node, ast.Import):
                edges.update(a.name for a in node.names)
        graph[name] = {e for e in edges if e in modules and e != name}
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_function_level_imports_included():
    assert _cycles(_import_graph()) == []


def test_the_cycle_check_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_internal_module_imports_the_package_root():
    graph = _import_graph()
    assert sorted(m for m, edges in graph.items() if "vivsim" in edges) == []


def test_the_top_level_is_the_package_face():
    """At most 10 top-level modules beside the subpackages, one folder per concept."""
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(top) <= 10, top
    packages = sorted(p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file())
    assert set(packages) >= {"common", "fluid", "body", "control", "scenario", "simulation",
                             "output", "batch", "post", "calibration", "report", "cli"}


def test_the_tests_mirror_the_package():
    tests = Path(__file__).resolve().parent
    packages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()}
    assert {p.name for p in tests.iterdir() if p.is_dir() and any(p.glob("test_*.py"))} >= packages


def test_the_layers_contract_lists_every_subpackage():
    """pyproject's import-linter contract (checked by `lint-imports` in make lint) names
    every subpackage and top-level module, so none escapes the layers."""
    import tomllib

    config = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())
    layers = config["tool"]["importlinter"]["contracts"][0]["layers"]
    named = {m.strip() for layer in layers for m in layer.split("|")}
    everything = {f"vivsim.{p.stem}" for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    everything |= {f"vivsim.{p.name}" for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()}
    assert named == everything


def test_runtime_constructors_take_the_parameter_models_defaults():
    """Every default a runtime class gives a key is the one its parameter model declares."""
    from vivsim.body.parameters import StructureParameters
    from vivsim.body.spring import SpringMountedCylinder
    from vivsim.common.parameters import default_of
    from vivsim.control.base import CommonKeys
    from vivsim.control.classical import (
        DEFAULT_PID_BANDWIDTH,
        LQR,
        PID,
        LQRController,
        lqr_gain,
        pid_design,
    )
    from vivsim.control.nn import NNSimpleController
    from vivsim.control.sliding_parameters import Network
    from vivsim.control.smc import SlidingModeController

    def defaults(f):
        return {k: p.default for k, p in inspect.signature(f).parameters.items()}

    assert defaults(SpringMountedCylinder)["substeps"] == default_of(StructureParameters,
                                                                     "substeps")
    for cls in (SlidingModeController, NNSimpleController):
        d = defaults(cls)
        assert d["sensor_noise"] == default_of(CommonKeys, "sensor_noise")
        assert d["seed"] == default_of(Network, "seed")
    assert defaults(NNSimpleController)["neurons"] == default_of(Network, "neurons")
    for f in (LQRController, lqr_gain):
        d = defaults(f)
        assert all(d[k] == default_of(LQR, k) for k in ("q_y", "q_v", "r"))
    assert defaults(pid_design)["bandwidth"] == DEFAULT_PID_BANDWIDTH == default_of(PID,
                                                                                     "bandwidth")


def _code_strings(path: Path) -> list[tuple[int, str]]:
    """The string constants of a module that are not docstrings."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docs = {id(n.body[0].value) for n in ast.walk(tree)
            if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
            and n.body and isinstance(n.body[0], ast.Expr)
            and isinstance(n.body[0].value, ast.Constant)}  # fmt: skip
    return [(n.lineno, n.value) for n in ast.walk(tree) if isinstance(n, ast.Constant)
            and isinstance(n.value, str) and id(n) not in docs]  # fmt: skip


def test_no_dispatch_on_fluid_model_names_outside_their_entries():
    """A fluid model's name is written in its own folder only (and as a `--model` alias of
    the report): nothing else branches on it, so a new model needs no edit elsewhere."""
    from vivsim.fluid import registry

    names = set(registry.names())
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        if rel.startswith(("fluid/navier_stokes/", "fluid/wake_oscillator/")) or rel == (
                "report/mode.py"):
            continue
        found += [f"{rel}:{line}" for line, value in _code_strings(path) if value in names]
    assert found == []
