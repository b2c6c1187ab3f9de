"""Dotted-key overrides of a scenario, `{"time.end": 50, "structure.mass_ratio": 2.56}`:
the one way the CLI's `--set`, the Python API's keywords, sweeps and the report change a
scenario. The result is validated again as a whole, like a file.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import yaml

from vivsim.common.errors import ScenarioError, one_line
from vivsim.scenario.files import LoadedScenario, scenario_from_dict


def with_overrides(loaded: LoadedScenario, changes: dict[str, Any] | None = None, /,
                   **keys: Any) -> LoadedScenario:  # fmt: skip
    """A copy with the dotted-key overrides in `changes` and `keys` (keys win), validated
    again, its text re-dumped. A key through a value ('flow.reynolds.x') names no section,
    and numpy scalars and arrays are taken as the numbers and lists they hold."""
    changes = {**(changes or {}), **keys}
    if not changes:
        return loaded
    data = loaded.scenario.model_dump(by_alias=True, exclude_unset=True)
    resolved = loaded.scenario.model_dump(by_alias=True)
    for dotted, value in changes.items():
        parts = dotted.split(".")
        _check_sections(resolved, dotted, parts)
        node = data
        for part in parts[:-1]:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
        node[parts[-1]] = plain(value, dotted)
    text = yaml.safe_dump(data, sort_keys=False)
    return LoadedScenario(scenario_from_dict(data), text, loaded.path)


def _check_sections(resolved: dict, dotted: str, parts: list[str]) -> None:
    node: Any = resolved
    for part in parts[:-1]:
        node = node.get(part) if isinstance(node, dict) else None
        if node is not None and not isinstance(node, dict):
            raise ScenarioError(
                f"--set: '{one_line(dotted)}' is not allowed: '{part}' is a value, not a section"
            )
        if node is None:
            return


def plain(value: Any, key: str = "value") -> Any:
    """`value` as YAML holds it: numpy scalars and arrays as Python numbers and lists,
    tuples as lists; ScenarioError for what a scenario cannot hold."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [plain(v, key) for v in value]
    if isinstance(value, dict):
        return {k: plain(v, key) for k, v in value.items()}
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise ScenarioError(f"{one_line(key)}: a {type(value).__name__} is not allowed: a "
                        "scenario value is a number, a string, a boolean, null, a list or "
                        "a mapping")  # fmt: skip
