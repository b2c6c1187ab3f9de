"""Every script of benchmarks/ and validation/ runs in --quick (seconds each, a subprocess
from the repository root, its output into tmp_path) and prints or writes what it should.

The whole file takes ~40 s on 2 cores with the Numba cache warm; the first script after a
kernel change compiles the kernels once (~40 s more).
"""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TIMEOUT = 600  # s: room for one cold Numba compile


def run(script: str, *args: str) -> subprocess.CompletedProcess:
    res = subprocess.run([sys.executable, script, *map(str, args)], cwd=ROOT,
                         capture_output=True, text=True, timeout=TIMEOUT)
    assert res.returncode == 0, f"{script} {' '.join(map(str, args))}:\n{res.stdout}\n{res.stderr}"
    return res


def check_bench_navier_stokes(tmp: Path) -> None:
    out = run("benchmarks/bench_navier_stokes.py", "bench", "--quick").stdout
    assert "grid 32 x 16 = 512 cells" in out and "ms/step" in out and "peak RSS" in out


def check_bench_threads(tmp: Path) -> None:
    out = run("benchmarks/bench_threads.py", "--quick").stdout
    rows = [line for line in out.splitlines() if line.startswith("| 1 |")]
    assert rows and "bit-identical" in rows[0] and "DIFFER" not in out


def check_bench_wake(tmp: Path) -> None:
    out = run("benchmarks/bench_wake.py", "--quick").stdout
    assert "| scenarios/demo.yaml | 2 |" in out
    assert out.count("| scenarios/") == 5


def check_bench_coupled(tmp: Path) -> None:
    out = run("benchmarks/bench_coupled.py", "--quick", "--out", tmp).stdout
    assert "| paper-free (tiny grid, --quick) | 1 |" in out and "Sweep skipped" in out
    assert (tmp / "paper-free.h5").is_file()


def check_roofline(tmp: Path) -> None:
    out = run("benchmarks/roofline.py", "--quick").stdout
    assert "STREAM triad" in out and "| **whole step** |" in out and "poisson solve" in out


def check_cost_growth(tmp: Path) -> None:
    out = run("benchmarks/cost_growth.py", "--quick").stdout
    assert "| 32 x 16 | 512 |" in out and "MB budget" in out


def check_openfoam_fair(tmp: Path) -> None:
    res = run("benchmarks/openfoam_fair.py", "--quick", "--out", tmp / "FAIR.md")
    text = (tmp / "FAIR.md").read_text()
    assert "| 1 | vivsim (tiny grid, --quick, 1 thread) | 512 |" in text
    assert "OpenFOAM side was skipped" in res.stdout or "**" in text  # absent / installed


def check_run_all(tmp: Path) -> None:
    """--quick --only one section; the figures appended to an existing history file."""
    history = tmp / "history.csv"
    history.write_text("date,commit,host_cpu,figure,value,unit\n"
                       "2026-01-01T00:00:00,abc1234,some CPU,ns_step_ms,1.5,ms\n")
    run("benchmarks/run_all.py", "--quick", "--only", "navier-stokes", "--out-dir", tmp,
        "--history", history)
    with open(history, newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows[0]["commit"] == "abc1234" and len(rows) > 1  # kept, then appended
    assert list(rows[0]) == ["date", "commit", "host_cpu", "figure", "value", "unit"]
    new = {r["figure"]: r for r in rows[1:]}
    assert {"ns_step_ms", "ns_wall_per_sim_s", "ns_peak_rss"} <= set(new)
    assert new["ns_step_ms"]["unit"] == "ms" and float(new["ns_step_ms"]["value"]) > 0
    assert len({r["date"] for r in rows[1:]}) == 1 and rows[1]["host_cpu"]
    text = (tmp / "RESULTS.md").read_text()
    assert "## Navier-Stokes solver" in text and "## Headline figures" in text


def check_cfl_study(tmp: Path) -> None:
    run("validation/cfl_study.py", "--quick", "--out", tmp / "CFL_STUDY.md")
    text = (tmp / "CFL_STUDY.md").read_text()
    assert "### fixed Re 150" in text and "### 2-DOF Ur 5, m* = 2" in text
    assert "Over both cases: **" in text


def check_compare_controllers(tmp: Path) -> None:
    run("validation/compare_controllers.py", "--quick", "--out", tmp / "COMPARISON.md")
    with open(tmp / "COMPARISON.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["controller"] for r in rows] == ["none", "pid", "lqr", "smc", "nn-simple",
                                               "nn-composite"]
    assert "the largest suppression is" in (tmp / "COMPARISON.md").read_text()


def check_harsh_uncertainty(tmp: Path) -> None:
    out = run("validation/harsh_uncertainty.py", "--quick").stdout
    assert "free y_max/D" in out and "| nn-composite (robust) |" in out and "nan" not in out


def check_robustness(tmp: Path) -> None:
    out = tmp / "ROBUSTNESS.md"
    run("validation/robustness.py", "--quick", "--out", out)
    with open(tmp / "draws.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1 and "nn-composite_suppression" in rows[0]
    assert (tmp / "robustness.png").stat().st_size > 0
    assert "## Fixed cases" in out.read_text()


def check_openfoam_compare(tmp: Path) -> None:
    out = run("validation/openfoam/compare.py", "--quick").stdout
    assert "vivsim navier-stokes:" in out
    assert "OpenFOAM side was skipped" in out or "speed-up" in out


def check_openfoam_one_dof(tmp: Path) -> None:
    res = run("validation/openfoam/one_dof.py", "--quick", "--out", tmp / "ONE_DOF.md")
    assert "OpenFOAM side was skipped" in res.stdout
    assert "| vivsim |" in (tmp / "ONE_DOF.md").read_text()
    assert (tmp / "validation-1dof-ur05.00.h5").is_file()


SCRIPTS = {
    "benchmarks/bench_navier_stokes.py": check_bench_navier_stokes,
    "benchmarks/bench_threads.py": check_bench_threads,
    "benchmarks/bench_wake.py": check_bench_wake,
    "benchmarks/bench_coupled.py": check_bench_coupled,
    "benchmarks/roofline.py": check_roofline,
    "benchmarks/cost_growth.py": check_cost_growth,
    "benchmarks/openfoam_fair.py": check_openfoam_fair,
    "benchmarks/run_all.py": check_run_all,
    "validation/cfl_study.py": check_cfl_study,
    "validation/compare_controllers.py": check_compare_controllers,
    "validation/harsh_uncertainty.py": check_harsh_uncertainty,
    "validation/robustness.py": check_robustness,
    "validation/openfoam/compare.py": check_openfoam_compare,
    "validation/openfoam/one_dof.py": check_openfoam_one_dof,
}


def test_every_script_is_checked():
    found = {str(p.relative_to(ROOT)) for d in ("benchmarks", "validation")
             for p in (ROOT / d).rglob("*.py") if p.name != "harness.py"}
    assert found == set(SCRIPTS)


@pytest.mark.parametrize("script", list(SCRIPTS))
def test_quick(script, tmp_path):
    SCRIPTS[script](tmp_path)
