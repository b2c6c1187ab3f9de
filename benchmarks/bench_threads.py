"""Wall time per Navier-Stokes step on 1, 2, ... threads (`fluid.threads`), default grid.

    python benchmarks/bench_threads.py [--n-theta 256 --n-r 176] [--steps 200] [--quick]
    python benchmarks/bench_threads.py --pair   # two runs at once, sharing the cores
    python benchmarks/bench_threads.py --sweep  # 1 and 2 threads against the grid's size

One process; one model per thread count, each from the same state: the impulsive start,
then `--warmup` steps (compilation and the start's transient; a developed wake is not
needed for the cost of a step), then `--repeats` blocks of `--steps` timed steps, the
thread counts taking turns so that the host's slow spells (a shared virtual machine's
speed drifts by tens of per cent) hit every count alike; the best and the median block
are reported (benchmarks/harness.py: interleaved rounds). Compile time is not in the step
time (it is reported apart). Also checks that every thread count ends with the same
fields as one thread, bit for bit. Prints Markdown. Timings mean something only on an
otherwise idle machine; --quick (the tiny grid, 2 steps, 1 block) only shows that the
script runs.

--sweep: 1 and 2 threads on grids of 11k, 45k, 100k, 180k and 405k cells, one row each,
with the thread count the default picks (vivsim.fluid.navier_stokes.threads: one below
THREADS_MIN_CELLS, where a step's per-loop fork and join costs what a second thread saves).

--pair: two processes at once, each a model taking `--steps` x `--repeats` steps, first
both on 1 thread, then both on all the cores (oversubscribed): what the waiting policy of
vivsim.fluid.threads costs when runs share a machine.
"""

from __future__ import annotations

import argparse
import sys
import time

import harness
import numpy as np


def thread_counts(cores: int) -> list[int]:
    """1, 2, 4, ... up to the cores, and the cores themselves."""
    counts, n = [], 1
    while n < cores:
        counts.append(n)
        n *= 2
    return counts + [cores]


def warmed_model(threads: int, args):
    """A model on `threads` threads after the impulsive start and `--warmup` steps."""
    from vivsim.body.base import BodyMotion
    from vivsim.fluid.navier_stokes.model import NavierStokes

    model = NavierStokes(150.0, n_theta=args.n_theta, n_r=args.n_r, threads=threads)
    model.set_time_step(model.stable_dt())
    for n in range(args.warmup):
        model.advance(n * model.last_dt, model.last_dt, BodyMotion())
    return model


def time_block(model, steps: int) -> float:
    """ms per step over `steps` more steps."""
    from vivsim.body.base import BodyMotion

    start = time.perf_counter()
    for _ in range(steps):
        model.advance(0.0, model.last_dt, BodyMotion())
    return 1e3 * (time.perf_counter() - start) / steps


def pair(args) -> None:
    """Two child processes at once per thread count; prints each one's ms per step."""
    import numba

    from vivsim.common.cores import available_cores

    cores = min(available_cores(), numba.config.NUMBA_NUM_THREADS)
    print(f"two runs at once on {cores} cores, {args.steps * args.repeats} steps each "
          f"after {args.warmup} warm-up steps\n")
    print("| threads per run | ms/step, run 1 | ms/step, run 2 |")
    print("|---:|---:|---:|")
    for threads in sorted({1, cores}):
        cmd = [sys.executable, __file__, "--child", str(threads), "--steps",
               str(args.steps * args.repeats), "--warmup", str(args.warmup),
               "--n-theta", str(args.n_theta), "--n-r", str(args.n_r)]  # fmt: skip
        runs = harness.run_children_at_once([cmd, cmd])
        for r in runs:
            if not r.ok:
                raise SystemExit(r.failure())
        times = [float(r.stdout.split()[-1]) for r in runs]
        print(f"| {threads} | {times[0]:.2f} | {times[1]:.2f} |")
        harness.figure(f"pair_{threads}_threads_ms_per_step", max(times), "ms")


#: --sweep's grids (n_theta, n_r): the training grid, the default, and 100k, 180k, 400k cells
SWEEP_GRIDS = ((128, 88), (256, 176), (384, 264), (512, 352), (768, 528))


