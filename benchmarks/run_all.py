"""`make bench`: every benchmark, results written to benchmarks/RESULTS.md.

    python benchmarks/run_all.py [--quick] [--skip-sweep]

Sections: the machine; the Navier-Stokes solver (bench_navier_stokes.py bench: cells,
dt, cell-updates/s, wall s per simulated s, cold-cache compile, warm start-up, peak
memory); the step's roofline (roofline.py); cost growth over 11k-406k cells and the peak
memory of a run (cost_growth.py); ms per step on 1, 2, ... threads and two runs sharing the
machine (bench_threads.py); vivsim against OpenFOAM in developed flow on the same cores
(openfoam/fair.py; skipped where OpenFOAM is not installed);
the wake-oscillator model; the coupled runs (one 200 s free-vibration run on the default
grid and the Ur 3..9 sweep with --jobs 2, from bench_coupled.py).
Setup, warm-up (compilation) and run time are reported separately.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def machine() -> str:
    import numba
    import numpy
    import scipy

    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"- date: {datetime.datetime.now().isoformat(timespec='seconds')}\n"
        f"- CPU: {cpu}, {os.cpu_count()} cores; Python {platform.python_version()}, "
        f"numpy {numpy.__version__}, scipy {scipy.__version__}, numba {numba.__version__}\n"
    )


def run(cmd: list[str], timeout: float) -> str:
    """The command's output (for RESULTS.md); says on stderr when it starts and ends."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    name = " ".join(Path(c).name if i < 2 else c for i, c in enumerate(cmd[1:], 1))
    start = time.perf_counter()
    print(f"[{time.strftime('%H:%M:%S')}] {name} ...", file=sys.stderr, flush=True)
    try:
        res = subprocess.run(
            cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout, env=env
        )
    except subprocess.TimeoutExpired:
        return f"(timed out after {timeout:.0f} s: {' '.join(cmd)})\n"
    out = res.stdout.strip()
    if res.returncode != 0:
        out += f"\n(exit {res.returncode}) {res.stderr.strip()[-2000:]}"
    print(f"[{time.strftime('%H:%M:%S')}] {name}: done in {time.perf_counter() - start:.0f} s "
          f"(exit {res.returncode})", file=sys.stderr, flush=True)
    return out + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="short runs only")
    ap.add_argument("--skip-sweep", action="store_true", help="no 13-point sweep")
    args = ap.parse_args(argv)
    py = sys.executable
    parts = [
        "# vivsim benchmarks\n",
        "Produced by `make bench` (`python benchmarks/run_all.py`).\n",
        "## Machine\n",
        machine(),
    ]
    ns = [py, "benchmarks/bench_navier_stokes.py", "bench"]
    parts += [
        "\n## Navier-Stokes solver, default grid (one core)\n",
        f"`{' '.join(ns[1:])}`\n\n```\n",
        run(ns, 1800),
        "```\n",
    ]
    roof = [py, "benchmarks/roofline.py"] + (["--steps", "50"] if args.quick else [])
    parts += [
        "\n## Roofline of the step (one core)\n",
        f"`{' '.join(roof[1:])}`\n\n",
        run(roof, 1800),
    ]
    growth = [py, "benchmarks/cost_growth.py"] + (["--quick"] if args.quick else [])
    parts += [
        "\n## Cost growth with the grid, and peak memory\n",
        f"`{' '.join(growth[1:])}`\n\n",
        run(growth, 3600),
    ]
    threads = [py, "benchmarks/bench_threads.py"] + (["--quick"] if args.quick else [])
    one_run, two_runs = run(threads, 1800), run(threads + ["--pair"], 1800)
    pair_text = "\nTwo runs sharing the machine (the waiting policy's cost, `--pair`):\n\n"
    parts += [
        "\n## Threads in one run (`fluid.threads`, `--threads`), default grid\n",
        f"`{' '.join(threads[1:])}`\n\n", one_run, pair_text, two_runs,
    ]
    _write(HERE / "THREADS.md", "# Threads in one run (`fluid.threads`, `--threads`), default "
           f"grid\n\nFrom `make bench` on {time.strftime('%Y-%m-%d %H:%M')} "
           f"(`{' '.join(threads[1:])}` and `--pair`)\n\n" + one_run + pair_text + two_runs)
    fair = [py, "benchmarks/openfoam/fair.py"] + (["--of-ends", "0.5,1", "--vivsim-ends",
                                                   "2,4", "--repeats", "1"] if args.quick else [])
    parts += [
        "\n## Side by side with OpenFOAM, developed flow, same cores (the fair way)\n",
        f"`{' '.join(fair[1:])}` (also written to `benchmarks/openfoam/FAIR.md`)\n\n",
        run(fair, 3600),
    ]
    of = [py, "benchmarks/openfoam/compare.py", "--end", "2" if args.quick else "5"]
    parts += [
        "\n## Side by side with OpenFOAM from rest (same flow, one core each; the first "
        "milestone's measurement, kept for comparison)\n",
        f"`{' '.join(of[1:])}`\n\n```\n",
        run(of, 3600),
        "```\n",
    ]
    parts += [
        "\n## Wake oscillator and the structure/controller loop\n",
        run([py, "benchmarks/bench_wake.py"], 600),
    ]
    coupled = [py, "benchmarks/bench_coupled.py"]
    if args.quick:
        coupled.append("--quick")
    if args.skip_sweep or args.quick:
        coupled.append("--skip-sweep")
    parts += ["\n## Coupled fluid-structure runs\n", run(coupled, 6 * 3600)]
    extra = HERE / "NS_RESULTS.md"
    if extra.exists():
        parts += ["\n---\n\n", extra.read_text()]
    text = "".join(parts)
    _write(HERE / "RESULTS.md", text)
    print(text)


def _write(path: Path, text: str) -> None:
    """path <- text, atomically (a temporary name, then renamed)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


if __name__ == "__main__":
    main()
