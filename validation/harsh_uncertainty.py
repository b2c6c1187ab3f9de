"""The harsher uncertainty of issue 10, on the Navier-Stokes model (paper cylinder, Re 150,
Ur 5): controller on at 80 s, uncertainty at 85 s with stiffness fraction +0.3, actuator
fraction -0.4 and a disturbance 1.0 sin(t) m/s^2, the paper's gains, network seed 3, to
200 s. The first milestone's controllers gave composite 74.8 % against SMC 86.1 % here.

    python validation/harsh_uncertainty.py [--variant robust|paper] [--model navier-stokes]
        [--quick]

One free run to 80 s, the controllers forked from it; suppression against the free y_max
before 80 s; controlled window [100 s, 200 s]. Prints a Markdown table and the wall time;
writes nothing. --quick: the tiny grid and every time divided by 40 (controller at 2 s,
uncertainty at 2.125 s, window [2.5 s, 5 s]).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import harness  # noqa: E402

from vivsim.post.metrics import free_vibration_metrics  # noqa: E402
from vivsim.scenario import load, with_overrides  # noqa: E402
from vivsim.simulation.loop import Simulation  # noqa: E402

UNCERTAINTY = {"start": 85.0, "stiffness_fraction": 0.3, "actuator_fraction": -0.4,
               "disturbance": {"amplitude": 1.0, "angular_frequency": 1.0}}  # fmt: skip
#: controller on, controlled window start, end (s)
T_ON, WINDOW, END = 80.0, 100.0, 200.0
QUICK_SCALE = 1.0 / 40.0


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="robust", choices=["robust", "paper"])
    ap.add_argument("--model", default="navier-stokes")
    ap.add_argument("--quick", action="store_true", help="the tiny grid, times / 40")
    args = ap.parse_args(argv)
    scale = QUICK_SCALE if args.quick else 1.0
    t_on, window, end = T_ON * scale, WINDOW * scale, END * scale
    unc = {**UNCERTAINTY, "start": UNCERTAINTY["start"] * scale}
    start = time.perf_counter()
    keys = {"fluid.model": args.model, "output.fields_every": 0.0,
            "output.checkpoint_every": 0.0, "time.end": end}  # fmt: skip
    if args.quick and args.model == "navier-stokes":
        keys["fluid.grid"] = harness.QUICK_GRID
    base = with_overrides(load(ROOT / "scenarios/paper-free.yaml"), keys)
    free = Simulation(base)
    free.run(end=t_on)
    ref = free_vibration_metrics(free.timeseries(), free.derived.natural_frequency, t_on)
    print(f"free y_max/D = {ref['y_max']:.4f} (t = {ref['saturation_time']:.1f}-{t_on:g} s)\n")
    print(f"| controller | y_max, {window:g}-{end:g} s | suppression % | RMS of y, "
          f"{window:g}-{end:g} s | peak u |")
    print("| --- | --- | --- | --- | --- |")
    for kind in ("smc", "nn-simple", "nn-composite"):
        c = {"kind": kind, "start": t_on, "variant": args.variant, "network": {"seed": 3}}
        sim = free.fork(with_overrides(base, controller=c, uncertainty=unc))
        sim.run()
        ts = sim.timeseries()
        # the window of controlled_metrics (t_on + 20 s = WINDOW), scaled with --quick
        w = ts["t"] >= window - 1e-9
        y_max = float(np.max(np.abs(ts["y"][w])))
        rms = float(np.sqrt(np.mean(ts["y"][w] ** 2)))
        print(f"| {kind} ({args.variant}) | {y_max:.3e} | "
              f"{100.0 * (1.0 - y_max / ref['y_max']):.2f} | {rms:.3e} | "
              f"{np.abs(ts['u']).max():.2f} |")
    print(f"\n(wall time {time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
