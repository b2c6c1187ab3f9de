"""Reading a scenario's YAML text and turning pydantic's errors into one line.

Bounded on purpose, so that no input can make `vivsim validate` slow or hungry:
- the text is at most MAX_SCENARIO_CHARS characters;
- the document, with every YAML alias (`*name`) expanded where it is used, holds at most
  MAX_EXPANDED_VALUES values (a "billion laughs" document is refused before it is built);
- a value shown in a message is cut to about SHOWN_CHARS characters without ever being
  printed whole (`short`).

Numbers are read as YAML 1.2 writes them too: `1e-3` is a float, not the string '1e-3'.
"""

from __future__ import annotations

import difflib
import re
import reprlib
import types
import typing
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from vivsim.common.errors import ScenarioError, one_line

#: longest scenario text accepted (the paper's scenarios are under 1,000 characters)
MAX_SCENARIO_CHARS = 1_000_000
#: most values (scalars, lists, mappings) of the document with its aliases expanded
MAX_EXPANDED_VALUES = 100_000
#: longest rendering of a value or key inside a message
SHOWN_CHARS = 60

_YAML12_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")


#: libyaml's parser where PyYAML has it (~30x faster on a long document), else PyYAML's own
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _ScenarioLoader(_SAFE_LOADER):
    """SafeLoader that refuses duplicate keys (PyYAML silently keeps the last) and reads
    YAML 1.2 exponent floats (1e-3) as floats."""


