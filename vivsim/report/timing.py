"""Report section 8: how long each run took, and the machine."""

from __future__ import annotations

import math
import os
import platform
import sys
import time

from vivsim._version import __version__
from vivsim.report.context import Context, solves_flow
from vivsim.report.prose import lead
from vivsim.report.tables import Table, fmt


def machine() -> dict[str, str]:
    import numpy

    try:
        import numba

        numba_version = numba.__version__
    except ImportError:  # numba is a dependency, but the report must not die on it
        numba_version = "not installed"
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "CPU count": str(os.cpu_count()),
        "python": sys.version.split()[0],
        "numpy": numpy.__version__,
        "numba": numba_version,
        "vivsim": __version__,
    }


def section8(ctx: Context) -> str:
    report_wall_s = time.perf_counter() - ctx.started
    t = Table("table8_timing", "Wall time of each run (from the run file's summary)",
              {"run": "run", "model": "fluid model", "grid": "grid", "dt": "dt (s)",
               "steps": "steps", "simulated_s": "simulated (s)", "wall_s": "wall (s)",
               "wall_per_simulated_s": "wall s per simulated s", "status": "status"})  # fmt: skip
    total, ran, reused, failed = 0.0, 0, 0, 0
    for name, run in ctx.runs.items():
        s = run.scenario
        status = "reused" if run.point.reused else ("ran" if run.ok else "failed")
        if status == "ran" and getattr(run.point, "forked", False):
            status = "forked (wall time includes the shared free phase)"
        if not run.ok:
            failed += 1
            t.add(run=name, model=s.fluid.model, status=f"failed: {run.point.error[:120]}")
            continue
        ran += status.startswith(("ran", "forked"))
        reused += status == "reused"
        attrs = run.result.attrs
        wall = run.value("wall_time_s")
        total += wall if math.isfinite(wall) else 0.0
        model = str(attrs.get("fluid_model", s.fluid.model))
        grid = (f"{int(attrs['fluid_n_theta'])} x {int(attrs['fluid_n_r'])}"
                if "fluid_n_theta" in attrs else "-")  # fmt: skip
        sim = float(run.result.timeseries["t"][-1])
        t.add(run=name, model=model, grid=grid, dt=float(attrs.get("dt", math.nan)),
              steps=int(run.value("steps")) if math.isfinite(run.value("steps")) else None,
              simulated_s=sim, wall_s=wall, wall_per_simulated_s=wall / sim if sim else math.nan,
              status=status)  # fmt: skip
    fixed = ctx.run(ctx.plan.grids["default"])
    speed, speed_methods = "", ""
    if fixed is not None and solves_flow(fixed):
        speed, speed_methods = _versus_openfoam(fixed, ctx.ref["openfoam"])
    opening = lead(
        f"{ran} runs ran now, {reused} were reused from the cache and {failed} failed; the runs "
        f"took {fmt(total)} s of wall time in all, the whole report {fmt(report_wall_s)} s.",
        speed)
    table = ctx.table(t, "A reused run's wall time is that of the run that wrote the file.", (
        "Wall times are the run files' summaries (wall_time_s); a forked run's includes the "
        "free phase it shares with its group. " + speed_methods))
    m = Table("table8_machine", "The machine and the software",
              {"item": "item", "value": "value"})
    for k, v in machine().items():
        m.add(item=k, value=v)
    m.add(item="report wall time (s)", value=f"{report_wall_s:.1f}")
    m.add(item="runs executed / reused / failed", value=f"{ran} / {reused} / {failed}")
    return "\n".join([opening, table, ctx.table(m, "Where the times above were measured.")])


def _versus_openfoam(fixed, foam: dict) -> tuple[str, str]:
    """Speed of the fixed-cylinder run against the OpenFOAM reference case, like for like:
    the opening's sentence and the Methods' details."""
    wall, steps = fixed.value("wall_time_s"), fixed.value("steps")
    cells = int(fixed.result.attrs.get("fluid_cells", 0))
    per_sim = wall / float(fixed.result.timeseries["t"][-1])
    per_cell_step = 1e6 * wall / (cells * steps) if cells and steps else math.nan
    ref = foam["cost"]["us_per_cell_step"]
    sentence = (f"The fixed cylinder took {fmt(per_cell_step)} us per cell and step and "
                f"{fmt(per_sim)} wall s per simulated s, against {ref} us and "
                f"{foam['re150']['wall_s_per_sim_s']} s for the OpenFOAM reference case.")
    methods = (f"The fixed cylinder has {cells} cells and ran {int(steps)} steps; the OpenFOAM "
               f"reference case is pimpleFoam on {foam['cost']['cells']} cells, one core of "
               f"this machine kind. The per-cell figure is the fair one when the grids differ, "
               f"and vivsim shares the 2 cores with the other runs of the pool.")
    return sentence, methods
