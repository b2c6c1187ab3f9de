"""Scenario files: the schema, derived parameters, loading, overrides, limits, the packaged
scenarios and the key table (README, 'A scenario, walked through').

- `model`: the `Scenario` schema, composed of each component's own parameter model
  (`fluid` from the fluid models' registry, `structure` from vivsim.body.parameters,
  `controller` and `uncertainty` from vivsim.control) plus the run's `flow`, `time` and
  `output`;
- `derived`: parameters derived from a scenario (mass, K, f_n, b, ...), with their units;
- `files`: YAML loading and the one-line `ScenarioError` messages; `overrides`: the one
  way dotted-key overrides are applied; `limits`: the checks across keys;
- `packaged`: the scenarios shipped in the package; `key_table`: the docs' key table.

Every key is declared once, with its default, unit and description; the README's key
table is generated from the models (`vivsim.scenario.key_table.scenario_key_table`).
"""

from __future__ import annotations

from vivsim.common.yaml_input import parse_yaml, short
from vivsim.scenario.derived import DERIVED_QUANTITIES, Derived, derive, derived_table
from vivsim.scenario.files import LoadedScenario, load, load_text, scenario_from_dict
from vivsim.scenario.model import MAX_SAMPLES, Flow, Fluid, Output, Scenario, Time
from vivsim.scenario.overrides import with_overrides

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