def _construct_mapping(loader: _SAFE_LOADER, node: yaml.MappingNode, deep: bool = False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in seen
        except TypeError:  # unhashable key: let the mapping constructor report it
            break
        if duplicate:
            raise ScenarioError(
                f"duplicate key {short(key)} (line {key_node.start_mark.line + 1})"
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_ScenarioLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_ScenarioLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", _YAML12_FLOAT, list("-+0123456789")
)


def _expanded_size(node: yaml.Node, memo: dict[int, int], busy: set[int]) -> int:
    """Values under `node` with aliases expanded (memoised on the node graph: linear time)."""
    key = id(node)
    if key in memo:
        return memo[key]
    if key in busy:
        raise ScenarioError("the scenario refers to itself through a YAML alias (&name ... *name)")
    busy.add(key)
    size = 1
    if isinstance(node, yaml.SequenceNode):
        children = node.value
    elif isinstance(node, yaml.MappingNode):
        children = [n for pair in node.value for n in pair]
    else:
        children = []
    for child in children:
        size += _expanded_size(child, memo, busy)
        if size > MAX_EXPANDED_VALUES:
            raise ScenarioError(
                f"the scenario expands to more than {MAX_EXPANDED_VALUES:,} values (YAML "
                "aliases *name count each time they are used); a scenario needs under 100"
            )
    busy.discard(key)
    memo[key] = size
    return size


def parse_yaml(text: str) -> dict:
    """The scenario's mapping; ScenarioError (one line) for anything else."""
    data = load_document(text)
    if data is None:
        raise ScenarioError("the scenario is empty; expected a mapping with name, flow, ...")
    if not isinstance(data, dict):
        raise ScenarioError(
            f"the scenario is a {type(data).__name__}, expected a mapping of keys "
            "(name, flow, structure, time, ...)"
        )
    return data


def parse_value(text: str, what: str = "the value"):
    """One value (`--set KEY=VALUE`'s VALUE) read by the scenario files' own bounded loader,
    with the same limits and rules: duplicate keys, alias expansion, YAML 1.2 numbers."""
    try:
        return load_document(text)
    except ScenarioError as exc:
        raise ScenarioError(f"{what}: {exc}") from None


def load_document(text: str):
    """The YAML document in `text` (None if empty), bounded as the module docstring says;
    ScenarioError (one line) for anything malformed or too large."""
    if len(text) > MAX_SCENARIO_CHARS:
        raise ScenarioError(
            f"the scenario is over {MAX_SCENARIO_CHARS:,} characters long, which is not "
            "allowed (a scenario needs under 2,000)"
        )
    loader = None
    try:
        loader = _ScenarioLoader(text)
        node = loader.get_single_node()
        if node is not None:
            _expanded_size(node, {}, set())
        data = None if node is None else loader.construct_document(node)
    except ScenarioError:
        raise
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ScenarioError(one_line(f"malformed YAML{where}: {problem}")) from None
    except (RecursionError, ValueError, TypeError, OverflowError) as exc:
        raise ScenarioError(f"malformed YAML: {type(exc).__name__}") from None
    finally:
        if loader is not None:
            loader.dispose()
    return data


# ----------------------------------------------------------------------------- messages

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict = 2, 4, 4, 4
_REPR.maxset = _REPR.maxfrozenset = 4
_REPR.maxstring, _REPR.maxother, _REPR.maxlong = SHOWN_CHARS, SHOWN_CHARS, 40


def short(value: Any) -> str:
    """A bounded, one-line repr: never renders more than ~SHOWN_CHARS of the value."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        return f"<an integer of {value.bit_length()} bits>"
    try:
        text = _REPR.repr(value)
    except Exception:  # noqa: BLE001 - a message must never fail
        text = f"<{type(value).__name__}>"
    text = one_line(text)
    return text if len(text) <= SHOWN_CHARS else text[: SHOWN_CHARS - 3] + "..."


def _unwrap(ann: Any) -> Any:
    """Annotated[X, ...] -> X and Optional[X] -> X."""
    while True:
        origin, args = typing.get_origin(ann), typing.get_args(ann)
        if origin is typing.Annotated:
            ann = args[0]
        elif origin in (typing.Union, types.UnionType):
            members = [a for a in args if a is not type(None)]
            if len(members) != 1:
                return ann
            ann = members[0]
        else:
            return ann


def _field(model: type[BaseModel], part: Any):
    return model.model_fields.get(part) or next(
        (f for f in model.model_fields.values() if f.alias == part), None
    )


def walk_location(loc: tuple, model: type[BaseModel]) -> tuple[tuple[str, ...], type | None]:
    """pydantic's error location as scenario keys, and the model owning its last key.

    Union-member tags ('float', "literal['auto']", ...) appear in a location only right
    after a field whose type is a union, so they are dropped there and nowhere else: a
    user's key named 'float' or 'a[b' is kept.
    """
    keys: list[str] = []
    node: Any = model
    owner: type | None = model
    for part in loc:
        node = _unwrap(node)
        if isinstance(node, type) and issubclass(node, BaseModel):
            owner = node
            field = _field(node, part)
            node = field.annotation if field is not None else None
            keys.append(str(part))
        elif typing.get_origin(node) in (typing.Union, types.UnionType):
            node = None  # a union-member tag, not a key
        elif typing.get_origin(node) is list:
            node = typing.get_args(node)[0] if typing.get_args(node) else None
            keys.append(str(part))
        else:
            node, owner = None, None
            keys.append(str(part))
    return tuple(keys), owner


def _key_text(keys: tuple[str, ...]) -> str:
    text = ".".join(keys) or "scenario"
    return short(text)[1:-1] if len(text) > SHOWN_CHARS else text


def _unknown_key(keys: tuple[str, ...], owner: type | None) -> str:
    names = [f.alias or n for n, f in owner.model_fields.items()] if owner else []
    typo = keys[-1] if keys else ""
    close = difflib.get_close_matches(typo, names, n=1) if len(typo) <= 100 else []
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    allowed = f"; allowed here: {', '.join(names)}" if names else ""
    return f"unknown key '{_key_text(keys)}'{hint}{allowed}"


def _format_error(err: dict, keys: tuple[str, ...], owner, alternatives: list[str]) -> str:
    key = _key_text(keys)
    kind, msg, value = err["type"], err["msg"], err.get("input")
    if len(alternatives) > 1:
        msg = " or ".join(dict.fromkeys(a[0].lower() + a[1:] for a in alternatives))
    if kind == "extra_forbidden":
        return _unknown_key(keys, owner)
    if kind == "missing":
        return f"missing required key '{key}'"
    if kind == "value_error":  # a model's own message: it may quote the value, bound it
        text = msg.removeprefix("Value error, ")
        if isinstance(value, str) and len(value) > SHOWN_CHARS:
            text = text.replace(value, short(value).strip("'\""))
        return text
    if kind == "finite_number":
        return f"{key}: {short(value)} is not allowed: must be a finite number"
    return f"{key}: {short(value)} is not allowed: {msg[0].lower() + msg[1:]}"


def _priority(err: dict) -> tuple:
    # An unknown key first (usually a typo, which also explains a 'missing' sibling), then
    # a missing key, then the rest; shallow before deep.
    order = {"extra_forbidden": 0, "missing": 1}
    return (order.get(err["type"], 2), len(err["loc"]))


def validation_message(exc: ValidationError, model: type[BaseModel]) -> str:
    """One line for the error a user should fix first."""
    errors = sorted(exc.errors(include_url=False), key=_priority)
    first = errors[0]
    keys, owner = walk_location(first["loc"], model)
    same = [e["msg"] for e in errors if walk_location(e["loc"], model)[0] == keys]
    return one_line(_format_error(first, keys, owner, same))
