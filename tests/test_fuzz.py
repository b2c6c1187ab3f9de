"""Fuzzing the scenario loader: random YAML documents and mutations of valid scenarios
never raise anything but ScenarioError, and the CLI never exits other than 0 or 2."""

from __future__ import annotations

import math

import yaml
from conftest import WAKE_NN
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vivsim.cli import app
from vivsim.docs import all_keys
from vivsim.errors import ScenarioError
from vivsim.scenario import load_text, parse_yaml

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
