"""Every script of benchmarks/ and validation/ runs in --quick and prints or writes what it
should. The scripts of one folder run one after the other in ONE subprocess from the
repository root (runpy, each with its own argv, output captured), which saves the
interpreter's and the libraries' start-up of one process a script (~1.3 s each); a script's
own children are its own. The two folders are two xdist groups, so two workers share them.
Each test then checks one script's output.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
TIMEOUT = 600  # s: room for one cold Numba compile


DRIVER = r"""
import contextlib, io, json, runpy, sys, traceback
jobs, results = json.loads(sys.argv[1]), {}
for script, args in jobs:
    out, err, code, start = io.StringIO(), io.StringIO(), 0, __import__("time").perf_counter()
    sys.argv = [script, *args]
    sys.path.insert(0, str(__import__("pathlib").Path(script).resolve().parent))
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            runpy.run_path(script, run_name="__main__")
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:
        code, err = 1, io.StringIO(err.getvalue() + traceback.format_exc())
    finally:
        sys.path.pop(0)
    results[script] = {"returncode": code, "stdout": out.getvalue(), "stderr": err.getvalue(),
                       "seconds": __import__("time").perf_counter() - start}
print(json.dumps(results))
"""


@dataclass
class Ran:
    returncode: int
    stdout: str
    stderr: str
    seconds: float  # the script's wall time, shown when its check fails


def group(script: str) -> str:
    """The script's xdist group: its top folder."""
    return script.split("/", 1)[0]


def run_group(root: Path, name: str) -> dict[str, Ran]:
    """The group's scripts, in ARGS's order, in one subprocess; outputs into root/<script>."""
    jobs = []
    for script, args in ARGS.items():
        if group(script) != name:
            continue
        tmp = root / script.replace("/", "_")
        tmp.mkdir()
        if script == "benchmarks/run_all.py":
            (tmp / "history.csv").write_text(HISTORY)
        jobs.append((script, [a.format(tmp=tmp) for a in args]))
    res = subprocess.run([sys.executable, "-c", DRIVER, json.dumps(jobs)], cwd=ROOT,
                         capture_output=True, text=True, timeout=TIMEOUT)  # fmt: skip
    assert res.returncode == 0, res.stderr[-3000:]
    results = json.loads(res.stdout.splitlines()[-1])
    return {s: Ran(**r) for s, r in results.items()}


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    """ran(group) -> (the outputs' root, script -> Ran): each group is run once, by the
    worker that gets its tests."""
    root, done = tmp_path_factory.mktemp("scripts"), {}

    def get(name: str) -> tuple[Path, dict[str, Ran]]:
        if name not in done:
            done[name] = run_group(root, name)
        return root, done[name]

    return get


HISTORY = ("date,commit,host_cpu,figure,value,unit\n"
           "2026-01-01T00:00:00,abc1234,some CPU,ns_step_ms,1.5,ms\n")
#: each script's arguments ({tmp}: its own output folder)
ARGS = {
    "benchmarks/bench_navier_stokes.py": ["bench", "--quick"],
    "benchmarks/bench_threads.py": ["--quick"],
    "benchmarks/bench_wake.py": ["--quick"],
    "benchmarks/bench_env.py": ["--quick"],
    "benchmarks/bench_coupled.py": ["--quick", "--out", "{tmp}"],
    "benchmarks/roofline.py": ["--quick"],
    "benchmarks/cost_growth.py": ["--quick"],
    "benchmarks/openfoam_fair.py": ["--quick", "--out", "{tmp}/FAIR.md"],
    # one section; the figures appended to an existing history file
    "benchmarks/run_all.py": ["--quick", "--only", "navier-stokes", "--out-dir", "{tmp}",
                              "--history", "{tmp}/history.csv"],
    "validation/cfl_study.py": ["--quick", "--out", "{tmp}/CFL_STUDY.md"],
    "validation/compare_controllers.py": ["--quick", "--out", "{tmp}/COMPARISON.md"],
    "validation/harsh_uncertainty.py": ["--quick"],
    "validation/robustness.py": ["--quick", "--out", "{tmp}/ROBUSTNESS.md"],
    "validation/control_map.py": ["--quick", "--spot-checks", "wake-oscillator", "--out",
                                  "{tmp}/CONTROL_MAP.md"],
    # after control_map: the quick map it wrote, beside the prediction
    "validation/rejection_check.py": ["--map", "{tmp}/../validation_control_map.py/map.csv",
                                      "--out", "{tmp}/REJECTION.md"],
    "validation/openfoam/compare.py": ["--quick"],
    "validation/openfoam/one_dof.py": ["--quick", "--out", "{tmp}/ONE_DOF.md"],
    "validation/openfoam/actuation.py": ["--quick", "--out", "{tmp}/actuation.json"],
    "validation/openfoam/forced_compare.py": ["--quick", "--out", "{tmp}/FORCED_OPENFOAM.md"],
}


