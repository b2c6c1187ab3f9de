"""Issue 12, items 3, 5, 6 and 7: hostile or odd scenario text is one exit-2 line, fast.

3 billion-laughs aliases and huge files fail fast with bounded memory;
5 Rich markup and emoji codes in user text are printed literally;
6 unknown keys named like pydantic's union tags ('float', 'a[b') and typos are reported;
7 overflowing and degenerate numbers are refused with the key, the value and the limit.
"""

from __future__ import annotations

import pytest
from conftest import WAKE_FREE

from vivsim.cli import app
from vivsim.common.errors import ScenarioError
from vivsim.scenario import load, load_text

pytestmark = pytest.mark.reliability


def _laughs(target: str, levels: int = 9, width: int = 9) -> str:
    """A scenario whose `target` value is `width ** levels` strings through YAML aliases."""
    lines = ['a0: &a0 "lol"']
    for k in range(1, levels + 1):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * width) + "]")
    body = WAKE_FREE
    if target == "flow.reynolds":
        body = body.replace("{reynolds: 150}", f"{{reynolds: *a{levels}}}")
    elif target == "name":
        body = body.replace("name: wake-free", f"name: *a{levels}")
    else:
        body += f"description: *a{levels}\n"
    return "x-anchors:\n" + "".join(f"  {line}\n" for line in lines) + body


def one_line_error(runner, path, *args, command="validate"):
    result = runner.invoke(app, [command, str(path), *args])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.output, result.output
    return lines[0]


@pytest.mark.parametrize("target", ["flow.reynolds", "name", "description"])
def test_billion_laughs_fails_fast(runner, write_scenario, target):
    path = write_scenario(_laughs(target))
    message = one_line_error(runner, path)
    # refused by the count of values before expansion (deterministic; no wall-clock assert)
    assert "alias" in message and "100,000" in message


def test_a_self_referring_alias_is_refused():
    with pytest.raises(ScenarioError, match="refers to itself"):
        load_text(WAKE_FREE + "description: &d [*d]\n")


def test_a_few_aliases_are_fine():
    text = WAKE_FREE.replace("{reynolds: 150}", "{reynolds: &re 150}") + "description: *re\n"
    with pytest.raises(ScenarioError, match="description"):  # a number is no description
        load_text(text)
    assert load_text(WAKE_FREE.replace("{reynolds: 150}", "&f {reynolds: 150}")).scenario


def test_a_huge_file_fails_fast(tmp_path):
    path = tmp_path / "huge.yaml"
    path.write_text(WAKE_FREE + "description: " + "x" * 5_000_000 + "\n")
    with pytest.raises(ScenarioError, match="characters long"):  # refused before parsing
        load(path)


def test_a_long_bad_value_is_shown_short():
    with pytest.raises(ScenarioError) as err:
        load_text(WAKE_FREE.replace("name: wake-free", "name: [" + "1, " * 200_000 + "1]"))
    assert len(str(err.value)) < 300
    with pytest.raises(ScenarioError) as err:
        load_text(WAKE_FREE.replace("{reynolds: 150}", "{reynolds: '" + "9" * 900_000 + "'}"))
    assert len(str(err.value)) < 300


# ------------------------------------------------------------------ 5: markup


def test_markup_in_a_name_is_printed_literally(runner, write_scenario):
    message = one_line_error(runner, write_scenario(WAKE_FREE.replace("name: wake-free",
                                                                      'name: "[/x]"')))  # fmt: skip
    assert "'[/x]'" in message
    message = one_line_error(runner, write_scenario(WAKE_FREE + '"[bold]k:smile:": 1\n'))
    assert "[bold]k:smile:" in message


def test_repeated_dof_message_shows_the_allowed_lists(runner, write_scenario):
    message = one_line_error(runner, write_scenario(WAKE_FREE.replace("[x, y]", "[y, y]")))
    assert "allowed: [x, y], [y], []" in message


def test_markup_in_an_output_path_is_printed_literally(runner, write_scenario, tmp_path):
    path = write_scenario(WAKE_FREE.replace("end: 40.0", "end: 2.0"))
    out = tmp_path / "m[/x]" / "r.h5"
    result = runner.invoke(app, ["run", str(path), "--out", str(out), "-q"])
    assert result.exit_code == 0, result.output
    assert f"wrote {out}" in result.output and out.exists()
    result = runner.invoke(app, ["plot", str(out), "--out", str(tmp_path / "p[/b]")])
    assert result.exit_code == 0, result.output
    assert str(tmp_path / "p[/b]") in result.output


