"""When things happen in a run: step counts, and the schedules of the callbacks around
each step (progress, snapshots, checkpoints), after Oceananigans' schedules.

A schedule turns into a whole number of steps once the run's dt is known; a callback then
fires at every step k with k % n == 0 (n = 0: never). Samples are not on a schedule: they
land exactly on t = k * sample_every, interpolated inside the step (vivsim.simulation
.sampling).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass


def step_count(end: float, dt: float) -> int:
    """Steps to reach `end`: the last one ends at or just after it (samples stop at end)."""
    return max(1, math.ceil(end / dt - 1e-9))


def every(interval: float, dt: float) -> int:
    """Steps between events of a schedule of `interval` seconds (0 = never)."""
    return 0 if interval <= 0 else max(1, round(interval / dt))


@dataclass(frozen=True)
class IterationInterval:
    """Every n steps (0 = never)."""

    n: int

    def steps(self, dt: float) -> int:
        return self.n


@dataclass(frozen=True)
class TimeInterval:
    """Every `interval` seconds, to the nearest whole number of steps (0 = never)."""

    interval: float

    def steps(self, dt: float) -> int:
        return every(self.interval, dt)


@dataclass(frozen=True)
class Callback:
    """func(simulation) at every `steps`-th step (0 = never); at step 0 too where
    `at_start` (a snapshot of the initial field, not a checkpoint of nothing)."""

    func: Callable
    steps: int
    at_start: bool = False

    def due(self, step: int) -> bool:
        return self.steps > 0 and step % self.steps == 0
