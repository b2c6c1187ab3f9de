"""What a run will cost, estimated from the scenario alone (nothing is allocated).

`estimate(scenario)` gives the time step, the step count, peak memory, disk and wall time;
`check(scenario)` refuses (ScenarioError, exit 2) a run with more than MAX_STEPS steps or
whose memory estimate exceeds the memory available now. `vivsim validate` prints the
estimate; `vivsim run`, `sweep` and `report` check it before building the solver.

The fluid model's share comes from its registry entry (vivsim.fluid.registry: its time
step of `fluid.dt: auto` and its cost, from its keys without building it; a test checks
that the time step is the one the built model takes); the loop's own share is below.
The time step is never shortened for the output: samples are interpolated
(vivsim.simulation.sampling); the step count is vivsim.simulation.schedules.step_count.
Memory: a base for the interpreter and libraries, the model's, and MEMORY_PER_SAMPLE bytes
per time-series sample held in memory (the summary needs them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vivsim.common.errors import ScenarioError
from vivsim.control import registry as controllers
from vivsim.fluid import registry as fluids
from vivsim.output.schema import TIMESERIES
from vivsim.simulation.build import flow_of
from vivsim.simulation.schedules import step_count

#: most time steps a run may take (1e9 steps of the default grid are ~25 days)
MAX_STEPS = 1e9
#: interpreter, numpy, numba, h5py (measured ~150 MB) and headroom
MEMORY_BASE = 200e6
#: a sample as Python floats in memory (~540 B), in the checkpoint array and its copy
MEMORY_PER_SAMPLE = 800.0
#: wall time of the loop itself per coupled step (structure RK4, controller, sampling: the
#: wake oscillator's cost), measured on the 2-core development machine
SECONDS_PER_STEP = 4.0e-4
#: how much slower each run is when several worker processes share the cores (the 13-point
#: sweep on 2 workers in `make bench`: 11.8 min against 13 x 69.6 s / 2 = 7.5 min)
SHARED_CORES_SLOWDOWN = 1.55
#: time-series datasets of a result file
SERIES = len(TIMESERIES)


@dataclass(frozen=True)
class Estimate:
    dt: float
    steps: float
    samples: float
    cells: float
    memory_bytes: float
    disk_bytes: float
    wall_seconds: float


def model_cost(s):
    """The fluid model's cost of scenario `s` (its registry entry, from its keys)."""
    entry = fluids.entry(s.fluid.model)
    return entry.cost(entry.parameters_of(s.fluid))


def target_dt(s) -> float:
    """The run's dt: `fluid.dt`, or the model's own for `auto` (its registry entry)."""
    if s.fluid.dt != "auto":
        return float(s.fluid.dt)
    entry = fluids.entry(s.fluid.model)
    return entry.time_step(entry.parameters_of(s.fluid), flow_of(s))


def _steps_error(s, dt: float, steps: float) -> ScenarioError:
    where = (
        f"fluid.dt: {s.fluid.dt:.6g}" if s.fluid.dt != "auto"
        else f"{model_cost(s).source} (dt: auto = {dt:.3g} s)"
    )  # fmt: skip
    return ScenarioError(
        f"{where} gives {steps:.3g} time steps over time.end = {s.time.end:.6g} s, which is "
        f"not allowed: at most {MAX_STEPS:.0e} steps (a larger dt or a shorter time.end)"
    )


def fitted_dt(s) -> tuple[float, float]:
    """(dt, steps) as the Simulation will use them; ScenarioError beyond MAX_STEPS."""
    target = target_dt(s)
    wanted = s.time.end / target if target > 0 else math.inf
    if not wanted <= MAX_STEPS:  # also inf and nan: no int() of them below
        raise _steps_error(s, target, wanted)
    steps = float(step_count(s.time.end, target))
    return target, steps


def recorded_floats(s) -> int:
    """Floats the controller records per sample beyond the time series (its weights)."""
    c = s.controller
    entry = controllers.entries().get(c.kind) if c is not None else None
    return entry.recorded_floats(c) if entry is not None else 0


def estimate(s) -> Estimate:
    """Cost of running scenario `s` (a validated Scenario)."""
    dt, steps = fitted_dt(s)
    samples = math.floor(s.time.end / s.time.sample_every) + 1.0
    model = model_cost(s)
    cells = model.cells
    weights = recorded_floats(s)
    per_sample = MEMORY_PER_SAMPLE + (24.0 * weights + 112.0 if weights else 0.0)
    memory = MEMORY_BASE + model.memory_bytes + per_sample * samples
    every = s.output.fields_every
    snapshots = math.floor(s.time.end / every) + 1 if model.snapshot_bytes and every else 0
    disk = 8.0 * (SERIES + weights) * samples + model.snapshot_bytes * snapshots + 64.0 * cells
    wall = steps * (SECONDS_PER_STEP + model.seconds_per_step)
    return Estimate(dt, steps, samples, cells, memory, disk, wall)


def available_memory() -> float | None:
    """Bytes of memory available now (psutil, else /proc/meminfo); None if unknown."""
    try:
        import psutil

        return float(psutil.virtual_memory().available)
    except Exception:  # noqa: BLE001 - optional: fall back
        pass
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except (OSError, ValueError, IndexError):
        pass
    return None


def human_bytes(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if abs(n) < 1000 or unit == "TB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{n:.0f} B"
        n /= 1000.0
    return f"{n:.3g} TB"


def human_seconds(t: float) -> str:
    if t < 120:
        return f"{t:.3g} s"
    if t < 7200:
        return f"{t / 60:.3g} min"
    if t < 2 * 86400:
        return f"{t / 3600:.3g} h"
    return f"{t / 86400:.3g} days"


def check(s, available: float | None = None) -> Estimate:
    """The estimate of `s`; ScenarioError if its steps or memory are beyond the limits."""
    est = estimate(s)
    available = available_memory() if available is None else available
    if available is not None and est.memory_bytes > available:
        model = model_cost(s)
        if model.memory_bytes >= est.memory_bytes / 2:
            where = f"{model.source} ({est.cells:.3g} cells)"
        else:
            where = (f"time.sample_every: {s.time.sample_every:.6g} over time.end = "
                     f"{s.time.end:.6g} s ({est.samples:.3g} samples)")  # fmt: skip
        raise ScenarioError(
            f"{where} needs about {human_bytes(est.memory_bytes)} of memory, which is not "
            f"allowed: {human_bytes(available)} is available on this machine"
        )
    return est
