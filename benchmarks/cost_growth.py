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

--quick: one tiny grid (32 x 16), 5 timed steps, no fit, and one `vivsim run` of 0.1 s
in the existing Numba cache (no compile).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import bench_navier_stokes
import harness
import numpy as np

#: (n_theta, n_r): 11k to 405k cells, the default (256 x 176) in the middle
GRIDS = [(128, 88), (192, 132), (256, 176), (384, 264), (512, 352), (768, 528)]
QUICK_GRIDS = [(32, 16)]
#: 250 MB for a default-grid run (issue 13)
RSS_BUDGET_MB = 250.0


def one_grid(n_theta: int, n_r: int, quick: bool = False) -> dict:
    steps = 5 if quick else max(40, int(4e7 / (n_theta * n_r)))
    cmd = bench_navier_stokes.child_cmd(n_theta, n_r, steps, warmup=5 if quick else 50)
    return {**harness.child_json(cmd, threads=1), "steps": steps}


def run_rss_mb(quick: bool = False) -> tuple[float | None, float]:
    """Peak RSS (MB) of `vivsim run` on the default grid, 10 s, each run in a child process
    of its own, in a fresh Numba cache: (first run, compiling; second run, cached kernels).
    --quick: one run of 0.1 s in the existing cache, (None, its peak)."""
    peaks = []
    with tempfile.TemporaryDirectory() as tmp:
        vivsim = str(Path(sys.executable).with_name("vivsim"))
        extra = {} if quick else {"NUMBA_CACHE_DIR": str(Path(tmp) / "numba")}
        env = harness.child_env(**extra)
        for k in range(1 if quick else 2):
            cmd = [vivsim, "run", "validation-sweep-base", "--end", "0.1" if quick else "10",
                   "--out", str(Path(tmp) / f"run{k}.h5"), "--threads", "1", "-q"]  # fmt: skip
            # one child each, run by a python of its own, reporting that child's peak
            code = ("import subprocess, sys; sys.path.insert(0, sys.argv[1]); import harness; "
                    "subprocess.run(sys.argv[2:], check=True, capture_output=True); "
                    "print(harness.peak_rss_mb('children'))")  # fmt: skip
            res = harness.run_child([sys.executable, "-c", code, str(harness.ROOT / "benchmarks"),
                                     *cmd], env=env, check=True)  # fmt: skip
            peaks.append(float(res.stdout.split()[-1]))
    return (None, peaks[0]) if quick else (peaks[0], peaks[1])


def slope(x, y) -> float:
    return float(np.polyfit(x, y, 1)[0])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true",
                    help="one tiny grid, 5 steps; one 0.1 s run, no compile")
    a = ap.parse_args(argv)
    grids = QUICK_GRIDS if a.quick else GRIDS
    first, whole = run_rss_mb(a.quick)
    rows = [one_grid(*g, quick=a.quick) for g in grids]
    print("| grid | cells | dt | ms/step | ns/cell/step | wall s per simulated s "
          "| peak RSS (MB) |")
    print("|---|---|---|---|---|---|---|")
    for (nt, nr), r in zip(grids, rows):
        print(f"| {nt} x {nr} | {r['cells']} | {r['dt']:.5f} | {r['step_ms']:.2f} | "
              f"{1e6 * r['step_ms'] / r['cells']:.1f} | {r['wall_per_sim_s']:.3f} | "
              f"{r['peak_rss_mb']:.0f} |")  # fmt: skip
    cells = np.array([r["cells"] for r in rows], dtype=float)
    step = np.array([r["step_ms"] for r in rows])
    per_sim = np.array([r["wall_per_sim_s"] for r in rows])
    rss = np.array([r["peak_rss_mb"] for r in rows])
    exponent = slope(np.log(cells), np.log(step)) if len(rows) > 1 else None
    if exponent is None:
        print("\nNo fit: one grid (--quick).")
    else:
        print(f"\nFitted: ms/step ~ cells^{exponent:.2f}; wall s per "
              f"simulated s ~ cells^{slope(np.log(cells), np.log(per_sim)):.2f} (dt ~ cell "
              f"size); peak RSS {1e3 * slope(cells, rss):.2f} kB per cell above "
              f"{rss[0] - slope(cells, rss) * cells[0]:.0f} MB of interpreter and libraries."
              )  # fmt: skip
    verdict = "within" if whole <= RSS_BUDGET_MB else "above"
    end = "0.1" if a.quick else "10"
    print(f"\n`vivsim run validation-sweep-base --end {end}` (default grid, 2-DOF, output and "
          f"checkpoints on): peak RSS {whole:.0f} MB with the kernels cached (every run after "
          f"the first), {verdict} the {RSS_BUDGET_MB:.0f} MB budget; "
          + ("the first run in a fresh Numba cache skipped (--quick)." if first is None else
             f"{first:.0f} MB for the first run in a fresh Numba cache, which compiles them "
             "(once per install and solver revision)."))
    if exponent is not None:
        harness.figure("cost_exponent_ms_per_step_vs_cells", exponent, "-")
    harness.figure("run_peak_rss_cached", whole, "MB")
    if first is not None:
        harness.figure("run_peak_rss_first_compile", first, "MB")


if __name__ == "__main__":
    main()