def check_bench_navier_stokes(tmp: Path, out: str) -> None:
    assert "grid 32 x 16 = 512 cells" in out and "ms/step" in out and "peak RSS" in out


def check_bench_threads(tmp: Path, out: str) -> None:
    rows = [line for line in out.splitlines() if line.startswith("| 1 |")]
    assert rows and "bit-identical" in rows[0] and "DIFFER" not in out


def check_bench_wake(tmp: Path, out: str) -> None:
    assert "| scenarios/demo.yaml | 2 |" in out
    assert out.count("| scenarios/") == 5


def check_bench_env(tmp: Path, out: str) -> None:
    rows = [line.split(" | ") for line in out.splitlines() if line.startswith("| quick |")]
    assert [r[2] for r in rows] == ["1 env, 1 thread", "2 envs, 1 thread each",
                                    "1 env, 2 threads"]  # fmt: skip
    assert all(float(r[3].split(",")[0]) > 0 for r in rows) and rows[0][5] == "1.00x, 1.00x |"


def check_control_map(tmp: Path, out: str) -> None:
    with open(tmp / "map.csv") as f:
        rows = list(csv.DictReader(f))
    assert sorted(r["map"] for r in rows) == ["disturbance"] * 2 + ["plant"] * 2
    with open(tmp / "spot_checks.csv") as f:
        (spot,) = list(csv.DictReader(f))
    # a spot check on the map's own model at a map point is that point, to the digit
    same = next(r for r in rows if (r["map"], r["a"], r["b"]) == (spot["map"], spot["a"],
                                                                 spot["b"]))  # fmt: skip
    assert spot["nn-composite_suppression"] == same["nn-composite_suppression"]
    assert "in 3 of 3 (point, controller) pairs" in out
    assert (tmp / "control_map.png").stat().st_size > 10_000 and (tmp / "control_map.pdf").exists()


def check_rejection_check(tmp: Path, out: str) -> None:
    rows = [line for line in (tmp / "REJECTION.md").read_text().splitlines()
            if line.startswith("| ") and "of 4 |" in line]  # fmt: skip
    assert [r.split(" | ")[0] for r in rows] == ["| SMC", "| simple learning",
                                                 "| composite learning"]  # fmt: skip
    assert (tmp / "rejection.png").stat().st_size > 10_000 and (tmp / "rejection.pdf").exists()


def check_forced_compare(tmp: Path, out: str) -> None:
    text = (tmp / "FORCED_OPENFOAM.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| 1 | ")]
    assert [r.split(" | ")[1] for r in rows] == ["mean C_D", "C_L rms", "C_L amplitude at f",
                                                 "f_L / f"]  # fmt: skip
    assert "values agree within 3 %" in text and "t = 0.5-1" in text
    rotary = [r.split(" | ")[1] for r in text.splitlines() if r.startswith("| rotary | ")]
    assert rotary == ["mean C_D", "mean C_L", "C_L rms", "f_L D / U"]  # the entry's keys only
    assert text.count("C_L rms over the first and the second half of the window") == 2


def check_bench_coupled(tmp: Path, out: str) -> None:
    assert "| paper-free (tiny grid, --quick) | 1 |" in out and "Sweep skipped" in out
    assert (tmp / "paper-free.h5").is_file()


def check_roofline(tmp: Path, out: str) -> None:
    assert "STREAM triad" in out and "| **whole step** |" in out and "poisson solve" in out


def check_cost_growth(tmp: Path, out: str) -> None:
    assert "| 32 x 16 | 512 |" in out and "MB budget" in out


def check_openfoam_fair(tmp: Path, out: str) -> None:
    text = (tmp / "FAIR.md").read_text()
    assert "| 1 | vivsim (tiny grid, --quick, 1 thread) | 512 |" in text
    assert "OpenFOAM side was skipped" in out or "**" in text  # absent / installed


