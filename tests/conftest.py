"""Shared fixtures (small scenarios, a CLI runner) and how a parallel run is arranged."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
# no per-example deadline: a first example that imports or compiles (sympy, numba) while
# the other worker loads the machine is slow once, and that is no failure of the property
settings.register_profile("vivsim", deadline=None)
settings.load_profile("vivsim")


def _one_core_per_xdist_worker() -> None:
    """Under pytest-xdist (one worker per core), pin worker k to core k: a run's default
    thread count (the cores available) is then 1, and the workers do not oversubscribe the
    machine. numba's pool keeps its size (fixed at import), so the 2-thread tests still
    run 2 threads, on one core."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "")
    cores = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    if worker.startswith("gw") and len(cores) > 1:
        import numba  # noqa: F401 - sizes its pool from the whole machine first

        os.sched_setaffinity(0, {cores[int(worker[2:]) % len(cores)]})


_one_core_per_xdist_worker()

#: test paths (under tests/) whose tests run the Navier-Stokes kernels the most: they are
#: collected last, so that pytest-xdist hands the workers the other tests first while the
#: run's controller compiles the kernels once in a background process (pytest_configure;
#: a worker's NavierStokes waits for it through vivsim.common.kernel_cache.compile_once,
#: then loads numba's cache)
CFD_HEAVY = ("fluid/", "batch/test_pool.py", "simulation/test_fsi.py", "calibration/",
             "benchmarks/", "simulation/test_reliability.py", "output/test_provenance.py",
             "body/test_motion.py", "test_api.py", "cli/test_errors.py")
COMPILE = "from vivsim.fluid.navier_stokes import warm_up; warm_up()"


def pytest_configure(config):
    if os.environ.get("PYTEST_XDIST_WORKER") or not getattr(config.option, "numprocesses", 0):
        return  # a worker, or a run without workers: the kernels compile when first used
    config.stash[_COMPILER] = subprocess.Popen(
        [sys.executable, "-c", COMPILE], env=dict(os.environ), stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)  # fmt: skip


def pytest_unconfigure(config):
    compiler = config.stash.get(_COMPILER, None)
    if compiler is not None:
        compiler.wait(timeout=600)


def pytest_collection_modifyitems(config, items):
    """The tests of CFD_HEAVY after the others (a stable order: the same in every worker)."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return
    tests = Path(__file__).resolve().parent

    def heavy(item) -> bool:
        return Path(str(item.fspath)).relative_to(tests).as_posix().startswith(CFD_HEAVY)

    items[:] = [i for i in items if not heavy(i)] + [i for i in items if heavy(i)]


_COMPILER = pytest.StashKey[subprocess.Popen]()

WAKE_FREE = """\
name: wake-free
flow: {reynolds: 150}
fluid: {model: wake-oscillator}
structure: {dof: [x, y], mass: 1.571, stiffness: 2.48}
time: {end: 40.0}
output: {fields_every: 0, checkpoint_every: 10.0}
"""

WAKE_NN = """\
name: wake-nn
flow: {reynolds: 150}
fluid: {model: wake-oscillator}
structure: {dof: [x, y], mass: 1.571, stiffness: 2.48}
controller: {kind: nn-composite, start: 30.0, sensor_noise: 0.001}
uncertainty: {start: 35.0}
time: {end: 60.0}
output: {fields_every: 0, checkpoint_every: 10.0}
"""


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture
def write_scenario(tmp_path):
    def write(text: str, name: str = "scenario.yaml") -> Path:
        p = tmp_path / name
        p.write_text(text)
        return p

    return write
