"""Robustness of SMC and NN composite learning beyond the paper (issue 5):
sensor noise 0, 1, 5 % of the free amplitude; actuator saturation at 2x and 1x the peak
lift; stiffness uncertainty -30 % ... +30 % (Delta1 = fraction K y, nothing else).

    python benchmarks/robustness.py [--model wake-oscillator|navier-stokes] [--out FILE]

Every case starts from the same free-vibration state at the controller's switch-on
(t = 100 s), computed once, so each costs only the controlled 100 s. Suppression is
against the free run's saturated y_max (vivsim.analysis). Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from vivsim.analysis import controlled_metrics, free_vibration_metrics
from vivsim.scenario import load, with_overrides
from vivsim.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]


def continue_from(free: Simulation, loaded) -> Simulation:
    """A new Simulation of `loaded` that starts where `free` stopped (same model and dt)."""
    sim = Simulation(loaded)
    assert sim.dt == free.dt
    sim.fluid.restore(free.fluid.state())
    sim.q, sim.values, sim.forces = free.q.copy(), free.values, free.forces
    sim.g_prev = None if free.g_prev is None else free.g_prev.copy()
    sim.step_index = free.step_index
    sim.sampler.rows = list(free.sampler.rows)
    sim.sampler.w_hat = [np.zeros(sim.neurons)] * len(free.sampler.rows) if sim.neurons else []
    return sim


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--model", default="navier-stokes",
                    choices=["navier-stokes", "wake-oscillator"])
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    base = with_overrides(load(ROOT / "scenarios/paper-free.yaml"),
                          **{"fluid.model": args.model, "output.fields_every": 0.0})
    free = Simulation(base)
    free.run(end=100.0)
    ts = free.timeseries()
    ref = free_vibration_metrics(ts, free.derived.natural_frequency, 100.0)
    y_free, lift_peak = ref["y_max"], float(np.max(np.abs(ts["fy"][ts["t"] > 50])))
    cases = [("nominal", {})]
    cases += [(f"sensor noise {p} % of y_max", {"controller.sensor_noise": p / 100 * y_free})
              for p in (1, 5)]
    cases += [(f"saturation {k}x peak lift ({k * lift_peak:.2f} N/m)",
               {"controller.max_force": k * lift_peak}) for k in (2, 1)]
    cases += [(f"stiffness {f:+.0%}", {"uncertainty": {"start": 100.0, "stiffness_fraction": f,
               "actuator_fraction": 0.0, "disturbance": {"amplitude": 0.0}}})
              for f in (-0.3, -0.15, 0.15, 0.3)]
    lines = [f"Model {args.model}; free y_max/D = {y_free:.4f}, peak |f_L| = {lift_peak:.3f} N/m "
             "(t = 50-100 s). Suppression = 100 (1 - y_max,controlled / y_max,free), "
             "controlled window 120-200 s.\n",
             "| case | SMC y_max/D | SMC suppression % | NN composite y_max/D | "
             "NN composite suppression % | NN composite RMSE |",
             "| --- | --- | --- | --- | --- | --- |"]
    for label, changes in cases:
        row = [label]
        for kind in ("smc", "nn-composite"):
            loaded = with_overrides(base, **{"controller": {"kind": kind, "start": 100.0}})
            if changes:
                loaded = with_overrides(loaded, **changes)
            sim = continue_from(free, loaded)
            sim.run()
            m = controlled_metrics(sim.timeseries(), 100.0, y_free)
            row += [f"{m['y_max_controlled']:.2e}", f"{m['suppression_percent']:.2f}"]
            if kind == "nn-composite":
                row.append(f"{m['rmse']:.2e}")
        lines.append("| " + " | ".join(row) + " |")
    lines.append(f"\n(wall time {time.perf_counter() - t0:.0f} s)")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
