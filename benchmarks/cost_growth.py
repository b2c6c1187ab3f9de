"""Cost growth with the grid (issue 13): 10k to 400k cells, one core, and peak memory.

    python benchmarks/cost_growth.py [--quick]

Each grid runs in a fresh process (bench_navier_stokes.py child: warm Numba cache, 50
steps past the impulsive start, then timed steps), one thread. Reported per grid: ms per
step, ns per cell and step, dt, wall s per simulated s and the process's peak RSS. Fitted
(least squares in log-log): the exponent of ms/step against cells, and of wall s per
simulated s (dt shrinks with the cell size too); memory per cell is the slope of peak RSS
against cells. Last, the peak RSS of a whole `vivsim run` on the default grid (the
validation base, 2-DOF, 10 s, checkpoints and output on), the issue's 250 MB budget:
twice in a fresh Numba cache, so that the first run includes compiling the kernels
(once per install and solver revision) and the second is what every later run costs.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
#: (n_theta, n_r): 11k to 405k cells, the default (256 x 176) in the middle
GRIDS = [(128, 88), (192, 132), (256, 176), (384, 264), (512, 352), (768, 528)]
#: 250 MB for a default-grid run (issue 13)
RSS_BUDGET_MB = 250.0


def one_grid(n_theta: int, n_r: int) -> dict:
    steps = max(40, int(4e7 / (n_theta * n_r)))
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
    cmd = [sys.executable, str(HERE / "bench_navier_stokes.py"), "child", "--n-theta",
           str(n_theta), "--n-r", str(n_r), "--steps", str(steps), "--kind", "run"]  # fmt: skip
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT, check=True)
    return {**json.loads(res.stdout.strip().splitlines()[-1]), "steps": steps}


def run_rss_mb() -> tuple[float, float]:
    """Peak RSS (MB) of `vivsim run` on the default grid, 10 s, in a child process with a
    fresh Numba cache: (first run, compiling; second run, cached kernels)."""
    peaks = []
    with tempfile.TemporaryDirectory() as tmp:
        vivsim = str(Path(sys.executable).with_name("vivsim"))
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "numba"))
        for k in range(2):
            cmd = [vivsim, "run", "validation-sweep-base", "--end", "10",
                   "--out", str(Path(tmp) / f"run{k}.h5"), "--threads", "1", "-q"]  # fmt: skip
            code = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, "
                    "capture_output=True); print(resource.getrusage("
                    "resource.RUSAGE_CHILDREN).ru_maxrss)")  # one child each: its own peak
            res = subprocess.run([sys.executable, "-c", code, *cmd], cwd=ROOT, env=env,
                                 check=True, capture_output=True, text=True)  # fmt: skip
            peaks.append(int(res.stdout.split()[-1]) * 1024 / 1e6)  # KiB -> MB
    return peaks[0], peaks[1]


def slope(x, y) -> float:
    return float(np.polyfit(x, y, 1)[0])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="the three smallest grids only")
    a = ap.parse_args(argv)
    grids = GRIDS[:3] if a.quick else GRIDS
    first, whole = run_rss_mb()
    rows = [one_grid(*g) for g in grids]
    print("| grid | cells | dt | ms/step | ns/cell/step | wall s per simulated s "
          "| peak RSS (MB) |")
    print("|---|---|---|---|---|---|---|")
    for (nt, nr), r in zip(grids, rows):
        print(f"| {nt} x {nr} | {r['cells']} | {r['dt']:.5f} | {r['step_ms']:.2f} | "
              f"{1e6 * r['step_ms'] / r['cells']:.1f} | {r['wall_per_sim_s']:.3f} | "
              f"{r['peak_rss_mb'] * 1024**2 / 1e6:.0f} |")  # fmt: skip
    cells = np.array([r["cells"] for r in rows], dtype=float)
    step = np.array([r["step_ms"] for r in rows])
    per_sim = np.array([r["wall_per_sim_s"] for r in rows])
    rss = np.array([r["peak_rss_mb"] for r in rows]) * 1024**2 / 1e6  # the child's MiB -> MB
    print(f"\nFitted: ms/step ~ cells^{slope(np.log(cells), np.log(step)):.2f}; wall s per "
          f"simulated s ~ cells^{slope(np.log(cells), np.log(per_sim)):.2f} (dt ~ cell size); "
          f"peak RSS {1e3 * slope(cells, rss):.2f} kB per cell above "
          f"{rss[0] - slope(cells, rss) * cells[0]:.0f} MB of interpreter and libraries."
          )  # fmt: skip
    verdict = "within" if whole <= RSS_BUDGET_MB else "above"
    print(f"\n`vivsim run validation-sweep-base --end 10` (default grid, 2-DOF, output and "
          f"checkpoints on): peak RSS {whole:.0f} MB with the kernels cached (every run after "
          f"the first), {verdict} the {RSS_BUDGET_MB:.0f} MB budget; {first:.0f} MB for the "
          "first run in a fresh Numba cache, which compiles them (once per install and "
          "solver revision).")


if __name__ == "__main__":
    main()
