"""Meta-tests: docs/scenarios.md documents every scenario key (its generated table is
current) and the README the two commands."""

from __future__ import annotations

from pathlib import Path

from vivsim.scenario.key_table import BEGIN, END, all_keys, scenario_key_table

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = (ROOT / "docs" / "scenarios.md").read_text(encoding="utf-8")
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_key_table_is_current():
    start, stop = SCENARIOS.index(BEGIN), SCENARIOS.index(END) + len(END)
    assert SCENARIOS[start:stop] == scenario_key_table(), (
        "paste the output of: python -m vivsim.scenario.key_table into docs/scenarios.md")


def test_every_key_is_in_the_scenarios_page():
    for key in all_keys():
        assert f"`{key}`" in SCENARIOS, key


def test_two_commands_documented():
    assert "make run" in README and "make test" in README
