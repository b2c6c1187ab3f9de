"""validation/openfoam/actuation.py's solver facts of a restarted OpenFOAM run: every
segment's log counts (a copy of one counts once), so the time reached and the wall time
per simulated time unit describe the whole run, not its first segment."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "validation" / "openfoam"))

import actuation  # noqa: E402


def solver_log(path: Path, times: list[float], clock: float) -> None:
    lines = ["Build  : 1912", "Arch   : LSB;label=32;scalar=64"]
    for t in times:
        lines += [f"Time = {t:g}", "", "Courant Number mean: 0.01 max: 0.5",
                  f"ExecutionTime = {clock:g} s  ClockTime = {clock:g} s"]
    path.write_text("\n".join(lines) + "\n")


def gnu_time(path: Path, wall: str) -> None:
    path.write_text(f"\tElapsed (wall clock) time (h:mm:ss or m:ss): {wall}\n"
                    "\tMaximum resident set size (kbytes): 150000\n")


def test_a_restarted_run_counts_each_segment_once(tmp_path):
    run = tmp_path / "rotaryOscillationRe100"
    (run / "system").mkdir(parents=True)
    (run / "system" / "controlDict").write_text("deltaT 0.5;\nendTime 170;\n")
    first = [0.5 * k for k in range(1, 221)]  # 0.5 ... 110
    solver_log(run / "log.pimpleFoam", first, 2560)
    solver_log(run / "log.pimpleFoam.0-110", first, 2560)  # a copy kept beside it
    gnu_time(run / "log.time", "42:40")
    solver_log(run / "log.pimpleFoam.restart100", [100 + 0.5 * k for k in range(1, 141)], 1240)
    gnu_time(run / "log.time.restart100", "20:40")
    info = actuation.log_info(run, 70.0)
    assert info["t_end_reached"] == 170.0
    assert info["segments"] == [[0.5, 110.0], [100.5, 170.0]]
    assert info["wall_time_s"] == pytest.approx(2560 + 1240)
    assert info["wall_s_per_time_unit"] == pytest.approx(3800 / (110 + 70))
    assert info["clock_time_s"] == pytest.approx(3800)
