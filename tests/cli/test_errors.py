"""Issue 12, items 10 and 11: `plot` stays inside --out and refuses damaged files with exit
2; the smaller gaps (sweep --out a file, --out an existing directory, --resume without a
checkpoint, usage boxes, RuntimeWarnings, Ctrl-C while importing, overwriting a result)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from conftest import WAKE_FREE

from vivsim.cli import app
from vivsim.output.result_file import Result

#: its module fixture is built once: every test of the module runs on one worker
pytestmark = [pytest.mark.xdist_group("test_errors"), pytest.mark.reliability]

SHORT = WAKE_FREE.replace("end: 40.0", "end: 3.0")


@pytest.fixture(scope="module")
def result_file(tmp_path_factory):
    from vivsim.scenario import load_text
    from vivsim.simulation import runner

    path, _, _ = runner.run(load_text(SHORT), out=tmp_path_factory.mktemp("res") / "r.h5")
    return path


def _copy(result_file, tmp_path, edit) -> str:
    p = tmp_path / "edited.h5"
    shutil.copy(result_file, p)
    with h5py.File(p, "r+") as h5:
        edit(h5)
    return str(p)


def _one_line(result, code):
    assert result.exit_code == code, result.output
    line = result.output.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line, line
    return line


# ------------------------------------------------------------------ 10: plot


def test_plot_names_cannot_escape_out(runner, result_file, tmp_path):
    def rename(h5):
        h5.attrs["name"] = "../../escaped"

    out = tmp_path / "a" / "b" / "png"
    result = runner.invoke(app, ["plot", _copy(result_file, tmp_path, rename), "--out", str(out)])
    assert result.exit_code == 0, result.output
    written = [p for p in tmp_path.rglob("*.png")]
    assert written and all(p.parent == out for p in written), written


@pytest.mark.parametrize("damage,needle", [
    (lambda h5: h5["timeseries"].__delitem__("y"), "timeseries/y is missing"),
    (lambda h5: h5.__delitem__("timeseries"), "not a vivsim result file"),
    (lambda h5: [h5["timeseries"][k].resize((0,)) for k in h5["timeseries"]], "no samples"),
    (lambda h5: (h5["timeseries"].__delitem__("cl"),
                 h5["timeseries"].create_dataset("cl", data=[[1.0, 2.0]])), "timeseries/cl"),
    (lambda h5: h5.attrs.__setitem__("scenario", "a: [" * 400), None),
], ids=["missing y", "no timeseries", "empty", "2-D cl", "bad scenario attribute"])
def test_plot_of_a_damaged_file(runner, result_file, tmp_path, damage, needle):
    path = _copy(result_file, tmp_path, damage)
    result = runner.invoke(app, ["plot", path, "--out", str(tmp_path / "png")])
    if needle is None:  # the switch-on marks are optional: still plots
        assert result.exit_code == 0, result.output
    else:
        assert needle in _one_line(result, 2)


def test_animate_of_a_file_with_damaged_fields(runner, result_file, tmp_path):
    def fake_fields(h5):
        h5.create_group("fields").create_dataset("t", data=[0.0])
        g = h5.create_group("grid")
        g["r"], g["theta"] = [1.0, 2.0], [0.0, 1.0]

    path = _copy(result_file, tmp_path, fake_fields)
    line = _one_line(runner.invoke(app, ["animate", path, "--out", str(tmp_path / "a.gif")]), 2)
    assert "fields/vorticity" in line


# ------------------------------------------------------------------ 11: smaller gaps


def test_sweep_out_a_regular_file_is_exit_2_before_running(runner, write_scenario, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    result = runner.invoke(app, ["sweep", "--ur", "4:5", "--base", str(write_scenario(SHORT)),
                                 "--out", str(blocker), "-q"])  # fmt: skip
    assert "is a file" in _one_line(result, 2)
    assert blocker.read_text() == "x"


def test_out_an_existing_directory_is_exit_2_before_running(runner, write_scenario, tmp_path):
    target = tmp_path / "x.h5"
    target.mkdir()
    result = runner.invoke(app, ["run", str(write_scenario(WAKE_FREE)), "--out", str(target)])
    assert "existing directory" in _one_line(result, 2)
    assert not any(tmp_path.glob("x.h5.*"))  # refused before anything was written


def test_resume_without_checkpoint_creates_nothing(runner, write_scenario, tmp_path):
    out = tmp_path / "new" / "dir"
    result = runner.invoke(app, ["run", str(write_scenario(SHORT)), "--out", str(out), "--resume"])
    assert "no checkpoint" in _one_line(result, 2)
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("args", [["run"], ["run", "--bogus", "x"], ["validate", "a", "b"],
                                  ["nonsense"], ["sweep"]])  # fmt: skip
def test_usage_errors_are_one_line(runner, args):
    line = _one_line(runner.invoke(app, args), 2)
    assert line.startswith("error: ") and "╭" not in line


def _cli(*args, env=None):
    return subprocess.run([sys.executable, "-m", "vivsim.cli", *map(str, args)],
                          capture_output=True, text=True, env=env)  # fmt: skip


DIVERGING = """\
name: d
flow: {reynolds: 150}
fluid: {model: wake-oscillator, dt: 0.2}
structure: {substeps: 1, dof: [x, y], mass: 1.571, reduced_velocity: 0.1}
controller: {kind: smc, start: 0.0}
time: {sample_every: 0.2, end: 30.0}
output: {fields_every: 0, checkpoint_every: 0}
"""  # w_n dt = 12.6 with one RK4 step: diverges within 2 s, through numpy overflows


def test_divergence_is_one_line_without_runtime_warnings(write_scenario, tmp_path):
    proc = _cli("run", write_scenario(DIVERGING), "--out", tmp_path / "d.h5", "-q")
    assert proc.returncode == 1, proc.stderr
    # one line, after the scenario's physics warnings (here: Ur 0.1, outside the calibration's)
    lines = [x for x in proc.stderr.strip().splitlines() if not x.startswith("warning: ")]
    assert "RuntimeWarning" not in proc.stderr and len(lines) == 1
    assert "diverged" in proc.stderr


INTERRUPTING_IMPORT = """
import builtins, runpy, sys
real, target = builtins.__import__, sys.argv[1]
def hook(name, *a, **k):
    if name == target:
        raise KeyboardInterrupt
    return real(name, *a, **k)
