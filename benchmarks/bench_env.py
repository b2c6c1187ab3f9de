"""Throughput of the Gymnasium environment (vivsim.env.VIVEnv) on the Navier-Stokes model:
decisions per second and simulated seconds per wall second, for 1 and 2 environments in
parallel (gymnasium's AsyncVectorEnv, one process and one thread each), and one
environment on 2 threads, on the default grid and the training grid.

    python benchmarks/bench_env.py [--quick] [--rounds 5] [--decisions 40]

- the scenario: the paper's cylinder under its SMC scenario (packaged `paper-smc`), its
  controller replaced by the agent's command, which is a fixed smooth signal (10 % of the
  actuator limit, a sine of period 5 s), so that every configuration computes the same flow;
- the grids: the default (256 x 176, r_outer 40) and the training grid, the coarse one of
  the packaged `ns-demo` (128 x 88, r_outer 20), where a policy is cheaper to learn;
- the episode's start (controller.start) is moved to 2 s and its end to 10^4 s: the
  free vibration that precedes an episode is computed once per environment, outside the
  timing, and no episode ends inside it; the step's cost does not depend on the flow's
  state (fixed dt);
- one decision per `time.sample_every` (0.05 s here), the environment's default;
- the configurations take turns over `--rounds` rounds of `--decisions` decisions each
  (harness.interleaved), so that the host's slow spells hit each alike; the table gives the
  best and the median round. The 2-environment speed-up is the ratio of throughputs.

Prints a Markdown table, writes it to --out (default results/benchmarks/ENV.md; with
--quick only if --out is given) and records the headline figures (harness.figure).
"""

from __future__ import annotations

import argparse
import datetime
import functools
import math
import os
import time
from pathlib import Path

import harness
import numpy as np

#: the packaged scenario and the two grids measured
SCENARIO = "paper-smc"
GRIDS = {"default": None, "training": {"n_theta": 128, "n_r": 88, "r_outer": 20.0}}
START, END, SAMPLE = 2.0, 1.0e4, 0.05


def env_factory(grid: dict | None, threads: int):
    """Makes one environment: a partial of the class, which pickles by reference for the
    worker processes (a factory of this script's own would not be found in them)."""
    from vivsim.env import VIVEnv

    keys = {"controller.start": START, "time.end": END, "time.sample_every": SAMPLE,
            "fluid.threads": threads}  # fmt: skip
    if grid is not None:
        keys["fluid.grid"] = grid
    return functools.partial(VIVEnv, SCENARIO, overrides=keys)


class Configuration:
    """n environments of `threads` threads each, stepped together."""

    def __init__(self, grid: dict | None, envs: int, threads: int, decisions: int):
        import gymnasium as gym

        self.envs, self.decisions = envs, decisions
        # spawn, not fork: gymnasium builds one environment in this process first, whose
        # kernels start numba's OpenMP pool, and a fork after that kills the child
        self.vector = gym.vector.AsyncVectorEnv(
            [env_factory(grid, threads)] * envs, shared_memory=False, context="spawn"
        )
        self.vector.reset(seed=0)
        self.every = self.vector.get_attr("control_every")[0]
        self.limit = self.vector.get_attr("max_force")[0]
        self.t = 0.0
        self.block()  # compiled and warm

    def block(self) -> float:
        """Wall seconds of `decisions` decisions of every environment."""
        start = time.perf_counter()
        for _ in range(self.decisions):
            u = 0.1 * self.limit * math.sin(2.0 * math.pi * self.t / 5.0)
            self.vector.step(np.full((self.envs, 1), u, dtype=np.float32))
            self.t += self.every
        return time.perf_counter() - start

    def close(self) -> None:
        self.vector.close()


def measure(grid: dict | None, rounds: int, decisions: int) -> list[dict]:
    configs = {"1 env, 1 thread": (1, 1), "2 envs, 1 thread each": (2, 1),
               "1 env, 2 threads": (1, 2)}  # fmt: skip
    built = {name: Configuration(grid, envs, threads, decisions)
             for name, (envs, threads) in configs.items()}  # fmt: skip
    try:
        seconds = harness.interleaved({n: c.block for n, c in built.items()}, rounds)
    finally:
        for c in built.values():
            c.close()
    rows = []
    for name, c in built.items():
        rates = [c.envs * decisions / s for s in seconds[name]]
        rows.append({"name": name, "envs": c.envs, "every": c.every,
                     "best": max(rates), "median": float(np.median(rates))})  # fmt: skip
    return rows


def cells(grid: dict | None) -> int:
    from vivsim.fluid.navier_stokes.parameters import NavierStokesParameters

    g = grid or NavierStokesParameters().grid.model_dump()
    return int(g["n_theta"] * g["n_r"])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    ap.add_argument("--rounds", type=int, default=5, help="interleaved rounds (default 5)")
    ap.add_argument(
        "--decisions", type=int, default=40, help="decisions per environment and round (default 40)"
    )
    ap.add_argument("--out", type=Path, default=None,
                    help="ENV.md (default results/benchmarks/ENV.md; --quick: none)")
    args = ap.parse_args(argv)
    grids = dict(GRIDS)
    rounds, decisions = args.rounds, args.decisions
    if args.quick:
        grids = {"quick": harness.QUICK_GRID}
        rounds, decisions = 1, 2
    lines = [
        f"Host: {harness.cpu_model()}, {harness.available_cores()} cores; "
        f"{datetime.datetime.now():%Y-%m-%d %H:%M}, commit {harness.git_commit()}. Best and "
        f"median of {rounds} interleaved rounds of {decisions} decisions per environment.\n",
        "| grid | cells | configuration | decisions/s (best, median) | simulated s per "
        "wall s (best, median) | against 1 env, 1 thread (best, median) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    print("\n".join(lines), flush=True)
    for label, grid in grids.items():
        shown = len(lines)
        rows = measure(grid, rounds, decisions)
        base = rows[0]
        for r in rows:
            sim = (r["best"] * r["every"], r["median"] * r["every"])
            ratio = (r["best"] / base["best"], r["median"] / base["median"])
            lines.append(
                f"| {label} | {cells(grid)} | {r['name']} | {r['best']:.1f}, "
                f"{r['median']:.1f} | {sim[0]:.3f}, {sim[1]:.3f} | {ratio[0]:.2f}x, "
                f"{ratio[1]:.2f}x |"
            )
            key = f"env_{label}_{r['name'].replace(', ', '_').replace(' ', '_')}"
            harness.figure(f"{key}_decisions_per_s", r["median"], "1/s")
        harness.figure(f"env_{label}_two_env_speedup", rows[1]["median"] / base["median"], "x")
        print("\n".join(lines[shown:]), flush=True)  # this grid's rows as they are measured
    text = "\n".join(lines) + "\n"
    if args.out is not None or not args.quick:
        out = harness.output_file(args.out, harness.RESULTS / "benchmarks" / "ENV.md", args.quick)
        command = "python benchmarks/bench_env.py" + (" --quick" if args.quick else "")
        harness.write_atomic(out, f"# Gymnasium environment on the Navier-Stokes model\n\n"
                                  f"`{command}` (definitions in its docstring)\n\n{text}")


if __name__ == "__main__":
    os.chdir(harness.ROOT)
    main()
