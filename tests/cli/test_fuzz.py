"""Fuzzing the scenario loader: random YAML documents and mutations of valid scenarios
never raise anything but ScenarioError, and the CLI never exits other than 0 or 2."""

from __future__ import annotations

import math

import pytest
import yaml
from conftest import WAKE_NN
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vivsim.cli import app
from vivsim.common.errors import ScenarioError
from vivsim.scenario import load_text, parse_yaml
from vivsim.scenario.key_table import all_keys

pytestmark = pytest.mark.reliability

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=20),
    st.sampled_from([0, -1, 1e-300, 1e300, "auto", "nn-composite", "x", "y", [], {}]),
)  # fmt: skip
documents = st.recursive(
    scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.dictionaries(st.one_of(st.text(max_size=12), st.sampled_from(all_keys())), children,
                        max_size=5),
    ),
    max_leaves=25,
)


def loads_or_scenario_error(text: str) -> None:
    try:
        load_text(text)
    except ScenarioError as exc:
        assert str(exc) and "\n" not in str(exc)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents)
def test_random_documents(doc):
    try:
        text = yaml.safe_dump(doc, allow_unicode=True)
    except (yaml.YAMLError, RecursionError):
        return
    loads_or_scenario_error(text)


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=200))
def test_random_text(text):
    loads_or_scenario_error(text)


def test_deep_nesting():
    loads_or_scenario_error("a: " + "[" * 5000 + "]" * 5000)
    loads_or_scenario_error("{a: " * 3000 + "1" + "}" * 3000)


VALID = parse_yaml(WAKE_NN)


def _paths(node, prefix=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))


PATHS = list(_paths(VALID))


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(PATHS), documents)
def test_mutations_of_a_valid_scenario(path, value):
    doc = yaml.safe_load(WAKE_NN)
    node = doc
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    loads_or_scenario_error(yaml.safe_dump(doc))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(PATHS), scalars)
def test_cli_validate_exits_0_or_2(runner, tmp_path, path, value):
    if isinstance(value, float) and math.isfinite(value) and abs(value) > 1e6:
        value = 1e6  # a valid but huge end would only make validate slow, not wrong
    doc = yaml.safe_load(WAKE_NN)
    node = doc
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    p = tmp_path / "fuzz.yaml"
    p.write_text(yaml.safe_dump(doc))
    result = runner.invoke(app, ["validate", str(p)])
    assert result.exit_code in (0, 2), result.output
    assert "Traceback" not in result.output


# ------------------------------------------------------------------ issue 12's classes
# aliases, huge values, keys named like pydantic's union tags, Rich markup, extreme floats

BUILTIN_KEYS = ["float", "int", "str", "bool", "list", "dict", "none", "constrained-float",
                "literal['auto']", "a[b", "[/x]", "[bold]", ":smile:", "0"]  # fmt: skip
markup = st.text(alphabet="[]/:\\ab x=#", min_size=1, max_size=16)
extreme = st.one_of(
    st.sampled_from([5e-324, 1e-308, 1e-300, 1e-200, 1e200, 1e300, 1e308, -1e308, 2.0**62,
                     1.7976931348623157e308, -5e-324]),
    st.integers(min_value=2**60, max_value=2**70),
)  # fmt: skip


def _with(path, value, text=WAKE_NN):
    doc = yaml.safe_load(text)
    node = doc
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    return doc


def _validate_line(runner, tmp_path, text: str) -> str:
    p = tmp_path / "fuzz.yaml"
    p.write_text(text)
    result = runner.invoke(app, ["validate", str(p)])
    assert result.exit_code in (0, 2), result.output
    assert "Traceback" not in result.output
    if result.exit_code == 2:
        assert len(result.output.strip().splitlines()) == 1, result.output
    return result.output


FIXTURES = [HealthCheck.function_scoped_fixture, HealthCheck.too_slow]


@settings(max_examples=60, deadline=None, suppress_health_check=FIXTURES)
@given(st.sampled_from(PATHS), extreme)
def test_extreme_numbers_validate_to_0_or_one_line(runner, tmp_path, path, value):
    _validate_line(runner, tmp_path, yaml.safe_dump(_with(path, value)))


