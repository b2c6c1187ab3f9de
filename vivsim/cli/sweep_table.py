"""`vivsim sweep`'s announcement (what it will run and what that costs) and its table."""

from __future__ import annotations

import os

from vivsim.cli.common import console, say


def announce(base, loaded, points: list, jobs: int | None, scheduler: str | None, out) -> str:
    """Say, before anything runs, the base, its model and mass ratio, the points and the
    estimated wall time (vivsim.simulation.cost, from the scenario alone); returns the text."""
    from vivsim.scenario import derive
    from vivsim.scenario.packaged import resolve
    from vivsim.simulation import cost as resources

    s = loaded.scenario
    d = derive(s)
    per_point = [resources.check(p.scenario).wall_seconds for p in points]
    if scheduler:
        workers, where = None, f"on the Dask cluster {scheduler}"
    else:
        workers = max(1, min(jobs or os.cpu_count() or 1, len(points)))
        where = f"on {workers} worker process{'es' if workers > 1 else ''}"
    total = sum(per_point)
    shared = resources.SHARED_CORES_SLOWDOWN if workers and workers > 1 else 1.0
    wall = total if workers is None else max(shared * total / workers, max(per_point))
    dof = "[" + ", ".join(points[0].scenario.structure.dof) + "]"
    urs = [p.scenario.structure.reduced_velocity for p in points]
    text = (
        f"sweep: base {base} ({resolve(base)}), '{s.name}': {s.fluid.model}, "
        f"Re {s.flow.reynolds:g}, m* = {d.mass_ratio:.3g}, dof {dof}, "
        f"time.end {s.time.end:g} s; {len(points)} points Ur {min(urs):g}-{max(urs):g}; "
        f"estimated wall time {resources.human_seconds(total / len(points))} a point, "
        f"{resources.human_seconds(wall)} in all {where}; output {out}"
    )
    say(text)
    return text


def print_sweep(rows: list[dict]) -> None:
    from rich.table import Table

    table = Table(title="sweep")
    for col in ("Ur", "y_max/D", "x'/D", "f_y/f_n", "St", "Cd mean", "wall (s)", "status"):
        table.add_column(col, justify="right")
    for r in rows:
        table.add_row(
            f"{r['ur']:g}",
            f"{r['y_max_over_D']:.4f}",
            f"{r['x_amplitude_over_D']:.4f}",
            f"{r['f_y_over_f_n']:.3f}",
            f"{r['strouhal']:.4f}",
            f"{r['cd_mean']:.3f}",
            f"{r['wall_time_s']:.1f}",
            r["status"] + (f": {r['error'][:60]}" if r["error"] else ""),
        )
    console.print(table)
