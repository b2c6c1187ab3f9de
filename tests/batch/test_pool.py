"""The sweep's pool lends idle cores to the points still running (vivsim.pool.FreeCores):
a point whose thread count the pool chose takes max(1, cores // running) threads while it
runs, and its results are those of a run on a fixed thread count, bit for bit."""

from __future__ import annotations

import multiprocessing

import numba
import numpy as np
import pytest

from vivsim.batch import pool
from vivsim.batch.sweep import run_point
from vivsim.fluid.navier_stokes.model import NavierStokes
from vivsim.output.result_file import Result
from vivsim.scenario import load_text

NS = """\
name: ns-pool
flow: {reynolds: 150}
fluid: {model: navier-stokes, threads: 1, grid: {n_theta: 48, n_r: 24, r_outer: 10}}
structure: {dof: [x, y], mass: 1.571, stiffness: 2.48}
time: {end: 3.0, sample_every: 0.05}
output: {fields_every: 0, checkpoint_every: 0}
"""
two_threads = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2,
                                 reason="numba's thread pool has one thread here")  # fmt: skip


@two_threads
def test_a_point_takes_the_cores_its_neighbours_leave(monkeypatch):
    from vivsim.fluid.navier_stokes import threads

    model = NavierStokes(150.0, n_theta=32, n_r=16, r_outer=8.0, threads=1)
    running = multiprocessing.Value("i", 0)
    with pool.FreeCores(model, running, 2) as share:
        share(0.0, 0)
        assert model.threads == 1  # alone, but below the grid size where threads pay
    monkeypatch.setattr(threads, "THREADS_MIN_CELLS", 0)
    running = multiprocessing.Value("i", 1)  # one other point running
    with pool.FreeCores(model, running, 2) as share:
        assert running.value == 2
        share(0.0, 0)
        assert model.threads == 1  # two points on two cores: one each
        running.value -= 1  # the neighbour ends
        share(0.1, 16)
        assert model.threads == 2
        running.value += 2  # more points than cores: still one thread, never zero
        share(0.2, 32)
        assert model.threads == 1
        running.value -= 2
    assert running.value == 0


@pytest.mark.slow
@two_threads
def test_following_the_free_cores_changes_no_result(tmp_path, monkeypatch):
    """A point run in a 'pool' whose neighbour starts and ends during the run (its thread
    count going 2 -> 1 -> 2) writes the same numbers as one run on one thread."""
    from vivsim.fluid.navier_stokes import threads

    monkeypatch.setattr(threads, "THREADS_MIN_CELLS", 0)  # the tiny grid may take 2
    fixed = run_point(NS, str(tmp_path / "fixed.h5"))
    running = multiprocessing.Value("i", 0)
    monkeypatch.setattr(pool, "POOL_CORES", (running, 2))
    seen = []
    follow = pool.FreeCores.__call__

    def neighbour(self, t, k):  # a neighbour runs for steps 32-95 of this point (of 113)
        if k in (32, 96):
            running.value += 1 if k == 32 else -1
        follow(self, t, k)
        seen.append(self.fluid.threads)

    monkeypatch.setattr(pool.FreeCores, "__call__", neighbour)
    followed = run_point(NS, str(tmp_path / "followed.h5"), follow_cores=True)
    assert fixed.ok and followed.ok and running.value == 0
    assert 1 in seen and seen[0] == 2 and seen[-1] == 2  # it did change its thread count
    a, b = Result(tmp_path / "fixed.h5"), Result(tmp_path / "followed.h5")
    for key in a.timeseries:
        assert np.array_equal(a.timeseries[key], b.timeseries[key], equal_nan=True), key
    assert fixed.summary["y_max"] == followed.summary["y_max"]


def test_outside_a_pool_or_with_its_own_threads_a_point_does_not_follow(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(pool.FreeCores, "__call__", lambda self, t, k: calls.append(k))
    run_point(NS, str(tmp_path / "a.h5"), follow_cores=True)  # POOL_CORES is None here
    monkeypatch.setattr(pool, "POOL_CORES", (multiprocessing.Value("i", 0), 2))
    run_point(NS, str(tmp_path / "b.h5"), follow_cores=False)  # the scenario's own count
    assert calls == []
    assert load_text(NS).scenario.fluid.threads == 1

@pytest.mark.slow

def test_a_navier_stokes_sweep_on_the_pool_equals_one_in_this_process(tmp_path):
    """Three points on two workers (the third runs alone at the end, on the freed core)
    give the points' numbers of a one-process sweep bit for bit."""
    from vivsim.batch.sweep import run_many, sweep_points
    from vivsim.scenario import with_overrides

    base = with_overrides(load_text(NS), **{"fluid.threads": None, "time.end": 2.0})
    points = sweep_points(base, [4.0, 5.0, 6.0])
    pooled = run_many(points, tmp_path / "pool", jobs=2)
    alone = run_many(points, tmp_path / "alone", jobs=1)
    assert all(r.ok and not r.reused for r in pooled + alone)
    for a, b in zip(pooled, alone):
        np.testing.assert_array_equal(Result(a.path)["y"], Result(b.path)["y"])
