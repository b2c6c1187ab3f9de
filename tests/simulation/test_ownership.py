"""A run owns its temporary files (issue 29, item 2): `--resume` continues only the
checkpoint's own run, with every field snapshot, and never stitches one run's checkpoint
to another run's partial file, or to a damaged one."""

from __future__ import annotations

import shutil

import h5py
import numpy as np
import pytest

from vivsim.common.errors import CheckpointError, ScenarioError
from vivsim.output.result_file import Result, checkpoint_path, partial_path
from vivsim.scenario import load_text
from vivsim.simulation import runner

pytestmark = pytest.mark.reliability

#: a tiny Navier-Stokes run with field snapshots (the partial file holds them)
TINY = """\
name: tiny
flow: {reynolds: 100}
fluid: {model: navier-stokes, grid: {n_theta: 32, n_r: 16, r_outer: 6}}
structure: {dof: [y], mass_ratio: 2.0, reduced_velocity: 5.0}
time: {end: 6.0, sample_every: 0.1}
output: {fields_every: 0.5, checkpoint_every: 2.0}
"""


class Killed(BaseException):
    """Stands for a SIGKILL: the run stops where it is, with no checkpoint of its own."""


def _killed_at(t_kill: float):
    def progress(t, k):
        if t >= t_kill:
            raise Killed

    return progress


def _run(text: str, out, kill: float | None = None, resume: bool = False):
    loaded = load_text(text)
    if kill is None:
        return runner.run(loaded, out=out, resume=resume, force=True)
    with pytest.raises(Killed):
        runner.run(loaded, out=out, resume=resume, force=True, progress=_killed_at(kill))


def _snapshots(path) -> tuple[np.ndarray, np.ndarray]:
    with h5py.File(path, "r") as h5:
        return h5["fields/t"][:], h5["fields/vorticity"][:]


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    out = tmp_path_factory.mktemp("straight") / "tiny.h5"
    _run(TINY, out)
    return _snapshots(out)


def test_resume_after_a_kill_has_every_snapshot_of_a_straight_run(tmp_path, straight):
    out = tmp_path / "tiny.h5"
    _run(TINY, out, kill=3.0)  # after the checkpoint at t = 2
    assert checkpoint_path(out).is_file() and not out.exists()
    _run(TINY, out, resume=True)
    t, w = _snapshots(out)
    assert len(t) == len(straight[0]) == 12  # every whole number of steps nearest 0.5 s
    np.testing.assert_array_equal(t, straight[0])
    np.testing.assert_array_equal(w, straight[1])


def test_a_rerun_killed_before_its_first_checkpoint_leaves_nothing_to_stitch(tmp_path):
    out = tmp_path / "tiny.h5"
    _run(TINY, out, kill=3.0)  # a checkpoint at t = 2
    _run(TINY, out, kill=1.0)  # a fresh rerun, killed before its first checkpoint
    assert not checkpoint_path(out).exists()  # the older run's checkpoint is gone with it
    with pytest.raises(ScenarioError, match="no checkpoint"):
        _run(TINY, out, resume=True)


def test_a_checkpoint_is_never_resumed_with_another_runs_partial(tmp_path):
    """Run A killed after its checkpoint; another scenario of the same name (B) wrote the
    partial file since: A's checkpoint with B's partial is refused, nothing is written."""
    a, b = tmp_path / "a" / "tiny.h5", tmp_path / "b" / "tiny.h5"
    _run(TINY, a, kill=3.0)
    _run(TINY.replace("mass_ratio: 2.0", "mass_ratio: 3.0"), b, kill=3.0)
    shutil.copy(partial_path(b), partial_path(a))
    before = partial_path(a).read_bytes()
    with pytest.raises(ScenarioError, match="another run"):
        _run(TINY, a, resume=True)
    assert partial_path(a).read_bytes() == before and not a.exists()


def test_a_damaged_partial_is_refused_whole(tmp_path):
    out = tmp_path / "tiny.h5"
    _run(TINY, out, kill=3.0)
    partial = partial_path(out)
    with h5py.File(partial, "a") as h5:  # lose the last snapshots, keep a readable file
        for name in ("t", "vorticity", "pressure"):
            ds = h5["fields"][name]
            ds.resize((2, *ds.shape[1:]))
    with pytest.raises(CheckpointError, match="holds 2 of the 5 field snapshots"):
        _run(TINY, out, resume=True)
    partial.write_bytes(partial.read_bytes()[:4000])  # and truncated: unreadable
    with pytest.raises(CheckpointError, match="cannot be read whole"):
        _run(TINY, out, resume=True)


def test_a_checkpoint_of_another_solver_revision_is_refused(tmp_path, monkeypatch):
    out = tmp_path / "tiny.h5"
    _run(TINY, out, kill=3.0)
    monkeypatch.setattr("vivsim.simulation.state.solver_revision", lambda: "0123456789abcdef")
    with pytest.raises(ScenarioError, match="solver revision"):
        _run(TINY, out, resume=True)


def test_the_result_records_the_run_that_made_it(tmp_path):
    out = tmp_path / "tiny.h5"
    _run(TINY, out, kill=3.0)
    with h5py.File(partial_path(out), "r") as h5:
        run_id = str(h5.attrs["run_id"])
    _run(TINY, out, resume=True)
    assert Result(out).attrs["run_id"] == run_id and len(run_id) == 16
