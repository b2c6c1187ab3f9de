"""Meta-tests: the README documents every scenario key and the two commands."""

from __future__ import annotations

from pathlib import Path

from vivsim.scenario.key_table import BEGIN, END, all_keys, scenario_key_table

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()


def test_key_table_is_current():
    start, stop = README.index(BEGIN), README.index(END) + len(END)
    assert README[start:stop] == scenario_key_table(), "run: python -m vivsim.scenario.key_table"


def test_every_key_is_in_the_readme():
    for key in all_keys():
        assert f"`{key}`" in README, key


def test_two_commands_documented():
    assert "make run" in README and "make test" in README
