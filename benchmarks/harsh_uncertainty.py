"""The harsher uncertainty of issue 10, on the Navier-Stokes model (paper cylinder, Re 150,
Ur 5): controller on at 80 s, uncertainty at 85 s with stiffness fraction +0.3, actuator
fraction -0.4 and a disturbance 1.0 sin(t) m/s^2, the paper's gains, network seed 3, to
200 s. The first milestone's controllers gave composite 74.8 % against SMC 86.1 % here.

    python benchmarks/harsh_uncertainty.py [--variant robust|paper] [--model navier-stokes]

One free run to 80 s, the controllers forked from it; suppression against the free y_max
before 80 s; controlled window [100 s, 200 s]. Prints a Markdown table and the wall time.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from vivsim.post.metrics import controlled_metrics, free_vibration_metrics
from vivsim.scenario import load, with_overrides
from vivsim.simulation.loop import Simulation

ROOT = Path(__file__).resolve().parents[1]
UNCERTAINTY = {"start": 85.0, "stiffness_fraction": 0.3, "actuator_fraction": -0.4,
               "disturbance": {"amplitude": 1.0, "angular_frequency": 1.0}}  # fmt: skip


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="robust", choices=["robust", "paper"])
    ap.add_argument("--model", default="navier-stokes")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    base = with_overrides(load(ROOT / "scenarios/paper-free.yaml"), **{
        "fluid.model": args.model, "output.fields_every": 0.0, "output.checkpoint_every": 0.0})
    free = Simulation(base)
    free.run(end=80.0)
    ref = free_vibration_metrics(free.timeseries(), free.derived.natural_frequency, 80.0)
    print(f"free y_max/D = {ref['y_max']:.4f} (t = {ref['saturation_time']:.1f}-80 s)\n")
    print("| controller | y_max, 100-200 s | suppression % | RMS of y, 100-200 s | peak u |")
    print("| --- | --- | --- | --- | --- |")
    for kind in ("smc", "nn-simple", "nn-composite"):
        c = {"kind": kind, "start": 80.0, "variant": args.variant, "network": {"seed": 3}}
        sim = free.fork(with_overrides(base, controller=c, uncertainty=UNCERTAINTY))
        sim.run()
        ts = sim.timeseries()
        m = controlled_metrics(ts, 80.0, ref["y_max"])
        w = ts["t"] >= 100.0 - 1e-9
        rms = float(np.sqrt(np.mean(ts["y"][w] ** 2)))
        print(f"| {kind} ({args.variant}) | {m['y_max_controlled']:.3e} | "
              f"{m['suppression_percent']:.2f} | {rms:.3e} | {np.abs(ts['u']).max():.2f} |")
    print(f"\n(wall time {time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
