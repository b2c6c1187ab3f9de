"""Wake-oscillator runs: wall time of the demo (warm) and of the structure/controller loop.

Prints a Markdown table. The wake model itself is trivial; what is measured is the cost of
the Python time loop, RK4 sub-stepping and the controllers, which every model pays.
"""

from __future__ import annotations

import time
from pathlib import Path

from vivsim.scenario import load
from vivsim.simulation.loop import Simulation

ROOT = Path(__file__).resolve().parents[1]
CASES = [
    "scenarios/demo.yaml",
    "scenarios/wake/wake-free.yaml",
    "scenarios/wake/wake-smc.yaml",
    "scenarios/wake/wake-nn-simple.yaml",
    "scenarios/wake/wake-nn-composite-uncertain.yaml",
]


def main() -> None:
    print("| scenario | simulated s | steps | wall s | steps/s | wall s per simulated s |")
    print("| --- | --- | --- | --- | --- | --- |")
    for case in CASES:
        loaded = load(ROOT / case)
        t0 = time.perf_counter()
        sim = Simulation(loaded)
        sim.run()
        wall = time.perf_counter() - t0
        end = loaded.scenario.time.end
        print(
            f"| {case} | {end:.0f} | {sim.step_index} | {wall:.2f} | "
            f"{sim.step_index / wall:.0f} | {wall / end:.4f} |"
        )


if __name__ == "__main__":
    main()
