"""Many independent runs: reduced-velocity sweeps and the report's runs.

Runs go to worker processes (`jobs`), or to a Dask distributed cluster when a scheduler
address is given (`pip install vivsim[cluster]`). Each point writes its own HDF5 file;
a point whose file exists with the same scenario hash and solver version is reused (so
sweeps resume); a failed point is recorded with its message and the others go on.
The Numba cache is warmed in the parent first: several processes compiling into one
cache at once is a known source of crashes.

Threads: a pool of W workers never oversubscribes the cores. A Navier-Stokes point whose
`fluid.threads` is unset runs on `threads_per_worker(W, cores)` = max(1, cores // W)
threads; one that sets it keeps it, with one warning if W x threads exceeds the cores.
When fewer points than workers are left, the running ones take the idle cores
(vivsim.batch.pool). The thread count changes no result and is not in the scenario hash
(reuse still works).
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vivsim.batch.pool import execute, pool_workers
from vivsim.common import signals
from vivsim.common.errors import (
    CheckpointError,
    OutputError,
    ScenarioError,
    VivsimError,
    one_line,
)
from vivsim.fluid import registry as fluids
from vivsim.scenario import LoadedScenario, load_text, with_overrides


@dataclass
class PointResult:
    name: str
    path: str
    ok: bool
    summary: dict = field(default_factory=dict)
    error: str = ""
    wall_time: float = 0.0
    reused: bool = False
    #: continued from a shared parent state (sweep.run_group): its wall time includes the
    #: parent's, which it shared with the other runs of the group
    forked: bool = False


def parse_range(spec: str, default_step: float = 0.5, option: str = "--ur") -> list[float]:
    """'3:9' -> 3, 3.5, ..., 9; '3:9:1' -> 3, 4, ..., 9; '5' -> [5]; several, comma-separated,
    are merged in increasing order ('3:9:1,3.5,7.25'); errors name `option`."""
    values = set()
    for part in spec.split(","):
        values.update(_parse_one_range(part.strip(), spec, default_step, option))
    if len(values) > 1000:
        raise ScenarioError(f"{option}: '{spec}' gives {len(values)} points; at most 1000 are "
                            "allowed")  # fmt: skip
    return sorted(values)


def _parse_one_range(part: str, spec: str, default_step: float, option: str) -> list[float]:
    usage = (f"{option}: '{spec}' is not allowed: use START:END[:STEP], e.g. 3:9, or several, "
             "comma-separated")  # fmt: skip
    try:
        parts = [float(p) for p in part.split(":")]
    except ValueError:
        raise ScenarioError(usage) from None
    if len(parts) == 1:
        parts = [parts[0], parts[0], default_step]
    elif len(parts) == 2:
        parts.append(default_step)
    if len(parts) != 3:
        raise ScenarioError(usage)
    start, end, step = parts
    if not all(math.isfinite(p) for p in parts) or start <= 0 or end < start or step <= 0:
        raise ScenarioError(
            f"{option}: '{spec}' is not allowed: need 0 < START <= END and STEP > 0"
        )
    n = int(math.floor((end - start) / step + 1e-9)) + 1
    if n > 1000:
        raise ScenarioError(f"{option}: '{spec}' gives {n} points; at most 1000 are allowed")
    values = [round(start + k * step, 10) for k in range(n)]
    if len(set(values)) != len(values):
        raise ScenarioError(
            f"{option}: '{spec}' is not allowed: STEP {step:g} is below the resolution 1e-10, so "
            "points coincide"
        )
    return values


def _ur_text(ur: float, decimals: int) -> str:
    """Ur with `decimals` decimals, or, for a value with more than four (a bisection point
    of `calibrate --refine`, such as 7.84375), all its own (up to ten), so that two such
    points made in different calls never share a name (and so a file)."""
    if round(ur, 4) != ur:
        decimals = max(decimals, next((d for d in range(5, 11) if round(ur, d) == ur), 10))
    return f"{ur:0{decimals + 3}.{decimals}f}"


def point_names(base: str, urs: list[float]) -> list[str]:
    """One distinct name per reduced velocity: 'BASE-ur05.00', with more decimals only
    when two points would otherwise share a name (and so a file), or for a value with
    more than four (_ur_text)."""
    for decimals in range(2, 11):
        names = [f"{base}-ur{_ur_text(ur, decimals)}" for ur in urs]
        if len(set(names)) == len(names):
            return names
    names = [f"{base}-ur{ur!r}" for ur in urs]
    if len(set(names)) != len(names):
        dup = next(u for u in urs if urs.count(u) > 1)
        raise ScenarioError(f"--ur: Ur = {dup!r} is listed twice; each point must differ")
    return names


def sweep_points(base: LoadedScenario, urs: list[float], dof: list[str] | None = None):
    """One scenario per reduced velocity (mass kept; stiffness replaced by Ur)."""
    s = base.scenario
    if not s.structure.dof:
        raise ScenarioError(
            "sweep: the base scenario has dof: [] (a fixed cylinder); nothing to sweep"
        )
    points = []
    for ur, name in zip(urs, point_names(s.name, urs)):
        changes = {
            "name": name,
            "structure.reduced_velocity": ur,
            "structure.stiffness": None,
        }
        if dof is not None:
            changes["structure.dof"] = dof
        points.append(with_overrides(base, **changes))
    return points


def _clean(summary: dict) -> dict:
    """A run's summary with numbers as floats (picklable, JSON-ready); text kept."""
    return {k: v if isinstance(v, str) else float(v) for k, v in summary.items()}


