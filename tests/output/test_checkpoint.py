"""Issue 12, item 9: a corrupt checkpoint is one exit-1 line ("checkpoint ... is unreadable:
...; delete it or run without --resume"), never a BadZipFile, ValueError, KeyError or
IsADirectoryError traceback, nor click's "Aborted."; a step beyond the end is refused."""

from __future__ import annotations

import io as _io

import numpy as np
import pytest
from conftest import WAKE_FREE, WAKE_NN

from vivsim.cli import app
from vivsim.output.checkpoint import save_checkpoint
from vivsim.output.result_file import checkpoint_path
from vivsim.scenario import load_text
from vivsim.simulation.loop import Simulation

#: its module fixture is built once: every test of the module runs on one worker
pytestmark = [pytest.mark.xdist_group("test_checkpoint"), pytest.mark.reliability]


def _state(text: str, t: float) -> dict:
    """A checkpoint as the runner writes it (no field snapshots: the wake model has none)."""
    sim = Simulation(load_text(text))
    sim.run(end=t)
    return {**sim.checkpoint_arrays(), "run_id": np.array("a" * 16), "n_snapshots": np.array(0)}


def _npz_bytes(arrays: dict) -> bytes:
    buf = _io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def _beyond_end(arrays: dict) -> dict:
    """Step 2430 of a 2400-step run, with the samples such a step would hold."""
    k, per_sample = 2430, 3  # wake-oscillator: dt = 1/60 s, samples every 0.05 s
    rows = np.zeros((k // per_sample + 1, arrays["samples"].shape[1]))
    return {**arrays, "step_index": np.array(k), "samples": rows}


def corrupt(kind: str, good: dict) -> bytes:
    whole = _npz_bytes(good)
    return {
        "truncated": lambda: whole[: len(whole) // 2],
        "random bytes": lambda: np.random.default_rng(0).bytes(4000),
        "empty": lambda: b"",
        "missing key": lambda: _npz_bytes({k: v for k, v in good.items() if k != "q"}),
        "wrong shape": lambda: _npz_bytes({**good, "q": np.zeros(3)}),
        "wrong type": lambda: _npz_bytes({**good, "step_index": np.array("twenty")}),
        "beyond the end": lambda: _npz_bytes(_beyond_end(good)),
    }[kind]()


KINDS = ["truncated", "random bytes", "empty", "missing key", "wrong shape", "wrong type",
         "beyond the end"]  # fmt: skip


@pytest.fixture(scope="module")
def good_state():
    return _state(WAKE_FREE, 20.0)


@pytest.mark.parametrize("kind", KINDS)
def test_corrupt_checkpoint_is_one_exit_1_line(runner, write_scenario, tmp_path, good_state,
                                               kind):
    final = tmp_path / "out" / "wake-free.h5"
    final.parent.mkdir()
    ckpt = checkpoint_path(final)
    ckpt.write_bytes(corrupt(kind, good_state))
    result = runner.invoke(app, ["run", str(write_scenario(WAKE_FREE)), "--out", str(final),
                                 "--resume", "-q"])  # fmt: skip
    assert result.exit_code == 1, result.output
    line = result.output.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line, line
    assert f"checkpoint {ckpt} is unreadable: " in line, line
    assert line.endswith("delete it or run without --resume"), line
    if kind == "beyond the end":
        assert "beyond the scenario's end" in line
    assert not final.exists()


def test_a_directory_as_checkpoint_is_one_exit_1_line(runner, write_scenario, tmp_path):
    final = tmp_path / "wake-free.h5"
    checkpoint_path(final).mkdir()
    result = runner.invoke(app, ["run", str(write_scenario(WAKE_FREE)), "--out", str(final),
                                 "--resume", "-q"])  # fmt: skip
    assert result.exit_code == 1, result.output
    assert "is unreadable: it is a directory" in result.output


def test_checkpoint_of_another_scenario_stays_exit_2(runner, write_scenario, tmp_path, good_state):
    final = tmp_path / "wake-free.h5"
    save_checkpoint(checkpoint_path(final), good_state)
    other = write_scenario(WAKE_FREE.replace("mass: 1.571", "mass: 2.0"))
    result = runner.invoke(app, ["run", str(other), "--out", str(final), "--resume", "-q"])
    assert result.exit_code == 2 and "another scenario" in result.output, result.output


@pytest.mark.parametrize("text", [WAKE_FREE, WAKE_NN], ids=["free", "nn"])
def test_a_good_checkpoint_still_resumes(runner, write_scenario, tmp_path, text):
    final = tmp_path / f"{load_text(text).scenario.name}.h5"
    save_checkpoint(checkpoint_path(final), _state(text, 33.3))
    result = runner.invoke(app, ["run", str(write_scenario(text)), "--out", str(final),
                                 "--resume", "-q"])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert final.exists() and not checkpoint_path(final).exists()


def test_a_killed_writers_temporary_is_removed_by_the_next_checkpoint(tmp_path):
    """A writer killed between its write and its rename leaves `<name>.tmpPID`: the next
    checkpoint of the same run (the run's lock admits one writer) removes it, and leaves
    another run's checkpoint and its temporary alone."""
    path = tmp_path / "a.h5.checkpoint"
    orphan = tmp_path / "a.h5.checkpoint.tmp999999"
    other = tmp_path / "b.h5.checkpoint.tmp999999"
    orphan.write_bytes(b"half a file")
    other.write_bytes(b"another run's")
    save_checkpoint(path, {"x": np.arange(3.0)})
    assert not orphan.exists() and other.exists()
    with np.load(path) as data:
        assert (data["x"] == np.arange(3.0)).all()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.h5.checkpoint",
                                                          "b.h5.checkpoint.tmp999999"]
