"""Wake-oscillator runs: wall time of the demo (warm) and of the structure/controller loop.

    python benchmarks/bench_wake.py [--quick]

Prints a Markdown table. The wake model itself is trivial; what is measured is the cost of
the Python time loop, RK4 sub-stepping and the controllers, which every model pays.
--quick: 2 simulated seconds of each scenario (its switch-on times scaled alike).
"""

from __future__ import annotations

import argparse

import harness

from vivsim.scenario import load
from vivsim.simulation.loop import Simulation

CASES = [
    "scenarios/demo.yaml",
    "scenarios/wake/wake-free.yaml",
    "scenarios/wake/wake-smc.yaml",
    "scenarios/wake/wake-nn-simple.yaml",
    "scenarios/wake/wake-nn-composite-uncertain.yaml",
]
QUICK_END = 2.0


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"{QUICK_END:g} simulated s each")
    args = ap.parse_args(argv)
    print("| scenario | simulated s | steps | wall s | steps/s | wall s per simulated s |")
    print("| --- | --- | --- | --- | --- | --- |")
    for case in CASES:
        loaded = load(harness.ROOT / case)
        if args.quick:
            loaded = harness.shortened(loaded, QUICK_END)
        wall, sim = harness.timed(lambda loaded=loaded: _run(loaded))
        end = loaded.scenario.time.end
        print(
            f"| {case} | {end:.0f} | {sim.step_index} | {wall:.2f} | "
            f"{sim.step_index / wall:.0f} | {wall / end:.4f} |"
        )
        name = case.rsplit("/", 1)[-1].removesuffix(".yaml")
        harness.figure(f"wake_{name}_wall_per_sim_s", wall / end, "s/s")


def _run(loaded) -> Simulation:
    sim = Simulation(loaded)
    sim.run()
    return sim


if __name__ == "__main__":
    main()