def sweep(args) -> None:
    """1 and 2 threads on each grid of SWEEP_GRIDS, a table row each: the speed-up against
    the grid's size, and the thread count the default (navier_stokes.threads) picks."""
    import numba

    from vivsim.fluid.navier_stokes.threads import THREADS_MIN_CELLS, default_threads

    counts = sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)})
    grids = ((harness.QUICK_GRID["n_theta"], harness.QUICK_GRID["n_r"]),) if args.quick \
        else SWEEP_GRIDS
    print(f"1 and 2 threads against the grid's size: {args.warmup} warm-up steps, then "
          f"{args.repeats} blocks of {args.steps} timed steps per count, the counts taking "
          f"turns; the default takes one thread below {THREADS_MIN_CELLS} cells"
          + (" (--quick: timings meaningless)" if args.quick else "") + "\n")
    print("| grid | cells | ms/step, 1 thread (best; median) | ms/step, 2 threads (best; "
          "median) | speed-up (best; median) | default threads |")
    print("|---|---:|---:|---:|---:|---:|")
    for n_theta, n_r in grids:
        args.n_theta, args.n_r = n_theta, n_r
        models = [warmed_model(n, args) for n in counts]
        blocks = harness.interleaved({m.threads: (lambda m=m: time_block(m, args.steps))
                                      for m in models}, args.repeats)  # fmt: skip
        (b1, m1), (b2, m2) = (harness.best_median(blocks[n]) for n in (counts[0], counts[-1]))
        cells = models[0].mesh.cells
        print(f"| {n_theta} x {n_r} | {cells} | {b1:.2f}; {m1:.2f} | {b2:.2f}; {m2:.2f} | "
              f"{b1 / b2:.2f}; {m1 / m2:.2f} | {default_threads(cells)} |")
        harness.figure(f"threads_speedup_2_at_{cells}_cells", b1 / b2, "x")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-theta", type=int, default=256)
    ap.add_argument("--n-r", type=int, default=176)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=5,
                    help="timed blocks per thread count, the counts taking turns")
    ap.add_argument("--quick", action="store_true",
                    help="the tiny grid, 2 warm-up and 2 timed steps, 1 block")
    ap.add_argument("--pair", action="store_true", help="two runs at once (module docstring)")
    ap.add_argument("--sweep", action="store_true",
                    help="1 and 2 threads on grids of 11k to 400k cells (module docstring)")
    ap.add_argument("--child", type=int, default=0, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:  # one run of --pair: prints its ms per step
        print(time_block(warmed_model(args.child, args), args.steps))
        return
    if args.quick:
        args.steps, args.warmup, args.repeats = 2, 2, 1
        args.n_theta, args.n_r = harness.QUICK_GRID["n_theta"], harness.QUICK_GRID["n_r"]
    if args.pair:
        return pair(args)
    if args.sweep:
        return sweep(args)
    import numba

    from vivsim.common.cores import available_cores

    cores = min(available_cores(), numba.config.NUMBA_NUM_THREADS)
    t0 = time.perf_counter()
    models = [warmed_model(n, args) for n in thread_counts(cores)]  # the first compiles
    setup_s = time.perf_counter() - t0
    # taking turns: a slow spell of the host hits every count
    blocks = harness.interleaved({m.threads: (lambda m=m: time_block(m, args.steps))
                                  for m in models}, args.repeats)
    best, median = zip(*(harness.best_median(t) for t in blocks.values()))
    ref = models[0].state()
    print(f"grid {args.n_theta} x {args.n_r} = {models[0].mesh.cells} cells; {cores} cores "
          f"available to the process; set-up of the models incl. Numba compile/cache load "
          f"{setup_s:.1f} s; {args.warmup} warm-up steps, then {args.repeats} blocks of "
          f"{args.steps} timed steps per thread count, the counts taking turns"
          + (" (--quick: timings meaningless)" if args.quick else "") + "\n")
    print("| threads | ms/step (best block) | ms/step (median block) | speed-up vs 1 thread "
          "(best; median) | M cell-updates/s (best) | fields = 1 thread |")
    print("|---:|---:|---:|---:|---:|:---|")
    for model, b, m in zip(models, best, median):
        state = model.state()
        same = all(np.array_equal(state[k], ref[k]) for k in ref)
        print(f"| {model.threads} | {b:.2f} | {m:.2f} | {best[0] / b:.2f}; {median[0] / m:.2f} | "
              f"{model.mesh.cells / b / 1e3:.1f} | {'bit-identical' if same else 'DIFFER'} |")
        harness.figure(f"threads_{model.threads}_ms_per_step", b, "ms")
    if len(models) > 1:
        harness.figure(f"threads_speedup_{models[-1].threads}", best[0] / best[-1], "x")


if __name__ == "__main__":
    main()
