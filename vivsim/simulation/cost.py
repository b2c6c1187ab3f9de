"""What a run will cost, estimated from the scenario alone (nothing is allocated).

`estimate(scenario)` gives the time step, the step count, peak memory, disk and wall time;
`check(scenario)` refuses (ScenarioError, exit 2) a run with more than MAX_STEPS steps or
whose memory estimate exceeds the memory available now. `vivsim validate` prints the
estimate; `vivsim run`, `sweep` and `report` check it before building the solver.

The time step is the solver's own, from the same functions (no solver is built):
- navier-stokes, dt: auto: vivsim.fluid.ns_parameters.developed_time_step of the grid's
  smallest cell in closed form (what NavierStokes.stable_dt gives before the first step;
  a test checks that the two agree);
- wake-oscillator, dt: auto: vivsim.fluid.wake_oscillator.resolution_time_step;
- never shortened for the output: samples are interpolated (vivsim.sampling); the step
  count is vivsim.simulation.step_count.
Memory: a base for the interpreter and libraries, MEMORY_PER_CELL bytes per grid cell
(measured: ~225 bytes of numpy arrays a cell at the peak, plus the solver factors), and
MEMORY_PER_SAMPLE bytes per time-series sample held in memory (the summary needs them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vivsim.common.errors import ScenarioError
from vivsim.output.schema import TIMESERIES

#: most time steps a run may take (1e9 steps of the default grid are ~25 days)
MAX_STEPS = 1e9
#: interpreter, numpy, numba, h5py (measured ~150 MB) and headroom
MEMORY_BASE = 200e6
MEMORY_PER_CELL = 320.0
#: a sample as Python floats in memory (~540 B), in the checkpoint array and its copy
MEMORY_PER_SAMPLE = 800.0
#: wall time, measured on the 2-core development machine: seconds per coupled step of the
#: loop itself (structure RK4, controller, sampling: the wake oscillator's cost) and per
#: cell-step of the CFD with its coupling (the step and the wall-velocity correction: 1.73
#: ms a coupled step of the 45,056-cell 2-DOF paper case on one thread,
#: benchmarks/bench_coupled.py in `make bench`, AMD EPYC host, 2026-12-17 15:25)
SECONDS_PER_STEP = 4.0e-4
SECONDS_PER_CELL_STEP = 3.0e-8
#: how much slower each run is when several worker processes share the cores (the 13-point
#: sweep on 2 workers in the same `make bench`: 11.8 min against 13 x 69.6 s / 2 = 7.5 min)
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


def target_dt(s) -> float:
    """The model's dt before it is fitted to sample_every."""
    if s.fluid.dt != "auto":
        return float(s.fluid.dt)
    if s.fluid.model == "wake-oscillator":
        from vivsim.fluid.wake_oscillator.parameters import resolution_time_step

        return resolution_time_step(s.fluid.wake.strouhal)
    from vivsim.fluid.navier_stokes.parameters import developed_time_step, log_polar_smallest_cell

    g = s.fluid.grid
    return developed_time_step(log_polar_smallest_cell(g.n_theta, g.n_r, g.r_outer), s.fluid.cfl)


def _steps_error(s, dt: float, steps: float) -> ScenarioError:
    where = (
        f"fluid.dt: {s.fluid.dt:.6g}" if s.fluid.dt != "auto"
        else f"fluid.grid: n_theta = {s.fluid.grid.n_theta}, n_r = {s.fluid.grid.n_r} "
             f"(dt: auto = {dt:.3g} s)"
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
    steps = float(max(1, math.ceil(s.time.end / target - 1e-9)))  # simulation.step_count
    return target, steps


def estimate(s) -> Estimate:
    """Cost of running scenario `s` (a validated Scenario)."""
    dt, steps = fitted_dt(s)
    samples = math.floor(s.time.end / s.time.sample_every) + 1.0
    ns = s.fluid.model == "navier-stokes"
    cells = float(s.fluid.grid.n_theta) * float(s.fluid.grid.n_r) if ns else 0.0
    nn = s.controller is not None and s.controller.has_network
    neurons = s.controller.network.neurons if nn else 0
    per_sample = MEMORY_PER_SAMPLE + (24.0 * neurons + 112.0 if nn else 0.0)
    memory = MEMORY_BASE + MEMORY_PER_CELL * cells + per_sample * samples
    every = s.output.fields_every
    snapshots = math.floor(s.time.end / every) + 1 if ns and every else 0
    disk = 8.0 * (SERIES + neurons) * samples + 8.0 * cells * snapshots + 64.0 * cells
    wall = steps * (SECONDS_PER_STEP + SECONDS_PER_CELL_STEP * cells)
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
        if est.cells * MEMORY_PER_CELL >= est.memory_bytes / 2:
            g = s.fluid.grid
            where = f"fluid.grid: n_theta = {g.n_theta}, n_r = {g.n_r} ({est.cells:.3g} cells)"
        else:
            where = (f"time.sample_every: {s.time.sample_every:.6g} over time.end = "
                     f"{s.time.end:.6g} s ({est.samples:.3g} samples)")  # fmt: skip
        raise ScenarioError(
            f"{where} needs about {human_bytes(est.memory_bytes)} of memory, which is not "
            f"allowed: {human_bytes(available)} is available on this machine"
        )
    return est
