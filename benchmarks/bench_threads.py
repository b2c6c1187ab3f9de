"""Wall time per Navier-Stokes step on 1, 2, ... threads (`fluid.threads`), default grid.

    python benchmarks/bench_threads.py [--n-theta 256 --n-r 176] [--steps 200] [--quick]

One process; one model per thread count, each from the same state: the impulsive start,
then `--warmup` steps (compilation and the start's transient; a developed wake is not
needed for the cost of a step), then `--steps` timed steps. Compile time is not in the
step time (it is reported apart). Also checks that every thread count ends with the same
fields as one thread, bit for bit. Prints Markdown. Timings mean something only on an
otherwise idle machine; --quick (2 steps) only shows that the script runs.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def thread_counts(cores: int) -> list[int]:
    """1, 2, 4, ... up to the cores, and the cores themselves."""
    counts, n = [], 1
    while n < cores:
        counts.append(n)
        n *= 2
    return counts + [cores]


def measure(threads: int, args) -> dict:
    from vivsim.fluid.base import BodyMotion
    from vivsim.fluid.navier_stokes import NavierStokes

    t0 = time.perf_counter()
    model = NavierStokes(150.0, n_theta=args.n_theta, n_r=args.n_r, threads=threads)
    dt = model.stable_dt()
    model.set_time_step(dt)
    setup = time.perf_counter() - t0
    body = BodyMotion()
    for n in range(args.warmup):
        model.advance(n * dt, dt, body)
    start = time.perf_counter()
    for n in range(args.warmup, args.warmup + args.steps):
        model.advance(n * dt, dt, body)
    per_step = (time.perf_counter() - start) / args.steps
    return {"threads": model.threads, "setup_s": setup, "step_ms": 1e3 * per_step,
            "cells": model.mesh.cells, "state": model.state()}  # fmt: skip


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-theta", type=int, default=256)
    ap.add_argument("--n-r", type=int, default=176)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--quick", action="store_true", help="2 warm-up and 2 timed steps")
    args = ap.parse_args(argv)
    if args.quick:
        args.steps, args.warmup = 2, 2
    sys.path.insert(0, ROOT)
    import numba

    from vivsim.fluid.ns_parameters import available_cores

    cores = min(available_cores(), numba.config.NUMBA_NUM_THREADS)
    t0 = time.perf_counter()
    measure(1, argparse.Namespace(**{**vars(args), "steps": 1, "warmup": 1}))  # compiles
    compile_s = time.perf_counter() - t0
    rows = [measure(n, args) for n in thread_counts(cores)]
    ref = rows[0]
    print(f"grid {args.n_theta} x {args.n_r} = {ref['cells']} cells; {cores} cores available "
          f"to the process; first model incl. Numba compile/cache load {compile_s:.1f} s; "
          f"{args.warmup} warm-up + {args.steps} timed steps per row"
          + (" (--quick: timings meaningless)" if args.quick else "") + "\n")
    print("| threads | ms/step | speed-up vs 1 thread | M cell-updates/s | fields = 1 thread |")
    print("|---:|---:|---:|---:|:---|")
    for r in rows:
        same = all(np.array_equal(r["state"][k], ref["state"][k]) for k in ref["state"])
        print(f"| {r['threads']} | {r['step_ms']:.2f} | {ref['step_ms'] / r['step_ms']:.2f} | "
              f"{r['cells'] / r['step_ms'] / 1e3:.1f} | {'bit-identical' if same else 'DIFFER'} |")


if __name__ == "__main__":
    main()