def _node(path):
    node = VALID
    for part in path:
        node = node[part]
    return node


@settings(max_examples=60, deadline=None, suppress_health_check=FIXTURES)
@given(st.sampled_from([()] + [p for p in PATHS if isinstance(_node(p), dict)]),
       st.one_of(st.sampled_from(BUILTIN_KEYS), markup), scalars)
def test_builtin_named_and_markup_keys_are_reported_literally(runner, tmp_path, path, key,
                                                              value):
    doc = yaml.safe_load(WAKE_NN)
    node = doc
    for part in path:
        node = node[part]
    if key in node:
        return
    node[key] = value
    out = _validate_line(runner, tmp_path, yaml.safe_dump(doc, allow_unicode=True))
    if "unknown key" in out:
        shown = f"'{'.'.join(map(str, (*path, key)))}'"
        assert " ".join(shown.split()) in " ".join(out.split()), out  # both whitespace-folded


@settings(max_examples=40, deadline=None, suppress_health_check=FIXTURES)
@given(st.sampled_from(["name", "description"]), markup)
def test_markup_in_values_is_printed_literally(runner, tmp_path, key, text):
    out = _validate_line(runner, tmp_path, yaml.safe_dump(_with((key,), text)))
    if key == "name" and "is not allowed" in out:
        assert repr(text) in out or "..." in out


def _aliased(path, levels: int, width: int) -> str:
    anchors = ['a0: &a0 "lol"'] + [
        f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * width) + "]" for k in range(1, levels + 1)
    ]
    doc = _with(path, "ALIAS")
    body = yaml.safe_dump(doc).replace("ALIAS", f"*a{levels}")
    return "x:\n" + "".join(f"  {a}\n" for a in anchors) + body


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(PATHS), st.integers(1, 12), st.integers(1, 12))
def test_aliases_fail_fast(path, levels, width):
    loads_or_scenario_error(_aliased(path, levels, width))  # bounded by the value count


@settings(max_examples=15, deadline=None)
@given(st.sampled_from(PATHS), st.one_of(
    st.integers(1, 900_000).map(lambda n: "x" * n),
    st.integers(1, 50_000).map(lambda n: list(range(n))),
    st.integers(1, 4000).map(lambda n: int("9" * n)),
))  # fmt: skip
def test_huge_values_give_a_short_message(path, value):
    try:
        text = yaml.safe_dump(_with(path, value), width=10**9)
    except ValueError:  # an integer beyond Python's 4300-digit str limit
        return
    try:
        load_text(text)
    except ScenarioError as exc:
        assert len(str(exc)) < 500 and "\n" not in str(exc)


RUN_BASE = WAKE_NN.replace("end: 60.0", "end: 1.0").replace("start: 30.0", "start: 0.2")
RUN_BASE = RUN_BASE.replace("start: 35.0", "start: 0.5").replace("checkpoint_every: 10.0",
                                                                 "checkpoint_every: 0.5")
RUN_PATHS = [p for p in _paths(parse_yaml(RUN_BASE)) if p[0] != "name"]


@settings(max_examples=12, deadline=None, suppress_health_check=FIXTURES)
@given(st.sampled_from(RUN_PATHS), extreme)
def test_runs_with_extreme_numbers_exit_0_1_or_2(runner, tmp_path, path, value):
    p = tmp_path / "run.yaml"
    p.write_text(yaml.safe_dump(_with(path, value, RUN_BASE)))
    result = runner.invoke(app, ["run", str(p), "--out", str(tmp_path / "r.h5"), "--force", "-q"])
    assert result.exit_code in (0, 1, 2), result.output
    assert "Traceback" not in result.output and "internal error" not in result.output
    if result.exit_code:  # one line, after the scenario's physics warnings (one line each)
        lines = result.output.strip().splitlines()
        assert len([x for x in lines if not x.startswith("warning: ")]) == 1, result.output