builtins.__import__ = hook
sys.argv = ["vivsim", *sys.argv[2:]]
runpy.run_module("vivsim.cli", run_name="__main__")
"""


@pytest.mark.parametrize("module,command", [("rich.console", "validate"), ("typer", "validate"),
                                            ("pydantic", "validate"), ("h5py", "run")])
def test_ctrl_c_while_importing_is_130_without_traceback(write_scenario, tmp_path, module,
                                                         command):
    args = [command, str(write_scenario(SHORT))]
    args += ["--out", str(tmp_path / "o.h5")] if command == "run" else []
    proc = subprocess.run([sys.executable, "-c", INTERRUPTING_IMPORT, module, *args],
                          capture_output=True, text=True)  # fmt: skip
    assert proc.returncode == 130, proc.stderr
    assert "Traceback" not in proc.stderr and "interrupted" in proc.stderr


#: the console script `vivsim`, announcing on stderr that the interpreter has started:
#: a Ctrl-C before that lands in Python's own start-up (site, the standard streams), which
#: prints its traceback before any of vivsim's code runs
CONSOLE_SCRIPT = """
import sys
sys.argv = ["vivsim", *sys.argv[1:]]
sys.stderr.write("started\\n")
sys.stderr.flush()
from vivsim.cli import main
main()
"""


def test_real_ctrl_c_at_start_up_never_prints_a_traceback(write_scenario):
    path = write_scenario(SHORT)
    for delay in (0.05, 0.1, 0.2, 0.4):
        proc = subprocess.Popen([sys.executable, "-c", CONSOLE_SCRIPT, "validate", str(path)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert proc.stderr.readline() == "started\n"
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode in (0, 130), err
        assert "Traceback" not in err and "Exception ignored" not in err, err


def test_run_refuses_to_overwrite_and_reuses_an_identical_result(runner, write_scenario,
                                                                 tmp_path):
    out = tmp_path / "r.h5"
    path = write_scenario(SHORT)
    assert runner.invoke(app, ["run", str(path), "--out", str(out), "-q"]).exit_code == 0
    stamp = os.stat(out).st_mtime_ns
    again = runner.invoke(app, ["run", str(path), "--out", str(out), "-q"])
    assert again.exit_code == 0 and "reused" in again.output and "y_max / D" in again.output
    assert os.stat(out).st_mtime_ns == stamp
    other = write_scenario(SHORT.replace("mass: 1.571", "mass: 2.0"), "other.yaml")
    line = _one_line(runner.invoke(app, ["run", str(other), "--out", str(out), "-q"]), 2)
    assert "already exists" in line and "--force" in line
    assert os.stat(out).st_mtime_ns == stamp
    shorter = runner.invoke(app, ["run", str(path), "--out", str(out), "--end", "2", "-q"])
    assert shorter.exit_code == 2  # another end time is another run
    forced = runner.invoke(app, ["run", str(other), "--out", str(out), "--force", "-q"])
    assert forced.exit_code == 0, forced.output
    assert "mass: 2.0" in Result(out).scenario_text


def test_resume_of_a_forced_rerun_needs_no_second_force(runner, write_scenario, tmp_path):
    from vivsim.output.checkpoint import save_checkpoint
    from vivsim.output.result_file import checkpoint_path
    from vivsim.scenario import load_text
    from vivsim.simulation.loop import Simulation

    out = tmp_path / "r.h5"
    assert runner.invoke(app, ["run", str(write_scenario(SHORT)), "--out", str(out), "-q"]
                         ).exit_code == 0  # fmt: skip
    other = SHORT.replace("mass: 1.571", "mass: 2.0")
    sim = Simulation(load_text(other))  # a forced rerun of `other`, interrupted at t = 1
    sim.run(end=1.0)
    save_checkpoint(checkpoint_path(out), {**sim.checkpoint_arrays(), "run_id": np.array("b" * 16),
                                           "n_snapshots": np.array(0)})  # fmt: skip
    result = runner.invoke(app, ["run", str(write_scenario(other, "o.yaml")), "--out", str(out),
                                 "--resume", "-q"])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "mass: 2.0" in Result(out).scenario_text
