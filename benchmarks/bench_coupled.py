"""Coupled Navier-Stokes + structure runs: wall time of one 200 s free-vibration run on the
default grid (the paper's case), and of the Ur 3..9 validation sweep (13 points, --jobs 2).

    python benchmarks/bench_coupled.py [--quick] [--skip-sweep] [--out DIR]

Prints Markdown. Peak memory is the resident high-water mark of the run's process. The
sweep's directory (DIR/sweep) is emptied first: `vivsim sweep` would reuse its runs.
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def one_run(out: Path, end: float | None) -> dict:
    """Run the paper's free-vibration case in a child process (fresh memory accounting)."""
    code = f"""
import json, resource, time
from vivsim import runner
from vivsim.scenario import load
t0 = time.perf_counter()
loaded = load({str(ROOT / "scenarios/paper-free.yaml")!r})
path, summary, sim = runner.run(loaded, out={str(out / "paper-free.h5")!r}, end={end!r})
print(json.dumps(dict(wall=time.perf_counter() - t0, loop=sim.wall_time, steps=sim.step_index,
      dt=sim.dt, end=sim.t, rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
      y_max=summary['y_max'], x_amp=summary['x_amplitude'], f=summary['f_y/f_n'])))
"""
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    if res.returncode != 0:
        raise SystemExit(res.stderr)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--skip-sweep", action="store_true")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "bench")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for f in args.out.glob("*.h5"):
        f.unlink()  # measure, do not reuse
    end = 20.0 if args.quick else None
    r = one_run(args.out, end)
    print(
        "| run | simulated s | steps | dt | wall s (total) | wall s (loop) | "
        "wall s per simulated s | peak RSS MB |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    print(
        f"| paper-free (default grid) | {r['end']:.0f} | {r['steps']} | {r['dt']:.5f} | "
        f"{r['wall']:.1f} | {r['loop']:.1f} | {r['loop'] / r['end']:.3f} | {r['rss_mb']:.0f} |"
    )
    print(f"\ny_max/D = {r['y_max']:.3f}, x'/D = {r['x_amp']:.4f}, f_y/f_n = {r['f']:.3f}\n")
    if not args.skip_sweep:
        # the sweep reuses the completed runs of the same solver revision in its output
        # directory: the benchmark's own directory is emptied so that every point is run
        shutil.rmtree(args.out / "sweep", ignore_errors=True)
        t0 = time.perf_counter()
        cmd = [
            sys.executable,
            "-m",
            "vivsim.cli",
            "sweep",
            "--ur",
            "3:9",
            "--base",
            str(ROOT / "scenarios/validation-sweep-base.yaml"),
            "--jobs",
            "2",
            "--out",
            str(args.out / "sweep"),
            "-q",
        ]
        res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        wall = time.perf_counter() - t0
        print(
            f"Sweep Ur 3..9 (13 points, m* = 2.56, --jobs 2): {wall / 60:.1f} min wall "
            f"(exit {res.returncode}).\n"
        )
        print("```\n" + res.stdout.strip() + "\n```")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\n(peak RSS of this driver {rss:.0f} MB)")


if __name__ == "__main__":
    main()
