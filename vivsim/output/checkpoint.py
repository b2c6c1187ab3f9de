"""Resuming a Simulation from a checkpoint file, whatever state that file is in.

A checkpoint is trusted only after its layout matches what this scenario's simulation
writes: the same keys, each with the same shape (samples and weights: the same columns)
and kind of data, and a step index within the run that matches its sample count.
Anything else is one CheckpointError line (exit 1) naming the file and what is wrong:
"checkpoint PATH is unreadable: WHY; delete it or run without --resume". A checkpoint of
another scenario stays the ScenarioError (exit 2) raised by Simulation.restore.
"""

from __future__ import annotations

import glob
import os
from pathlib import Path

import numpy as np

from vivsim.common.errors import CheckpointError, ScenarioError, one_line
from vivsim.output.result_file import ensure_space, os_error
from vivsim.output.schema import CONTROLLER_STATES

#: keys whose first dimension grows with the run (samples so far)
_GROWING = ("samples", *CONTROLLER_STATES)


def _unreadable(path: Path, why: str) -> CheckpointError:
    why = one_line(why)
    why = why if len(why) <= 120 else why[:117] + "..."
    return CheckpointError(
        f"checkpoint {one_line(path)} is unreadable: {why}; delete it or run without --resume"
    )


def _describe(exc: BaseException) -> str:
    text = str(exc)
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def read(path: Path) -> dict[str, np.ndarray]:
    if path.is_dir():
        raise _unreadable(path, "it is a directory")
    try:
        if path.stat().st_size == 0:
            raise _unreadable(path, "the file is empty")
        return load_checkpoint(path)
    except CheckpointError:
        raise
    except Exception as exc:  # noqa: BLE001 - zip, npy, OS errors alike: one line
        raise _unreadable(path, _describe(exc)) from None


def _same_kind(a: np.ndarray, b: np.ndarray) -> bool:
    text = {"U", "S"}
    return (a.dtype.kind in text) == (b.dtype.kind in text) and a.dtype.kind != "O"


def check_layout(arrays: dict[str, np.ndarray], template: dict[str, np.ndarray]) -> str | None:
    """What differs between a checkpoint's arrays and the template a fresh run writes."""
    missing = sorted(set(template) - set(arrays))
    if missing:
        return f"key {missing[0]!r} is missing"
    extra = sorted(set(arrays) - set(template))
    if extra:
        return f"key {extra[0]!r} is not one this scenario writes"
    for key, want in template.items():
        got = np.asarray(arrays[key])
        if not _same_kind(got, want):
            return f"{key!r} holds {got.dtype} data, expected {want.dtype}"
        if key in _GROWING:
            ok = got.ndim == want.ndim and got.shape[1:] == want.shape[1:]
        elif key == "g_prev":
            ok = got.shape in ((0,), (2,))
        else:
            ok = got.shape == want.shape
        if not ok:
            return f"{key!r} has shape {got.shape}, expected {want.shape}"
    return None


def restore(sim, path: Path, extra: dict[str, np.ndarray] | None = None) -> dict:
    """Restore `sim` from the checkpoint at `path` (which exists), or raise one line;
    `extra`: the arrays the writer of the checkpoint adds (their layout is checked too).
    Returns the checkpoint's arrays."""
    arrays = read(path)
    identity = arrays.get("identity")
    if identity is not None and identity.dtype.kind == "U" and str(identity) != sim.identity():
        raise ScenarioError(
            f"the checkpoint {one_line(path)} belongs to another scenario, grid, time step or "
            "solver revision; run without --resume to start afresh"
        )
    problem = check_layout(arrays, {**sim.checkpoint_arrays(), **(extra or {})})
    if problem is not None:
        raise _unreadable(path, problem)
    try:
        sim.restore(arrays)
    except ScenarioError:
        raise
    except Exception as exc:  # noqa: BLE001
        raise _unreadable(path, _describe(exc)) from None
    k, n = sim.step_index, sim.n_steps
    if not 0 <= k <= n:
        end = sim.scenario.time.end
        why = f"its step {k} is beyond the scenario's end (step {n}, t = {end:g} s)"
        raise _unreadable(path, why)
    expected = sim.samples_through(sim.t)
    if len(sim.sampler.rows) != expected:
        held = len(sim.sampler.rows)
        raise _unreadable(path, f"it holds {held} samples at step {k}, expected {expected}")
    return arrays


def save_checkpoint(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write to a temporary name, fsync, rename: the last checkpoint survives any failure.
    Another process's temporary of the same checkpoint is an orphan (a writer killed
    mid-write: the run's lock admits one writer), removed once this one is in place."""
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    size = sum(np.asarray(a).nbytes for a in arrays.values())
    ensure_space(path, 4096.0 * (len(arrays) + 1) + size)
    try:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise os_error(exc, path) from None
    for orphan in path.parent.glob(glob.escape(path.name) + ".tmp*"):
        orphan.unlink(missing_ok=True)


def load_checkpoint(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}
