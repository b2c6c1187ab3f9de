"""Issue 12, item 2: a full disk is exit 1 with one 'no space left on device' line (it was a
segfault, exit 139, with thousands of h5py lines), and what is on disk stays usable: the
partial file opens and the last checkpoint resumes to the straight run's result.

Needs a small tmpfs (root and Linux); skipped, with the reason, where it cannot be mounted.
"""

from __future__ import annotations

import subprocess
import sys

import h5py
import numpy as np
import pytest
from conftest import WAKE_FREE

from vivsim.output.result_file import Result, checkpoint_path, partial_path
from vivsim.scenario import load_text
from vivsim.simulation import runner

pytestmark = pytest.mark.reliability

# 2400 samples of 15 series (~290 kB) cannot fit in 300 kB with the file's metadata
SCENARIO = WAKE_FREE.replace("end: 40.0", "end: 120.0")


@pytest.fixture
def small_disk(tmp_path):
    disk = tmp_path / "disk"
    disk.mkdir()
    if not sys.platform.startswith("linux"):
        pytest.skip("tmpfs needs Linux")
    mount = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(disk)],
                           capture_output=True, text=True)  # fmt: skip
    if mount.returncode != 0:
        pytest.skip(f"cannot mount a 300 kB tmpfs here (needs root): {mount.stderr.strip()}")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)


def _run(scenario, final, *extra):
    return subprocess.run([sys.executable, "-m", "vivsim.cli", "run", str(scenario), "--out",
                           str(final), "-q", *extra], capture_output=True, text=True)  # fmt: skip


def _assert_one_line_no_space(proc):
    assert proc.returncode == 1, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "no space left on device" in lines[0], proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr + proc.stdout


def _assert_partial_usable(final):
    with h5py.File(partial_path(final), "r") as h5:
        t = h5["timeseries/t"][:]
        y = h5["timeseries/y"][:]
    assert len(t) > 0 and len(y) == len(t)
    np.testing.assert_allclose(t, 0.05 * np.arange(len(t)), atol=1e-9)


def test_full_disk_with_checkpoints_is_exit_1_and_resume_completes(small_disk, tmp_path,
                                                                   write_scenario):
    scenario = write_scenario(SCENARIO)
    final = small_disk / "wake-free.h5"
    proc = _run(scenario, final)
    _assert_one_line_no_space(proc)
    assert "--resume" in proc.stderr and not final.exists()
    _assert_partial_usable(final)
    with np.load(checkpoint_path(final)) as ckpt:
        assert int(ckpt["step_index"]) > 0
    subprocess.run(["mount", "-o", "remount,size=20m", str(small_disk)], check=True)
    done = _run(scenario, final, "--resume")
    assert done.returncode == 0, done.stderr
    reference, _, _ = runner.run(load_text(SCENARIO), out=tmp_path / "ref" / "r.h5")
    a, b = Result(reference).timeseries, Result(final).timeseries
    for name in a:
        np.testing.assert_allclose(b[name], a[name], rtol=1e-12, atol=1e-300, err_msg=name)


def test_full_disk_without_checkpoints_is_exit_1_and_keeps_the_partial(small_disk,
                                                                      write_scenario):
    scenario = write_scenario(SCENARIO.replace("checkpoint_every: 10.0", "checkpoint_every: 0"))
    final = small_disk / "wake-free.h5"
    proc = _run(scenario, final)
    _assert_one_line_no_space(proc)
    assert "no checkpoint was written" in proc.stderr
    _assert_partial_usable(final)
    assert not final.exists() and not checkpoint_path(final).exists()
