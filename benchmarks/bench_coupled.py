"""Coupled Navier-Stokes + structure runs: wall time of one 200 s free-vibration run on the
default grid (the paper's case), and of the Ur 3..9 validation sweep (13 points, --jobs 2).

    python benchmarks/bench_coupled.py [--quick] [--skip-sweep] [--out DIR]

Prints Markdown. Peak memory is the resident high-water mark of the run's process. The
sweep's directory (DIR/sweep, DIR default results/bench) is emptied first: `vivsim sweep`
would reuse its runs. --quick: 1 simulated s on the tiny grid, no sweep, DIR a temporary
directory unless given.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

import harness

QUICK_END = 1.0


def one_run(out: Path, end: float | None, quick: bool) -> dict:
    """Run the paper's free-vibration case in a child process (fresh memory accounting)."""
    cmd = [sys.executable, __file__, "--child", str(out), "--end", repr(end)]
    return harness.child_json(cmd + (["--quick"] if quick else []))


def _child(out: Path, end: float | None, quick: bool) -> None:
    t0 = time.perf_counter()
    from vivsim.scenario import load
    from vivsim.simulation import runner

    loaded = load(harness.ROOT / "scenarios/paper-free.yaml")
    if quick:
        loaded = harness.shortened(loaded, end)
    path, summary, sim = runner.run(loaded, out=out / "paper-free.h5", end=end)
    print(json.dumps(dict(wall=time.perf_counter() - t0, loop=sim.wall_time,
                          steps=sim.step_index, dt=sim.dt, end=sim.t,
                          rss_mb=harness.peak_rss_mb(), y_max=summary["y_max"],
                          x_amp=summary["x_amplitude"], f=summary["f_y/f_n"])))  # fmt: skip


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    ap.add_argument("--skip-sweep", action="store_true")
    ap.add_argument("--out", type=Path, default=None, help="default results/bench")
    ap.add_argument("--child", type=Path, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--end", type=lambda v: None if v == "None" else float(v), default=None,
                    help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        return _child(args.child, args.end, args.quick)
    out = harness.output_dir(args.out, harness.RESULTS / "bench", args.quick, "bench-coupled")
    for f in out.glob("*.h5"):
        f.unlink()  # measure, do not reuse
    r = one_run(out, QUICK_END if args.quick else None, args.quick)
    grid = "tiny grid, --quick" if args.quick else "default grid"
    print(
        "| run | simulated s | steps | dt | wall s (total) | wall s (loop) | "
        "wall s per simulated s | peak RSS MB |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    print(
        f"| paper-free ({grid}) | {r['end']:.0f} | {r['steps']} | {r['dt']:.5f} | "
        f"{r['wall']:.1f} | {r['loop']:.1f} | {r['loop'] / r['end']:.3f} | {r['rss_mb']:.0f} |"
    )
    print(f"\ny_max/D = {r['y_max']:.3f}, x'/D = {r['x_amp']:.4f}, f_y/f_n = {r['f']:.3f}\n")
    harness.figure("coupled_wall_per_sim_s", r["loop"] / r["end"], "s/s")
    harness.figure("coupled_peak_rss", r["rss_mb"], "MB")
    if args.quick:
        print("Sweep skipped (--quick).")
    elif not args.skip_sweep:
        # the sweep reuses the completed runs of the same solver revision in its output
        # directory: the benchmark's own directory is emptied so that every point is run
        shutil.rmtree(out / "sweep", ignore_errors=True)
        cmd = [sys.executable, "-m", "vivsim.cli", "sweep", "--ur", "3:9", "--base",
               str(harness.ROOT / "scenarios/validation-sweep-base.yaml"), "--jobs", "2",
               "--out", str(out / "sweep"), "-q"]  # fmt: skip
        res = harness.run_child(cmd)
        print(
            f"Sweep Ur 3..9 (13 points, m* = 2.56, --jobs 2): {res.wall_s / 60:.1f} min wall "
            f"(exit {res.returncode}).\n"
        )
        print("```\n" + res.stdout.strip() + "\n```")
        if res.ok:
            harness.figure("sweep_13_points_wall", res.wall_s / 60, "min")
    print(f"\n(peak RSS of this driver {harness.peak_rss_mb():.0f} MB)")


if __name__ == "__main__":
    main()