# ------------------------------------------------------------------ 6: unknown keys


@pytest.mark.parametrize("key", ["float", "int", "str", "bool", "list", "dict", "none",
                                 "constrained-float", "a[b", "literal['auto']"])  # fmt: skip
def test_unknown_top_level_keys_named_like_union_tags(runner, write_scenario, key):
    message = one_line_error(runner, write_scenario(WAKE_FREE + f'"{key}": 1\n'))
    assert message.startswith(f"error: unknown key '{key}'"), message


def test_nested_unknown_key_names_its_section(runner, write_scenario):
    text = WAKE_FREE.replace("{reynolds: 150}", "{reynolds: 150, int: 2}")
    message = one_line_error(runner, write_scenario(text))
    assert "unknown key 'flow.int'" in message and "did you mean 'flow'" not in message


def test_a_typo_is_reported_with_its_correction(runner, write_scenario):
    text = WAKE_FREE.replace("{reynolds: 150}", "{reynlods: 150}")
    message = one_line_error(runner, write_scenario(text))
    assert "unknown key 'flow.reynlods'" in message and "did you mean 'reynolds'" in message


def test_union_tags_are_still_dropped_from_real_keys(runner, write_scenario):
    text = WAKE_FREE.replace("model: wake-oscillator", "model: wake-oscillator, dt: fast")
    message = one_line_error(runner, write_scenario(text))
    assert message.startswith("error: fluid.dt: 'fast' is not allowed"), message


# ------------------------------------------------------------------ 7: extreme numbers

EXTREME = [
    ("frequency_ratio", "stiffness: 2.48}", "stiffness: 2.48, frequency_ratio: 1.0e+200}",
     "structure.frequency_ratio"),
    ("tiny dt", "model: wake-oscillator", "model: wake-oscillator, dt: 1.0e-308", "fluid.dt"),
    ("mass and stiffness", "mass: 1.571, stiffness: 2.48", "mass: 1.0e+308, stiffness: 1.0e-308",
     "structure: mass = 1e+308, stiffness = 1e-308"),
    ("mass ratio", "mass: 1.571", "mass_ratio: 1.0e-300", "structure.mass_ratio"),
    ("reduced velocity", "stiffness: 2.48", "reduced_velocity: 1.0e-300",
     "structure.reduced_velocity"),
    ("huge mass", "mass: 1.571", "mass: 1.0e+308", "structure: mass = 1e+308"),
    ("huge mass ratio", "mass: 1.571", "mass_ratio: 1.0e+12", "structure.mass_ratio"),
    ("n_theta 2**62", "model: wake-oscillator", f"grid: {{n_theta: {2**62}}}", "fluid.grid"),
    ("r_outer", "model: wake-oscillator", "grid: {r_outer: 1.0e+308}", "fluid.grid.r_outer"),
    ("checkpoint interval", "checkpoint_every: 10.0", "checkpoint_every: 1.0e+308",
     "output.checkpoint_every"),
    ("uncertainty after the end", "time: {end: 40.0}", "time: {end: 40.0}\nuncertainty: "
     "{start: 300}", "uncertainty.start"),
]  # fmt: skip


@pytest.mark.parametrize("label,old,new,needle", EXTREME, ids=[e[0] for e in EXTREME])
def test_extreme_numbers_are_one_exit_2_line(runner, write_scenario, tmp_path, label, old, new,
                                             needle):
    assert old in WAKE_FREE
    path = write_scenario(WAKE_FREE.replace(old, new))
    assert needle in one_line_error(runner, path)
    out = tmp_path / "out"
    assert needle in one_line_error(runner, path, "--out", str(out), command="run")
    assert not out.exists()


def test_yaml_12_exponent_floats_are_numbers():
    s = load_text(WAKE_FREE.replace("mass: 1.571", "mass: 1571e-3")).scenario
    assert s.structure.mass == 1.571
    assert load_text(WAKE_FREE.replace("end: 40.0", "end: 4e1")).scenario.time.end == 40.0
