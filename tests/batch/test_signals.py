"""Sweeps stop when asked (issue 29, items 6 and 7): SIGTERM and Ctrl-C stop a sweep's
worker processes within seconds, no process outlives the command, the exit code is 143 or
130, the message says how to go on, and a rerun reuses the completed points and continues
the interrupted ones from their checkpoints."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import WAKE_FREE

pytestmark = [pytest.mark.reliability, pytest.mark.slow]

#: wake-oscillator points long enough to be running when the signal comes (~5 s each)
LONG = WAKE_FREE.replace("time: {end: 40.0}", "time: {end: 1500.0, sample_every: 0.5}").replace(
    "checkpoint_every: 10.0", "checkpoint_every: 50.0")
#: s from the signal to the command's exit: "within seconds". Stopping writes each running
#: point's checkpoint, which has taken just over 5 s with both cores busy; waiting for the
#: points instead would leave no checkpoint (asserted) and a hang hits communicate's 30 s
STOP_BOUND = 15.0


def _children(pid: int) -> list[int]:
    """The processes whose parent is `pid` (from /proc)."""
    out = []
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            fields = dict(line.split(":\t", 1) for line in status.read_text().splitlines()
                          if ":\t" in line)  # fmt: skip
        except OSError:
            continue
        if fields.get("PPid", "").strip() == str(pid):
            out.append(int(status.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return Path(f"/proc/{pid}/status").is_file() and "zombie" not in Path(
        f"/proc/{pid}/status").read_text()


def _sweep(base: Path, out: Path, urs: str = "4:7:1", jobs: int = 2) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "vivsim.cli", "sweep", "--ur", urs,
                             "--base", str(base), "--jobs", str(jobs), "--out", str(out), "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # fmt: skip


def _wait_for_workers(proc: subprocess.Popen, out: Path, timeout: float = 60.0) -> list[int]:
    """The pool's worker processes, once two points are running (their locks exist)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if len(list(out.glob("*.h5.lock"))) >= 2:
            workers = [p for p in _children(proc.pid) if _alive(p)]
            if len(workers) >= 2:
                return workers
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.1)
    raise AssertionError("the sweep's workers did not start")


def _interrupt(write_scenario, tmp_path, send, urs: str = "4:7:1", text: str = LONG) -> tuple:
    """A worker sweep, signalled once two points run: (base, out, exit code, seconds)."""
    base, out = write_scenario(text), tmp_path / "sweep"
    proc = _sweep(base, out, urs)
    workers = _wait_for_workers(proc, out)
    time.sleep(0.3)
    sent = time.monotonic()
    send(proc)
    _, stderr = proc.communicate(timeout=30)
    took = time.monotonic() - sent
    time.sleep(0.2)
    assert [p for p in workers if _alive(p)] == []  # no process outlives the command
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "run the same command again" in lines[0], stderr
    assert list(out.glob("*.h5.checkpoint")), "the running points are resumable"
    return base, out, proc.returncode, took


def test_ctrl_c_stops_a_worker_sweep_within_seconds(write_scenario, tmp_path):
    _, _, code, took = _interrupt(write_scenario, tmp_path, lambda p: os.killpg(p.pid,
                                                                             signal.SIGINT))
    assert code == 130 and took < STOP_BOUND, (code, took)


def test_sigterm_stops_it_and_a_rerun_continues_the_interrupted_points(write_scenario,
                                                                       tmp_path):
    """SIGTERM to the command: exit 143 within seconds; the rerun continues the points from
    their checkpoints, and its files equal those of an uninterrupted sweep."""
    from vivsim.output.result_file import Result

    shorter = LONG.replace("end: 1500.0", "end: 300.0").replace("checkpoint_every: 50.0",
                                                                 "checkpoint_every: 20.0")
    base, out, code, took = _interrupt(write_scenario, tmp_path,
                                       lambda p: os.kill(p.pid, signal.SIGTERM), "4:5:1",
                                       shorter)  # fmt: skip
    assert code == 143 and took < STOP_BOUND, (code, took)
    again = _sweep(base, out, "4:5:1", jobs=1)  # continued in the command's own process
    _, stderr = again.communicate(timeout=300)
    assert again.returncode == 0, stderr
    from vivsim.batch.sweep import run_many, sweep_points
    from vivsim.scenario import load

    straight = run_many(sweep_points(load(base), [4.0, 5.0]), tmp_path / "straight", jobs=1)
    for point in straight:
        a, b = Result(point.path), Result(out / Path(point.path).name)
        assert len(a["y"]) == len(b["y"]) and (a["y"] == b["y"]).all(), point.name


def test_workers_of_a_killed_command_stop(write_scenario, tmp_path):
    """SIGKILL cannot be caught: the kernel tells the workers (PR_SET_PDEATHSIG), and each
    writes its point's checkpoint and ends within seconds instead of idling on."""
    base, out = write_scenario(LONG), tmp_path / "sweep"
    proc = _sweep(base, out)
    workers = _wait_for_workers(proc, out)
    proc.kill()
    proc.communicate(timeout=30)
    deadline = time.monotonic() + 10.0
    while any(_alive(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert [p for p in workers if _alive(p)] == []
    assert list(out.glob("*.h5.checkpoint")), "the running points are resumable"
