"""`--set` and scenario files accept and refuse the same values (issue 29, item 8): a
value given as `--set KEY=VALUE` is read by the files' own bounded loader, so it gets the
same number syntax, the same limits and the same refusals as the same text in a file."""

from __future__ import annotations

import pytest
from conftest import WAKE_FREE
from hypothesis import example, given, settings
from hypothesis import strategies as st

from vivsim.cli.common import parse_sets
from vivsim.common.errors import ScenarioError
from vivsim.scenario import load_text, with_overrides

pytestmark = pytest.mark.reliability

NUMBERS = st.sampled_from(["40", "1e3", "1.5e1", "2.5E+1", "+7", "-3", ".5", "1_000", "0x10",
                           "0o17", "1e-3", ".inf", "-.inf", ".nan", "0", "30.", "12e0"])
WORDS = st.sampled_from(["true", "false", "null", "~", "yes", "no", "on", "'40'", '"1e3"',
                         "abc", "'a b'", "2026-01-01", "12:30", "[]", "{}"])  # fmt: skip
SCALARS = NUMBERS | WORDS
SNIPPETS = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=3).map(
    lambda xs: "[" + ", ".join(xs) + "]") | st.dictionaries(
    st.sampled_from(["end", "a", "sample_every"]), inner, max_size=2).map(
    lambda d: "{" + ", ".join(f"{k}: {v}" for k, v in d.items()) + "}"), max_leaves=5)
#: a key and the scenario line that gives it in the file, VALUE where the snippet goes
KEYS = {
    "time.end": ("time: {end: 40.0}", "time: {end: VALUE}"),
    "structure.damping_ratio": ("structure: {dof: [x, y], mass: 1.571, stiffness: 2.48}",
                                "structure: {dof: [x, y], mass: 1.571, stiffness: 2.48, "
                                "damping_ratio: VALUE}"),
    "description": ("name: wake-free", "name: wake-free\ndescription: VALUE"),
}


def _outcome(make):
    try:
        return ("ok", make().scenario.model_dump(by_alias=True))
    except ScenarioError:
        return ("refused", None)


@settings(max_examples=150)
@given(key=st.sampled_from(sorted(KEYS)), snippet=SNIPPETS)
@example(key="time.end", snippet="1e3")  # YAML 1.2's exponent float: refused by --set before
@example(key="structure.damping_ratio", snippet="5e-2")
@example(key="description", snippet="{a: 1, a: 2}")
def test_set_and_a_file_accept_and_refuse_the_same_values(key, snippet):
    line, template = KEYS[key]
    in_file = _outcome(lambda: load_text(WAKE_FREE.replace(line, template.replace("VALUE",
                                                                                   snippet))))
    by_set = _outcome(lambda: with_overrides(load_text(WAKE_FREE),
                                             parse_sets([f"{key}={snippet}"])))  # fmt: skip
    assert by_set == in_file, (key, snippet)


def test_an_alias_bomb_through_set_is_refused_at_once():
    bomb = "&a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"
    value = "[" + ", ".join(["*a"] * 10) + "]"
    text = "{x: " + bomb + ", y: [" + ", ".join([value] * 2000) + "]}"
    with pytest.raises(ScenarioError, match="expands to more than"):
        parse_sets([f"controller.options={text}"])


def test_exponent_numbers_and_duplicates_are_read_as_in_files():
    assert parse_sets(["time.end=1e3"]) == {"time.end": 1000.0}
    with pytest.raises(ScenarioError, match="duplicate key"):
        parse_sets(["controller.gains={k_C: 1.0, k_C: 2.0}"])
    with pytest.raises(ScenarioError, match="given twice"):
        parse_sets(["time.end=5", "time.end=6"])
