"""Conveniences of the command line (issue 15): help, --version, --set, --json, several
scenarios, packaged scenarios, init, the sweep's announcement, progress off a terminal."""

from __future__ import annotations

import filecmp
import io
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import ROOT, WAKE_FREE

from vivsim._version import __version__
from vivsim.cli import app
from vivsim.scenario import packaged as examples
from vivsim.simulation.progress import CountLines, RunLines


@pytest.mark.parametrize("command", ["run", "validate", "sweep", "report", "plot", "init"])
def test_help_names_arguments_and_flags_plainly(runner, command):
    result = runner.invoke(app, [command, "-h"], env={"COLUMNS": "100"})
    assert result.exit_code == 0, result.output
    text = result.output
    assert "<bool>" not in text and not re.search(r"\{[a-z_]+\}", text), text
    assert "SPEC" not in text
    if command == "run":
        assert "SCENARIOS..." in text and "--set" in text and "--json" in text


def test_version_and_completion(runner):
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0 and result.output.strip() == f"vivsim {__version__}"
    result = runner.invoke(app, ["--help"])
    assert "--install-completion" in result.output and "scenarios" in result.output


def test_set_overrides_are_yaml_values_and_checked(runner):
    result = runner.invoke(app, ["validate", "demo", "--set", "time.end=150", "--set",
                                 "structure.dof=[y]", "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["scenario"]["time"]["end"] == 150 and data["scenario"]["structure"]["dof"] == ["y"]
    assert data["estimate"]["steps"] > 0 and data["ok"] is True
    for bad, words in [("time.end", "KEY=VALUE"), ("=3", "KEY=VALUE"),
                       ("flow.reynlods=3", "did you mean"), ("flow.reynolds.x=1", "is a value"),
                       ("time.end=[1", "YAML"), ("time.end=-4", "time.end")]:  # fmt: skip
        result = runner.invoke(app, ["validate", "demo", "--set", bad])
        assert result.exit_code == 2, (bad, result.output)
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and words in lines[0] and "Traceback" not in result.output, bad


def test_run_several_scenarios_with_json_lines(runner, write_scenario, tmp_path):
    a = write_scenario(WAKE_FREE.replace("end: 40.0", "end: 5.0"), "a.yaml")
    b = write_scenario(WAKE_FREE.replace("name: wake-free", "name: wake-b"), "b.yaml")
    args = ["run", str(a), str(b), "--out", str(tmp_path / "res"), "--set", "time.end=4", "-q"]
    result = runner.invoke(app, [*args, "--json"])
    assert result.exit_code == 0, result.output
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert [r["name"] for r in rows] == ["wake-free", "wake-b"]
    assert all(Path(r["path"]).exists() and not r["reused"] for r in rows)
    assert rows[0]["summary"]["y_max"] >= 0 and "f_y/f_n" in rows[0]["summary"]
    again = runner.invoke(app, [*args, "--json"])
    assert [json.loads(x)["reused"] for x in again.stdout.splitlines()] == [True, True]
    bad = runner.invoke(app, ["run", str(a), str(b), "--out", str(tmp_path / "x.h5")])
    assert bad.exit_code == 2 and "several scenarios" in bad.output

@pytest.mark.slow

def test_piped_run_prints_plain_progress_lines(write_scenario, tmp_path):
    scenario = write_scenario(WAKE_FREE.replace("end: 40.0", "end: 400.0"))
    log = tmp_path / "log.txt"
    env = {**os.environ, "VIVSIM_PROGRESS_EVERY": "0.2"}
    with open(log, "w") as f:  # stdout and stderr both to a file, as nohup or SLURM do
        done = subprocess.run([sys.executable, "-m", "vivsim.cli", "run", str(scenario), "--out",
                               str(tmp_path / "r.h5")], stdout=f, stderr=subprocess.STDOUT,
                              env=env, timeout=300)  # fmt: skip
    text = log.read_text()
    assert done.returncode == 0, text
    lines = [ln for ln in text.splitlines() if ln.startswith("run wake-free: t = ")]
    assert len(lines) >= 2, text
    assert any(re.search(r"steps/s, elapsed .*, ETA ", ln) for ln in lines), lines
    assert lines[-1].endswith("(done)") and "t = 400.0 / 400 s (100 %)" in lines[-1]
    assert "\x1b[" not in text  # no terminal control codes in a log


def test_progress_lines_of_runs_and_counts():
    out = io.StringIO()
    lines = RunLines("run x", 100.0, out, every=0.0)
    lines(0.0, 0)
    lines(50.0, 1000)
    lines.close()
    text = out.getvalue().splitlines()
    assert text[0].startswith("run x: t = 0.0 / 100 s (0 %)")
    assert "(50 %)" in text[1] and "steps/s" in text[1] and "ETA" in text[1]
    out = io.StringIO()
    count = CountLines("sweep", "points", 4, out, every=60.0)
    count(1, 4)
    count(4, 4)
    count.close()
    first, last = out.getvalue().splitlines()
    assert first.startswith("sweep: 1/4 points done, elapsed") and "ETA" in first
    assert last.startswith("sweep: 4/4 points done")
    out = io.StringIO()  # reused runs (skip) are no rate: no ETA until a run is made
    count = CountLines("calibrate", "runs", 40, out, every=60.0)
    count.skip(35)
    count(35, 40)
    time.sleep(0.3)
    count(36, 40)
    count.close()
    reused, made = out.getvalue().splitlines()
    assert "35/40 runs done" in reused and "ETA" not in reused
    eta = re.search(r"ETA (\d+) s", made)  # 1 run made in >= 0.3 s, 4 to go: >= 1.2 s
    assert eta and int(eta.group(1)) >= 1, made  # (the 36 counted as made: 0 s)


def test_packaged_scenarios_are_the_repository_scenarios():
    repo = sorted(str(p.relative_to(ROOT / "scenarios")) for p in
                  (ROOT / "scenarios").rglob("*.yaml"))  # fmt: skip
    packaged = sorted(str(p.relative_to(examples.directory())) for p in
                      examples.directory().rglob("*.yaml"))  # fmt: skip
    assert repo == packaged, "run 'make scenarios' to refresh vivsim/data/scenarios"
    for rel in repo:
        assert filecmp.cmp(ROOT / "scenarios" / rel, examples.directory() / rel, shallow=False), (
            f"{rel} differs: run 'make scenarios'"
        )


def test_scenarios_lists_and_init_copies(runner, tmp_path):
    result = runner.invoke(app, ["scenarios"])
    assert result.exit_code == 0
    for name in ("demo", "ns-demo", "validation-sweep-base", "paper-nn-composite-uncertain",
                 "wake/wake-smc"):  # fmt: skip
        assert re.search(rf"^{re.escape(name)}\s", result.output, flags=re.M), name
    result = runner.invoke(app, ["init", "ns-demo", str(tmp_path / "here")])
    assert result.exit_code == 0, result.output
    copied = tmp_path / "here" / "ns-demo.yaml"
    assert copied.read_text() == (ROOT / "scenarios" / "ns-demo.yaml").read_text()
    again = runner.invoke(app, ["init", "ns-demo", str(tmp_path / "here")])
    assert again.exit_code == 2 and "--force" in again.output
    assert runner.invoke(app, ["init", "ns-demo", str(tmp_path / "here"), "--force"]).exit_code == 0
    missing = runner.invoke(app, ["init", "nope"])
    assert missing.exit_code == 2 and "packaged: " in missing.output and "demo" in missing.output


def test_sweep_announces_base_model_points_and_cost(runner, tmp_path):
    result = runner.invoke(app, ["sweep", "--ur", "4:5", "--base", "wake/wake-free", "--end",
                                 "20", "--jobs", "1", "--out", str(tmp_path / "sw"), "-q"])
    assert result.exit_code == 0, result.output
    head = result.output.splitlines()[0]
    assert head.startswith("sweep: base wake/wake-free") and "wake-oscillator" in head
    assert "3 points" in head and "estimated wall time" in head and "m* = " in head
    assert (tmp_path / "sw" / "sweep.png").exists() and (tmp_path / "sw" / "sweep.pdf").exists()


def test_sweep_default_base_is_the_packaged_validation_case(runner, tmp_path):
    from vivsim.batch.sweep import parse_range, sweep_points
    from vivsim.cli.sweep_table import announce
    from vivsim.scenario import load

    assert "validation-sweep-base" in runner.invoke(app, ["sweep", "-h"]).output
    base = load(examples.resolve(examples.SWEEP_BASE))
    text = announce(examples.SWEEP_BASE, base, sweep_points(base, parse_range("3:9")), 2, None,
                    tmp_path)  # fmt: skip
    assert "navier-stokes" in text and "m* = 2.56" in text and "13 points" in text
