"""`vivsim sweep` on the wake oscillator: process pool and a Dask LocalCluster agree exactly;
completed points are reused; a failed point is recorded and the others go on."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from conftest import WAKE_FREE

from vivsim.batch.sweep import parse_range, run_many, sweep_points
from vivsim.cli import app
from vivsim.common.errors import ScenarioError
from vivsim.output.result_file import Result
from vivsim.scenario import load_text

BASE = WAKE_FREE.replace("end: 40.0", "end: 30.0")


def test_parse_range():
    assert parse_range("3:9") == [3.0 + 0.5 * k for k in range(13)]
    assert parse_range("3:9:2") == [3.0, 5.0, 7.0, 9.0]
    assert parse_range("5") == [5.0]
    assert parse_range("7.25, 3:5:1,4,3.5") == [3.0, 3.5, 4.0, 5.0, 7.25]  # merged, sorted
    for bad in ("a:b", "9:3", "3:9:0", "0:2", "1:2:3:4", "1:1e9:1e-3", "3:9,", "3:9,x",
                "1:500:1,600:1100:1"):
        with pytest.raises(ScenarioError, match="--ur"):
            parse_range(bad)


def test_points_override_reduced_velocity_only():
    points = sweep_points(load_text(BASE), [4.0, 6.0])
    assert [p.scenario.structure.reduced_velocity for p in points] == [4.0, 6.0]
    assert all(p.scenario.structure.mass == 1.571 for p in points)
    assert points[0].scenario.name == "wake-free-ur04.00"


@pytest.mark.slow
def test_process_pool_and_local_cluster_agree(tmp_path):
    import distributed  # the cluster extra, installed by make test: fail, never skip
    points = sweep_points(load_text(BASE), [4.0, 5.0, 6.0])
    pool = run_many(points, tmp_path / "pool", jobs=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        dask = run_many(points, tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert all(r.ok for r in pool + dask)
    for a, b in zip(pool, dask):
        ya, yb = Result(a.path)["y"], Result(b.path)["y"]
        np.testing.assert_array_equal(ya, yb)
    again = run_many(points, tmp_path / "pool", jobs=1)  # reuse is each point's own check
    assert all(r.reused for r in again)


def test_cli_sweep_writes_csv_png_and_records_a_failure(runner, write_scenario, tmp_path):
    # Ur = 0.1 with dt = 0.2 s and one RK4 step: the structure (f_n = 10 Hz, w dt = 12.6, far
    # above RK4's limit 2.8) diverges; Ur = 5.1 is well resolved.
    text = BASE.replace("model: wake-oscillator", "model: wake-oscillator, dt: 0.2")
    text = text.replace("time: {", "time: {sample_every: 0.2, ")
    base = write_scenario(text.replace("structure: {", "structure: {substeps: 1, "))
    out = tmp_path / "sw"
    result = runner.invoke(app, ["sweep", "--ur", "0.1:5.1:5", "--base", str(base), "--out",
                                 str(out), "--jobs", "1", "-q"])
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert [r["status"] for r in rows] == ["failed", "ok"], rows
    assert "diverged" in rows[0]["error"]
    assert (out / "sweep.png").stat().st_size > 10_000
