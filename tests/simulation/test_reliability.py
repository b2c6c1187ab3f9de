"""Reliability (docs/reliability.md): checkpoint/resume equality, SIGKILL and SIGINT safety,
divergence handling, output locks, unwritable outputs."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from conftest import WAKE_FREE, WAKE_NN

from vivsim.cli import app
from vivsim.output.lock import lock_path
from vivsim.output.result_file import Result, checkpoint_path, partial_path
from vivsim.scenario import load_text
from vivsim.simulation import runner
from vivsim.simulation.loop import Simulation

pytestmark = pytest.mark.reliability


def straight_and_resumed(text: str, split: float):
    straight = Simulation(load_text(text))
    straight.run()
    first = Simulation(load_text(text))
    first.run(end=split)
    state = {k: np.array(v) for k, v in first.checkpoint_arrays().items()}
    resumed = Simulation(load_text(text))
    resumed.restore(state)
    resumed.run()
    return straight, resumed


NS_NN = WAKE_NN.replace(
    "fluid: {model: wake-oscillator}",
    "fluid: {model: navier-stokes, grid: {n_theta: 48, n_r: 32, r_outer: 10}}",
).replace("start: 30.0", "start: 3.0").replace("start: 35.0", "start: 4.0").replace(
    "end: 60.0", "end: 8.0"
)


@pytest.mark.parametrize(
    "text", [WAKE_FREE, WAKE_NN, NS_NN], ids=["wake", "wake+nn-composite", "navier-stokes+nn"]
)
def test_resume_is_identical_to_a_straight_run(text):
    straight, resumed = straight_and_resumed(text, split=3.7 if "navier-stokes" in text else 33.3)
    a, b = straight.timeseries(), resumed.timeseries()
    for name in a:
        # relative to each series' scale: numpy's SIMD sums can round differently for
        # differently aligned copies of the same array (the NS flux balance), ~1e-17
        scale = np.nanmax(np.abs(a[name])) if np.any(np.isfinite(a[name])) else 0.0
        np.testing.assert_allclose(b[name], a[name], rtol=1e-12, atol=1e-12 * scale,
                                   err_msg=name)
    if straight.recorded:
        w_a = np.array(straight.sampler.states["w_hat"])
        w_b = np.array(resumed.sampler.states["w_hat"])
        np.testing.assert_allclose(w_b, w_a, rtol=1e-12, atol=1e-12 * np.abs(w_a).max())


def test_checkpoint_of_another_scenario_is_refused():
    sim = Simulation(load_text(WAKE_FREE))
    sim.run(end=1.0)
    other = Simulation(load_text(WAKE_FREE.replace("mass: 1.571", "mass: 2.0")))
    with pytest.raises(Exception, match="another scenario"):
        other.restore(sim.checkpoint_arrays())


LONG_NN = WAKE_NN.replace("end: 60.0", "end: 2000.0").replace("checkpoint_every: 10.0", "checkpoint_every: 20.0")


def _vivsim(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "vivsim.cli", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _wait_for(path, proc, timeout=60.0):
    t0 = time.time()
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < timeout, "no checkpoint appeared"
        time.sleep(0.05)


def test_sigkill_leaves_no_final_file_and_resume_matches(tmp_path, write_scenario):
    scenario = write_scenario(LONG_NN.replace("end: 2000.0", "end: 150.0"))
    final = tmp_path / "killed" / "wake-nn.h5"
    proc = _vivsim("run", scenario, "--out", final, "-q")
    _wait_for(checkpoint_path(final), proc)
    time.sleep(0.3)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not final.exists()
    assert checkpoint_path(final).exists() and partial_path(final).exists()
    done = subprocess.run([sys.executable, "-m", "vivsim.cli", "run", str(scenario), "--out",
                           str(final), "--resume", "-q"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert final.exists() and not partial_path(final).exists() and not lock_path(final).exists()
    reference, _, _ = runner.run(load_text(scenario.read_text()), out=tmp_path / "ref" / "r.h5")
    a, b = Result(reference).timeseries, Result(final).timeseries
    for name in a:
        np.testing.assert_allclose(b[name], a[name], rtol=1e-12, atol=1e-300, err_msg=name)


def test_sigint_writes_checkpoint_and_exits_130(tmp_path, write_scenario):
    scenario = write_scenario(LONG_NN)
    final = tmp_path / "int" / "wake-nn.h5"
    proc = _vivsim("run", scenario, "--out", final, "-q")
    _wait_for(checkpoint_path(final), proc)
    os.remove(checkpoint_path(final))  # the one SIGINT writes must be new
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "--resume" in err and checkpoint_path(final).exists() and not final.exists()
    assert "Traceback" not in err


def test_divergence_exits_1_naming_time_step_cfl_and_keeps_partial(runner, write_scenario, tmp_path):
    # RK4 on the wake oscillator with dt * Omega_f = 6.3 (> 2.8, its stability limit) blows up.
    text = WAKE_FREE.replace("model: wake-oscillator", "model: wake-oscillator, dt: 5.0")
    text = text.replace("end: 40.0", "end: 5000.0").replace("time: {", "time: {sample_every: 5.0, ")
    final = tmp_path / "div" / "wake-free.h5"
    result = runner.invoke(app, ["run", str(write_scenario(text)), "--out", str(final), "-q"])
    assert result.exit_code == 1, result.output
    msg = result.output
    assert "diverged" in msg and "t = " in msg and "step" in msg and "CFL" in msg
    assert "Traceback" not in msg
    assert not final.exists() and partial_path(final).exists()
    with h5py.File(partial_path(final)) as h5:
        assert len(h5["timeseries/t"]) > 1


def test_second_writer_is_refused_while_a_run_holds_the_lock(runner, write_scenario, tmp_path):
    final = tmp_path / "locked" / "wake-free.h5"
    final.parent.mkdir()
    # another live process holds the lock (an OS lock, as a run takes it)
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys; from filelock import FileLock; lock = FileLock(sys.argv[1]); "
        "lock.acquire(); print('held', flush=True); sys.stdin.read()"), str(lock_path(final))],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert holder.stdout.readline().strip() == "held"
        result = runner.invoke(app, ["run", str(write_scenario(WAKE_FREE)), "--out", str(final),
                                     "-q"])  # fmt: skip
        assert result.exit_code == 1 and "being written by another run" in result.output
    finally:
        holder.kill()
        holder.wait()
    # the lock file a dead process left behind (whatever it holds) does not block a run
    lock_path(final).write_text("999999999")
    result = runner.invoke(app, ["run", str(write_scenario(WAKE_FREE)), "--out", str(final), "-q"])
    assert result.exit_code == 0, result.output


def test_unwritable_output_is_exit_1_without_traceback(runner, write_scenario, tmp_path):
    # a folder name longer than any file system allows: mkdir fails, even for root
    result = runner.invoke(app, ["run", str(write_scenario(WAKE_FREE)), "--out",
                                 str(tmp_path / ("d" * 300) / "x.h5"), "-q"])  # fmt: skip
    assert result.exit_code == 1, result.output
    line = result.output.strip()
    assert line.startswith("run failed: ") and "too long" in line and "\n" not in line


def test_a_file_where_the_output_folder_belongs_is_exit_2(runner, write_scenario, tmp_path):
    """The user's mistake, named before anything runs (issue 29)."""
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    result = runner.invoke(app, ["run", str(write_scenario(WAKE_FREE)), "--out",
                                 str(blocker / "sub" / "x.h5"), "-q"])  # fmt: skip
    assert result.exit_code == 2, result.output
    assert "a-file' is a file" in result.output and "Traceback" not in result.output