def threads_per_worker(workers: int, cores: int) -> int:
    """Threads for each of `workers` processes sharing `cores` cores: max(1, cores // W)."""
    return max(1, cores // max(1, workers))


def with_pool_threads(points: list[LoadedScenario], workers: int,
                      cores: int | None = None) -> list[LoadedScenario]:  # fmt: skip
    """The points with `fluid.threads` set for a pool of `workers` processes (module
    docstring): unset -> threads_per_worker; set -> kept, warned once if it oversubscribes."""
    from vivsim.common.cores import available_cores

    cores = available_cores() if cores is None else cores
    share = threads_per_worker(workers, cores)
    out, over = [], 0
    for p in points:
        threads = p.scenario.fluid.threads
        if not fluids.entry(p.scenario.fluid.model).threaded:
            out.append(p)
        elif threads is None:
            out.append(p if workers == 1 else with_overrides(p, **{"fluid.threads": share}))
        else:
            out.append(p)
            over = max(over, threads if workers * threads > cores else 0)
    if over:
        warnings.warn(f"sweep: {workers} worker processes x fluid.threads {over} > {cores} "
                      f"cores: the runs oversubscribe the cores and slow each other down; "
                      f"leave fluid.threads unset for cores // workers = {share}",
                      stacklevel=3)  # fmt: skip
    return out


def run_point(text: str, out: str, follow_cores: bool = False) -> PointResult:
    """Run one scenario (given as YAML text) to `out`; never raises for a failed run.
    follow_cores: its thread count is the pool's choice, so in a pool worker it follows
    the cores the pool's other points leave free (vivsim.batch.pool.FreeCores)."""
    from vivsim.batch import pool
    from vivsim.simulation import runner
    from vivsim.simulation.build import fluid_model

    if signals.PENDING["signal"] is not None:  # the sweep is being stopped: no new point
        raise KeyboardInterrupt
    loaded = load_text(text)
    path = Path(out)
    start = time.perf_counter()
    previous = runner.completed_summary(path, loaded)
    if previous is not None:
        return PointResult(loaded.scenario.name, out, True, previous, "", 0.0, reused=True)
    fluid, share = None, None
    try:
        if follow_cores and pool.POOL_CORES and fluids.entry(loaded.scenario.fluid.model).threaded:
            fluid = fluid_model(loaded.scenario)
            share = pool.FreeCores(fluid, *pool.POOL_CORES)
        with share or contextlib.nullcontext():
            summary = _resumed(loaded, path, fluid, share)
            if summary is None:  # a file here is a stale result of this point: replace it
                if fluid is not None:
                    fluid = share.fluid = fluid_model(loaded.scenario)
                _, summary, _ = runner.run(loaded, out=path, force=True, fluid=fluid,
                                           progress=share)  # fmt: skip
        clean = _clean(summary)
        return PointResult(loaded.scenario.name, out, True, clean, "", time.perf_counter() - start)
    except VivsimError as exc:
        return PointResult(
            loaded.scenario.name, out, False, {}, str(exc), time.perf_counter() - start
        )
    except Exception as exc:  # noqa: BLE001 - record and go on; the sweep must survive a point
        msg = f"{type(exc).__name__}: {exc} | {traceback.format_exc(limit=3)!r}"
        return PointResult(loaded.scenario.name, out, False, {}, msg, time.perf_counter() - start)


def _resumed(loaded: LoadedScenario, path: Path, fluid, share) -> dict | None:
    """The point continued from its own checkpoint (an interrupted sweep, rerun), or None
    where it has none that --resume would take (then it runs afresh)."""
    from vivsim.output.result_file import checkpoint_path
    from vivsim.simulation import runner

    if not checkpoint_path(path).is_file():
        return None
    try:
        return runner.run(loaded, out=path, resume=True, fluid=fluid, progress=share)[1]
    except (CheckpointError, ScenarioError):
        return None


def run_group(parent_text: str, t_fork: float, tasks: list[tuple[str, str]]) -> list[PointResult]:
    """Run `parent` to t_fork once, then each (scenario text, out) of `tasks` from that state
    (`Simulation.fork`): runs that share their history up to t_fork (a free-vibration phase
    before different controllers or seeds) pay for it once. Completed files are reused."""
    from vivsim.simulation import runner
    from vivsim.simulation.loop import Simulation

    parent = None
    out = []
    for text, path in tasks:
        loaded = load_text(text)
        start = time.perf_counter()
        previous = runner.completed_summary(Path(path), loaded)
        if previous is not None:
            out.append(PointResult(loaded.scenario.name, path, True, previous, "", 0.0, True))
            continue
        try:
            if parent is None:
                parent = Simulation(load_text(parent_text))
                parent.run(end=t_fork)
            _, summary, _ = runner.run(loaded, out=Path(path), force=True, start_from=parent)
            clean = _clean(summary)
            out.append(PointResult(loaded.scenario.name, path, True, clean, "",
                                   time.perf_counter() - start, forked=True))  # fmt: skip
        except Exception as exc:  # noqa: BLE001 - record and go on, as run_point does
            out.append(PointResult(loaded.scenario.name, path, False, {}, one_line(exc),
                                   time.perf_counter() - start))  # fmt: skip
    return out


def run_forked(
    groups: list[tuple[LoadedScenario, float, list[LoadedScenario]]],
    out_dir: Path,
    jobs: int | None = None,
    progress=None,
) -> list[list[PointResult]]:
    """`run_group` for each (parent, t_fork, children) on the process pool, in order."""
    out_dir = prepare_out_dir(out_dir)
    flat = with_pool_threads([x for p, _, kids in groups for x in (p, *kids)],
                             pool_workers(jobs, len(groups)))  # fmt: skip
    threaded = iter(flat)  # back into groups, in order
    groups = [(next(threaded), t, [next(threaded) for _ in kids]) for _, t, kids in groups]
    tasks = [(p.text, t, [(c.text, str(out_dir / f"{c.scenario.name}.h5")) for c in kids])
             for p, t, kids in groups]  # fmt: skip
    warm_numba_cache([p for p, _, _ in groups])
    return execute(run_group, tasks, jobs, None, progress)


def warm_numba_cache(points: list[LoadedScenario]) -> None:
    """Compile the models' kernels once, here, before workers read numba's cache (several
    processes compiling into one cache at once is a known source of crashes)."""
    for name in dict.fromkeys(p.scenario.fluid.model for p in points):
        warm_up = fluids.entry(name).warm_up
        if warm_up is not None:
            warm_up()


def run_many(
    points: list[LoadedScenario],
    out_dir: Path,
    jobs: int | None = None,
    scheduler: str | None = None,
    progress=None,
) -> list[PointResult]:
    """Run every point; results in the order of `points`. `progress(done, total)` is called."""
    out_dir = prepare_out_dir(out_dir)
    chosen = [p.scenario.fluid.threads is None for p in points]  # the pool sets these
    if not scheduler:  # a Dask worker's cores are the cluster's to share out
        points = with_pool_threads(points, pool_workers(jobs, len(points)))
    tasks = [(p.text, str(out_dir / f"{p.scenario.name}.h5"), follow)
             for p, follow in zip(points, chosen)]  # fmt: skip
    paths = [t[1] for t in tasks]
    if len(set(paths)) != len(paths):
        dup = next(p for p in paths if paths.count(p) > 1)
        raise ScenarioError(f"two points would write the same file {dup}; give them distinct names")
    warm_numba_cache(points)
    return execute(run_point, tasks, jobs, scheduler, progress)


def prepare_out_dir(out_dir: Path) -> Path:
    """The sweep's output directory, created; ScenarioError if a file is in the way."""
    from vivsim.output.result_file import output_directory

    return output_directory(out_dir, "the sweep writes")


SWEEP_COLUMNS = ("ur", "y_max_over_D", "x_amplitude_over_D", "f_y_over_f_n", "strouhal",
                 "cd_mean", "wall_time_s", "status", "error", "warnings")  # fmt: skip


def sweep_table(urs: list[float], results: list[PointResult]) -> list[dict]:
    rows = []
    for ur, r in zip(urs, results):
        s = r.summary
        rows.append({
            "ur": ur,
            "y_max_over_D": s.get("y_max", math.nan),
            "x_amplitude_over_D": s.get("x_amplitude", math.nan),
            "f_y_over_f_n": s.get("f_y/f_n", math.nan),
            "strouhal": s.get("strouhal", math.nan),
            "cd_mean": s.get("cd_mean", math.nan),
            "wall_time_s": s.get("wall_time_s", r.wall_time),
            "status": "reused" if r.reused else ("ok" if r.ok else "failed"),
            "error": r.error.splitlines()[0] if r.error else "",
            "warnings": s.get("warnings", ""),
        })  # fmt: skip
    return rows


def _cell(key: str, v):
    if not isinstance(v, float):
        return v
    return f"{v:.10g}" if key == "ur" else f"{v:.6g}"  # Ur: as many digits as the names


def write_csv(rows: list[dict], path: Path) -> Path:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    try:
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else list(SWEEP_COLUMNS))
            w.writeheader()
            for row in rows:
                w.writerow({k: _cell(k, v) for k, v in row.items()})
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def plot_sweep(rows: list[dict], path: Path, base) -> Path:
    """Amplitude response y_max/D against Ur (PNG and PDF, vivsim.post.style), titled with the
    base scenario's m*, dof and Re; the literature's points only where their m* matches."""
    from vivsim.common.reference import load_reference
    from vivsim.post.style import amplitude_response, figure, legend_below, save, styled
    from vivsim.scenario import derive

    m_star = derive(base).mass_ratio
    dof = "2-DOF" if len(base.structure.dof) == 2 else "1-DOF"
    with styled():
        fig, ax = figure(3.2)
        ur = np.array([r["ur"] for r in rows])
        amp = np.array([r["y_max_over_D"] for r in rows], dtype=float)
        amplitude_response(ax, {f"vivsim, {dof}": (ur, amp, "ko-")}, load_reference(), m_star)
        ax.set_title(f"{base.name}: {base.fluid.model}, Re {base.flow.reynolds:g}, "
                     f"m* = {m_star:.3g}, {dof}")  # fmt: skip
        legend_below(fig, ncols=1)
        return save(fig, path)
