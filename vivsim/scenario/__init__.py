"""Scenario files: the schema, derived parameters, loading and errors (README, 'A scenario,
walked through').

- `model`: the `Scenario` schema, composed of each component's own parameter model
  (`fluid` from vivsim.fluid, `structure` from vivsim.structure, `controller` and
  `uncertainty` from vivsim.control) plus the run's `flow`, `time` and `output`;
- `derived`: parameters derived from a scenario (mass, K, f_n, b, ...), with their units;
- `files`: YAML loading, dotted-key overrides and the one-line `ScenarioError` messages.

Every key is declared once, with its default, unit and description; the README's key
table is generated from the models (`vivsim.docs.scenario_key_table`).
"""

from __future__ import annotations

import warnings

from vivsim.common.yaml_input import parse_yaml, short
from vivsim.scenario.derived import DERIVED_QUANTITIES, Derived, derive, derived_table
from vivsim.scenario.files import (
    LoadedScenario,
    load,
    load_text,
    scenario_from_dict,
    with_overrides,
)
from vivsim.scenario.model import MAX_SAMPLES, Flow, Fluid, Output, Scenario, Time

__all__ = [
    "DERIVED_QUANTITIES",
    "MAX_SAMPLES",
    "Derived",
    "Flow",
    "Fluid",
    "LoadedScenario",
    "Output",
    "Scenario",
    "Time",
    "derive",
    "derived_table",
    "load",
    "load_text",
    "parse_yaml",
    "scenario_from_dict",
    "short",
    "with_overrides",
]

#: section models of 0.1 that shared names with runtime classes -> their new homes
_MOVED = {
    "Structure": ("vivsim.structure", "StructureParameters"),
    "Initial": ("vivsim.structure", "Initial"),
    "Controller": ("vivsim.control.parameters", "ControllerParameters"),
    "Gains": ("vivsim.control.parameters", "Gains"),
    "Network": ("vivsim.control.parameters", "Network"),
    "Adaptation": ("vivsim.control.parameters", "Adaptation"),
    "Uncertainty": ("vivsim.control.uncertainty", "UncertaintyParameters"),
    "Disturbance": ("vivsim.control.uncertainty", "DisturbanceParameters"),
    "Grid": ("vivsim.fluid.ns_parameters", "Grid"),
    "WakeOscillatorParameters": ("vivsim.fluid.wake_oscillator", "WakeOscillatorParameters"),
}


def __getattr__(name: str):
    if name in _MOVED:
        import importlib

        module, new = _MOVED[name]
        if new != name:
            warnings.warn(f"vivsim.scenario.{name} is deprecated; use {module}.{new}",
                          DeprecationWarning, stacklevel=2)  # fmt: skip
        return getattr(importlib.import_module(module), new)
    raise AttributeError(f"module 'vivsim.scenario' has no attribute {name!r}")
