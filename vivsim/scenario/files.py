"""Scenario files: bounded YAML loading, dotted-key overrides, one-line errors.

Unknown keys, wrong types, NaN/inf and out-of-range values are errors, reported as one
line naming the key path, the value and what is allowed (`ScenarioError`, from
vivsim.common.yaml_input), before anything runs.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from pydantic import BaseModel, ValidationError

from vivsim.common.errors import ScenarioError, one_line
from vivsim.common.yaml_input import MAX_SCENARIO_CHARS, parse_yaml, validation_message
from vivsim.fluid import registry as fluid_registry
from vivsim.scenario.derived import flow_of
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
    return resolve_fluid(scenario)


def resolve_fluid(s: Scenario) -> Scenario:
    """`s` with the fluid keys that depend on the rest of the scenario resolved, once it is
    valid (`FluidEntry.resolve`: the wake oscillator's `calibration: auto` picks by Re, m*
    and dof). The keys set stay the scenario's own, so that a re-validated dump (an
    override) resolves them again."""
    entries = [e for e in fluid_registry.entries().values()
               if e.resolve is not None and e.section is not None]  # fmt: skip
    if not entries:
        return s
    flow = flow_of(s)
    updates = {e.section: e.resolve(getattr(s.fluid, e.section), flow, e.name == s.fluid.model)
               for e in entries}  # fmt: skip
    fluid = _with_fields_set(s.fluid.model_copy(update=updates), s.fluid.model_fields_set)
    return _with_fields_set(s.model_copy(update={"fluid": fluid}), s.model_fields_set)


def _with_fields_set(model: BaseModel, keys: set[str]) -> BaseModel:
    """A fresh copy (model_copy) told which keys were set: the original's."""
    object.__setattr__(model, "__pydantic_fields_set__", set(keys))  # frozen: a new copy
    return model


#: keys that do not change a run's numbers, left out of LoadedScenario.content_hash
HASH_EXCLUDED = {"fluid": {"threads"}}


@dataclass(frozen=True)
class LoadedScenario:
    scenario: Scenario
    text: str
    path: Path | None

    @property
    def content_hash(self) -> str:
        """Hash of the resolved scenario (not its formatting) and of the contents of every
        file it names (`inputs`): it decides whether a stored result, a checkpoint or a
        sweep point is this run's.

        `fluid.threads` is left out: it never changes a result (tests/test_threads.py), so
        a result or checkpoint of one thread count serves another, and the hashes of
        scenarios written before the key existed are unchanged (as are those of scenarios
        that name no file)."""
        canonical = self.scenario.model_dump_json(by_alias=True, exclude=HASH_EXCLUDED)
        digests = self.inputs()
        if digests:
            canonical += "|" + "|".join(f"{k}={v}" for k, v in sorted(digests.items()))
        return hashlib.sha256(canonical.encode()).hexdigest()[:16]

    def inputs(self) -> dict[str, str]:
        """Key -> content digest of every input the scenario names (a policy, a
        calibration, a plug-in's code, ...): each section's `inputs()`."""
        return scenario_inputs(self.scenario)


def scenario_inputs(model, prefix: str = "") -> dict[str, str]:
    """The inputs of a parameter model and of its sections, by dotted key: a section that
    names files declares them with a method `inputs() -> {key: digest}`."""
    out = {}
    own = getattr(model, "inputs", None)
    if callable(own):
        out.update({f"{prefix}{k}": v for k, v in own().items()})
    for name in type(model).model_fields:
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            field = type(model).model_fields[name]
            out.update(scenario_inputs(value, f"{prefix}{field.alias or name}."))
    return out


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
