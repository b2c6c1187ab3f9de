"""Scenario files: bounded YAML loading, dotted-key overrides, one-line errors.

Unknown keys, wrong types, NaN/inf and out-of-range values are errors, reported as one
line naming the key path, the value and what is allowed (`ScenarioError`, from
vivsim.common.yaml_input), before anything runs.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from pydantic import ValidationError

from vivsim.common.errors import ScenarioError, one_line
from vivsim.common.yaml_input import MAX_SCENARIO_CHARS, parse_yaml, validation_message
from vivsim.scenario.limits import check_limits
from vivsim.scenario.model import Scenario


def scenario_from_dict(data: dict) -> Scenario:
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(validation_message(exc, Scenario)) from None
    except (RecursionError, OverflowError) as exc:
        raise ScenarioError(
            f"scenario too deeply nested or too large: {type(exc).__name__}"
        ) from None
    check_limits(scenario)
    return scenario


#: keys that do not change a run's numbers, left out of LoadedScenario.content_hash
HASH_EXCLUDED = {"fluid": {"threads"}}


@dataclass(frozen=True)
class LoadedScenario:
    scenario: Scenario
    text: str
    path: Path | None

    @property
    def content_hash(self) -> str:
        """Hash of the resolved scenario (not its formatting): keys the report cache.

        `fluid.threads` is left out: it never changes a result (tests/test_threads.py), so
        a result or checkpoint of one thread count serves another, and the hashes of
        scenarios written before the key existed are unchanged."""
        canonical = self.scenario.model_dump_json(by_alias=True, exclude=HASH_EXCLUDED)
        return hashlib.sha256(canonical.encode()).hexdigest()[:16]


def load_text(text: str, path: Path | None = None) -> LoadedScenario:
    return LoadedScenario(scenario_from_dict(parse_yaml(text)), text, path)


def load(path: str | Path) -> LoadedScenario:
    p = Path(path)
    shown = one_line(p)
    try:
        with open(p, encoding="utf-8") as f:
            text = f.read(MAX_SCENARIO_CHARS + 1)  # bounded: a huge file fails fast
    except FileNotFoundError:
        raise ScenarioError(f"scenario file '{shown}' does not exist") from None
    except IsADirectoryError:
        raise ScenarioError(f"scenario file '{shown}' is a directory") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"scenario file '{shown}' is not UTF-8 text") from None
    except OSError as exc:
        raise ScenarioError(f"scenario file '{shown}' cannot be read: {exc.strerror}") from None
    return load_text(text, p)