def check_run_all(tmp: Path, out: str) -> None:
    with open(tmp / "history.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows[0]["commit"] == "abc1234" and len(rows) > 1  # kept, then appended
    assert list(rows[0]) == ["date", "commit", "host_cpu", "figure", "value", "unit"]
    new = {r["figure"]: r for r in rows[1:]}
    assert {"ns_step_ms", "ns_wall_per_sim_s", "ns_peak_rss"} <= set(new)
    assert new["ns_step_ms"]["unit"] == "ms" and float(new["ns_step_ms"]["value"]) > 0
    assert len({r["date"] for r in rows[1:]}) == 1 and rows[1]["host_cpu"]
    text = (tmp / "RESULTS.md").read_text()
    assert "## Navier-Stokes solver" in text and "## Headline figures" in text


def check_cfl_study(tmp: Path, out: str) -> None:
    text = (tmp / "CFL_STUDY.md").read_text()
    assert "### fixed Re 150" in text and "### 2-DOF Ur 5, m* = 2" in text
    assert "Over both cases: **" in text


def check_compare_controllers(tmp: Path, out: str) -> None:
    with open(tmp / "COMPARISON.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    pairs = [(r["actuator"], r["controller"]) for r in rows]
    assert pairs == [*(("force", k) for k in ("none", "pid", "lqr", "smc", "nn-simple",
                                             "nn-composite")),
                     ("rotation", "pid"), ("rotation", "lqr"), ("rotation", "lqr-blind"),
                     ("jets", "pid"), ("jets", "lqr")]  # fmt: skip
    for r in rows:  # the flow actuators' power is the solver's, the force's u y'
        assert math.isfinite(float(r["power_mean"])) and float(r["command_peak"]) >= 0
    flow = [r for r in rows if r["actuator"] != "force"]
    assert all(abs(float(r["command_peak"])) <= (2.0 if r["actuator"] == "rotation" else 0.1)
               + 1e-12 for r in flow)  # fmt: skip
    text = (tmp / "COMPARISON.md").read_text()
    assert "the largest suppression per actuator" in text and "vivsim identify" in text


def check_harsh_uncertainty(tmp: Path, out: str) -> None:
    assert "free y_max/D" in out and "| nn-composite (robust) |" in out and "nan" not in out


def check_robustness(tmp: Path, out: str) -> None:
    with open(tmp / "draws.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1 and "nn-composite_suppression" in rows[0]
    assert (tmp / "robustness.png").stat().st_size > 0
    assert "## Fixed cases" in (tmp / "ROBUSTNESS.md").read_text()


def check_openfoam_compare(tmp: Path, out: str) -> None:
    assert "vivsim navier-stokes:" in out
    assert "OpenFOAM side was skipped" in out or "speed-up" in out


def check_openfoam_one_dof(tmp: Path, out: str) -> None:
    assert "OpenFOAM side was skipped" in out
    assert "| vivsim |" in (tmp / "ONE_DOF.md").read_text()
    assert (tmp / "validation-1dof-ur05.00.h5").is_file()


def check_openfoam_actuation(tmp: Path, out: str) -> None:
    assert "self-check passed" in out
    entry = json.loads((tmp / "actuation.json").read_text())["synthetic"]
    assert entry["shedding"] and entry["n_lift_cycles"] >= 10


SCRIPTS = {
    "benchmarks/bench_navier_stokes.py": check_bench_navier_stokes,
    "benchmarks/bench_threads.py": check_bench_threads,
    "benchmarks/bench_wake.py": check_bench_wake,
    "benchmarks/bench_env.py": check_bench_env,
    "benchmarks/bench_coupled.py": check_bench_coupled,
    "benchmarks/roofline.py": check_roofline,
    "benchmarks/cost_growth.py": check_cost_growth,
    "benchmarks/openfoam_fair.py": check_openfoam_fair,
    "benchmarks/run_all.py": check_run_all,
    "validation/cfl_study.py": check_cfl_study,
    "validation/compare_controllers.py": check_compare_controllers,
    "validation/harsh_uncertainty.py": check_harsh_uncertainty,
    "validation/robustness.py": check_robustness,
    "validation/control_map.py": check_control_map,
    "validation/rejection_check.py": check_rejection_check,
    "validation/openfoam/compare.py": check_openfoam_compare,
    "validation/openfoam/one_dof.py": check_openfoam_one_dof,
    "validation/openfoam/actuation.py": check_openfoam_actuation,
    "validation/openfoam/forced_compare.py": check_forced_compare,
}


def test_every_script_is_checked():
    found = {str(p.relative_to(ROOT)) for d in ("benchmarks", "validation")
             for p in (ROOT / d).rglob("*.py") if p.name != "harness.py"
             and not (p.parent / "system").is_dir()}  # an OpenFOAM case's own helper
    assert found == set(SCRIPTS) == set(ARGS)


@pytest.mark.parametrize("script", [pytest.param(s, marks=pytest.mark.xdist_group(group(s)))
                                    for s in SCRIPTS])  # fmt: skip
def test_quick(script, ran):
    root, results = ran(group(script))
    res = results[script]
    assert res.returncode == 0, (f"{script} {ARGS[script]} ({res.seconds:.1f} s):\n"
                                 f"{res.stdout}\n{res.stderr}")  # fmt: skip
    SCRIPTS[script](root / script.replace("/", "_"), res.stdout)


def test_thread_sweep_names_the_default_for_each_grid():
    """bench_threads.py --sweep --quick: one row per grid with the default's thread count
    (the quick grid lies below the crossover: one thread)."""
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_threads.py"),
                           "--sweep", "--quick"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = [line.split(" | ") for line in done.stdout.splitlines() if line.startswith("| 32 x 16")]
    assert len(rows) == 1 and rows[0][-1].strip(" |") == "1"
