"""Issue 12, items 1 and 4: no run's file is another run's file, whatever the names; every
sweep point has its own name and file."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import pytest
from conftest import WAKE_FREE

from vivsim.batch.sweep import parse_range, run_many, sweep_points
from vivsim.cli import app
from vivsim.common.errors import ScenarioError
from vivsim.output.lock import lock_path
from vivsim.output.result_file import Result, checkpoint_path, partial_path
from vivsim.scenario import load_text
from vivsim.simulation import runner

pytestmark = pytest.mark.reliability

TRICKY = ["x", "x.partial", "x.h5", "x.checkpoint", "x.lock", "x.h5.partial", "x.partial.h5",
          "x.checkpoint.npz", "x.h5.lock", "x.h5.checkpoint", "x.tmp1", "x.h5.checkpoint.tmp1",
          "x.lock.h5", "x.h5.h5"]  # fmt: skip


def _files_of(final: Path) -> dict[str, Path]:
    ckpt = checkpoint_path(final)
    return {"final": final, "partial": partial_path(final), "checkpoint": ckpt,
            "checkpoint tmp": ckpt.with_name(ckpt.name + f".tmp{os.getpid()}"),
            "lock": lock_path(final)}  # fmt: skip


def test_no_name_maps_onto_another_runs_temporary_checkpoint_or_lock(tmp_path):
    seen: dict[Path, str] = {}
    for name in TRICKY:
        loaded = load_text(WAKE_FREE.replace("name: wake-free", f"name: {name}"))
        for kind, path in _files_of(runner.default_output(loaded, tmp_path)).items():
            assert path not in seen, f"{name}'s {kind} is {seen[path]}"
            seen[path] = f"{name}'s {kind}"
            if kind != "final":
                assert not path.name.endswith(".h5"), path  # a final name always does


def test_run_named_x_partial_during_run_x_leaves_both_results_intact(tmp_path):
    """The bug: run 'x.partial' renamed its result onto x's in-progress file."""
    short = WAKE_FREE.replace("end: 40.0", "end: 3.0")
    x = load_text(short.replace("name: wake-free", "name: x"))
    other = load_text(short.replace("name: wake-free", "name: x.partial")
                      .replace("mass: 1.571", "mass: 3.0"))  # fmt: skip
    state = {"done": False}

    def progress(t, k):  # midway through x, run the other scenario into the same folder
        if t > 1.0 and not state["done"]:
            state["done"] = True
            runner.run(other, out=tmp_path)

    path, _, _ = runner.run(x, out=tmp_path, progress=progress)
    assert state["done"]
    a, b = Result(path), Result(tmp_path / "x.partial.h5")
    assert a.attrs["name"] == "x" and b.attrs["name"] == "x.partial"
    assert a.attrs["scenario_hash"] == x.content_hash
    assert b.attrs["scenario_hash"] == other.content_hash
    assert len(a["t"]) == len(b["t"]) == 61
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.h5", "x.partial.h5"]


def test_point_names_are_distinct_at_any_step():
    from vivsim.batch.sweep import point_names

    assert point_names("b", [4.0, 4.5]) == ["b-ur04.00", "b-ur04.50"]  # the report's names
    assert point_names("b", [3.0, 3.005]) == ["b-ur03.000", "b-ur03.005"]
    assert len(set(point_names("b", parse_range("3:3.0001:0.00001")))) == 11
    with pytest.raises(ScenarioError, match="--ur"):
        point_names("b", [3.0, 3.0])
    # bisection points (calibrate --refine) named in separate calls never share a file
    assert point_names("b", [7.84375]) + point_names("b", [7.8359375]) == [
        "b-ur07.84375", "b-ur07.8359375"]
    assert point_names("b", [7.8125]) == ["b-ur07.81"]  # four decimals: the older runs' names
    names = [p.scenario.name for p in sweep_points(load_text(WAKE_FREE), [3.0, 3.005])]
    assert names == ["wake-free-ur03.000", "wake-free-ur03.005"]


def test_a_range_whose_points_coincide_is_refused():
    with pytest.raises(ScenarioError, match="coincide"):
        parse_range("3:3.0000000001:1e-11")


def test_two_points_writing_one_file_are_refused_before_running(tmp_path):
    points = sweep_points(load_text(WAKE_FREE), [4.0, 5.0])
    with pytest.raises(ScenarioError, match="same file"):
        run_many([points[0], points[0]], tmp_path / "sw", jobs=1)
    assert not any((tmp_path / "sw").iterdir())


def test_cli_sweep_with_a_fine_step_writes_one_file_per_point(runner, write_scenario, tmp_path):
    base = write_scenario(WAKE_FREE.replace("end: 40.0", "end: 2.0"))
    out = tmp_path / "sw"
    result = runner.invoke(app, ["sweep", "--ur", "3:3.005:0.005", "--base", str(base), "--out",
                                 str(out), "--jobs", "1", "-q"])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.glob("*.h5")) == ["wake-free-ur03.000.h5",
                                                       "wake-free-ur03.005.h5"]  # fmt: skip
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert [r["ur"] for r in rows] == ["3", "3.005"] and all(r["status"] == "ok" for r in rows)
    urs = [Result(p).attrs["derived"] for p in sorted(out.glob("*.h5"))]
    assert urs[0] != urs[1]
