"""The Navier-Stokes model's scenario keys, defaults and limits (declared once here).

Light on purpose (no numba): the scenario layer, `vivsim validate` and the cost estimate
import it without the solver. vivsim.fluid.navier_stokes takes its defaults from here.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from vivsim.common.parameters import Strict

#: validated default grid (results/validation/NS_RESULTS.md): log-polar cells, aspect ratio ~1
DEFAULT_GRID = dict(n_theta=256, n_r=176, r_outer=40.0)
#: coarsest grid the solver's kernels run on at all (QUICK stencils, FFT); not accurate
MIN_GRID = dict(n_theta=16, n_r=8, r_outer=1.0)
#: coarsest grid a scenario may ask for: below it a run says nothing about the flow
SCENARIO_MIN_GRID = dict(n_theta=32, n_r=16, r_outer=5.0)
#: a run is stopped above this CFL (AB2 + QUICK: ~1.1 survives the start, 1.4 does not)
CFL_LIMIT = 1.2
#: CFL target of dt: auto. AB2 + QUICK ran stably at 0.7 in developed flow (1.1 at the
#: start) and blew up at 0.9; a body oscillating at 0.7 U raises the developed CFL of
#: target 0.5 to ~0.7; CFL_LIMIT stops a run at 1.2
DEFAULT_CFL = 0.5
#: peak wall-adjacent speed of developed shedding / U, sets the default dt (measured: ~1.2
#: U at Re 100-200; the impulsive start's potential flow, 2 U on the wall, ignored before
#: the first step, briefly sees 1.6x the target); a flow actuator's wall speed adds to it
DEVELOPED_WALL_SPEED = 1.25
CONVECTION_SCHEMES = ("quick", "central")
#: below this many cells an unset fluid.threads is one thread: a step's ~10 parallel loops
#: each pay a fork and join that a small grid's work does not cover. Measured with
#: benchmarks/bench_threads.py --sweep (results/benchmarks/THREADS.md) on a 2-vCPU AMD EPYC
#: host, runs minutes apart: 2 threads give 1.16x at 3k cells, 1.05-1.45x at 11k (the
#: training grid), 1.26-1.66x at 45k (the default grid), 1.77-1.80x at 405k
THREADS_MIN_CELLS = 20_000


class Grid(Strict):
    """The polar O-grid: log-polar radial faces, uniform theta."""

    n_theta: int = Field(
        DEFAULT_GRID["n_theta"], ge=SCENARIO_MIN_GRID["n_theta"],
        description="cells around the cylinder (-)",
    )  # fmt: skip
    n_r: int = Field(
        DEFAULT_GRID["n_r"], ge=SCENARIO_MIN_GRID["n_r"],
        description="cells from the wall to the outer boundary (-)",
    )  # fmt: skip
    r_outer: float = Field(
        DEFAULT_GRID["r_outer"], ge=SCENARIO_MIN_GRID["r_outer"],
        description="outer boundary radius (D)",
    )  # fmt: skip

    @model_validator(mode="after")
    def _fft_friendly(self) -> Grid:
        if self.n_theta % 4:
            raise ValueError(
                f"fluid.grid.n_theta: {self.n_theta} is not allowed: must be a multiple of 4 "
                "(the grid's quarter symmetry)"
            )
        return self


class NavierStokesParameters(Strict):
    """The Navier-Stokes model's keys (at `fluid`'s own level: fluid.grid, .cfl, .convection,
    .threads)."""

    grid: Grid = Field(default_factory=Grid, description="polar O-grid (navier-stokes only)")
    cfl: Annotated[float, Field(gt=0, le=CFL_LIMIT)] = Field(
        DEFAULT_CFL, description="CFL target of dt: auto (navier-stokes) (-)"
    )
    convection: Literal[CONVECTION_SCHEMES] = Field(
        CONVECTION_SCHEMES[0], description="convection scheme (navier-stokes)"
    )
    threads: Annotated[int, Field(ge=1)] | None = Field(
        None,
        description="threads of one run's kernels (navier-stokes); default null: one "
        f"below {THREADS_MIN_CELLS:,} cells, else the cores available to the process "
        "(benchmarks/bench_threads.py --sweep); in a sweep cores // worker processes; "
        "any count gives identical results (-)",
    )


def developed_time_step(smallest_cell: float, cfl: float, freestream: float = 1.0,
                        actuator_speed: float = 0.0) -> float:
    """dt at CFL `cfl` of developed shedding: DEVELOPED_WALL_SPEED U, plus the largest wall
    speed of a flow actuator, over the smallest cell side (r dtheta at the wall on the
    default grid); 0 for a degenerate cell."""
    if not smallest_cell > 0:  # a grid so fine that its spacing rounds to zero
        return 0.0
    speed = DEVELOPED_WALL_SPEED * abs(freestream) + abs(actuator_speed)
    return cfl / max(speed / smallest_cell, 1e-12)


def log_polar_smallest_cell(n_theta: int, n_r: int, r_outer: float) -> float:
    """`smallest_cell` of the log-polar grid in closed form (no arrays: any size is cheap):
    its first cell, the smaller of dr_0 and r_c0 dtheta (every cell has the same shape)."""
    import math

    from vivsim.fluid.navier_stokes.grid import CYLINDER_RADIUS as r0

    r1 = r0 * (r_outer / r0) ** (1.0 / n_r)
    return min(r1 - r0, 0.5 * (r0 + r1) * (2.0 * math.pi / n_theta))


def smallest_cell(grid) -> float:
    """The smallest cell side of a PolarGrid (vivsim.fluid.navier_stokes.grid): radial or
    r dtheta."""
    import numpy as np

    return float(np.minimum(grid.dr, grid.r_c * grid.dtheta).min())
