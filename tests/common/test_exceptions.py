"""vivsim's exceptions cross a process pool whole: a worker's divergence reaches the
parent as the same DivergenceError, with its time, step and CFL."""

from __future__ import annotations

import pickle
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import pytest

from vivsim.common.errors import DivergenceError, ScenarioError


def _diverge():
    raise DivergenceError("diverged at t = 3 s", t=3.0, step=120, cfl=2.5)


def test_divergence_error_pickles_with_its_fields():
    e = pickle.loads(pickle.dumps(DivergenceError("diverged", t=1.5, step=7, cfl=0.9)))
    assert (str(e), e.t, e.step, e.cfl, e.exit_code) == ("diverged", 1.5, 7, 0.9, 1)
    assert str(pickle.loads(pickle.dumps(ScenarioError("time.end: -1")))) == "time.end: -1"


def test_a_workers_divergence_reaches_the_parent():
    with ProcessPoolExecutor(1, mp_context=get_context("spawn")) as pool:
        with pytest.raises(DivergenceError) as err:
            pool.submit(_diverge).result()
    assert (err.value.t, err.value.step, err.value.cfl) == (3.0, 120, 2.5)
