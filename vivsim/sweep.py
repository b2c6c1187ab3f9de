"""Many independent runs: reduced-velocity sweeps and the report's runs.

Runs go to worker processes (`jobs`), or to a Dask distributed cluster when a scheduler
address is given (`pip install vivsim[cluster]`). Each point writes its own HDF5 file;
a point whose file exists with the same scenario hash and solver version is reused (so
sweeps resume); a failed point is recorded with its message and the others go on.
The Numba cache is warmed in the parent first: several processes compiling into one
cache at once is a known source of crashes.
"""

from __future__ import annotations

import csv
import math
import os
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from . import __version__, solver_revision
from .errors import ScenarioError, VivsimError
from .scenario import LoadedScenario, load_text, with_overrides


@dataclass
class PointResult:
    name: str
    path: str
    ok: bool
    summary: dict = field(default_factory=dict)
    error: str = ""
    wall_time: float = 0.0
    reused: bool = False


def parse_range(spec: str, default_step: float = 0.5) -> list[float]:
    """'3:9' -> 3, 3.5, ..., 9; '3:9:1' -> 3, 4, ..., 9; '5' -> [5]."""
    try:
        parts = [float(p) for p in spec.split(":")]
    except ValueError:
        raise ScenarioError(
            f"--ur: '{spec}' is not allowed: use START:END[:STEP], e.g. 3:9"
        ) from None
    if len(parts) == 1:
        parts = [parts[0], parts[0], default_step]
    elif len(parts) == 2:
        parts.append(default_step)
    if len(parts) != 3:
        raise ScenarioError(f"--ur: '{spec}' is not allowed: use START:END[:STEP], e.g. 3:9")
    start, end, step = parts
    if not all(math.isfinite(p) for p in parts) or start <= 0 or end < start or step <= 0:
        raise ScenarioError(f"--ur: '{spec}' is not allowed: need 0 < START <= END and STEP > 0")
    n = int(math.floor((end - start) / step + 1e-9)) + 1
    if n > 1000:
        raise ScenarioError(f"--ur: '{spec}' gives {n} points; at most 1000 are allowed")
    return [round(start + k * step, 10) for k in range(n)]


def sweep_points(base: LoadedScenario, urs: list[float], dof: list[str] | None = None):
    """One scenario per reduced velocity (mass kept; stiffness replaced by Ur)."""
    s = base.scenario
    if not s.structure.dof:
        raise ScenarioError(
            "sweep: the base scenario has dof: [] (a fixed cylinder); nothing to sweep"
        )
    points = []
    for ur in urs:
        changes = {
            "name": f"{s.name}-ur{ur:05.2f}",
            "structure.reduced_velocity": ur,
            "structure.stiffness": None,
        }
        if dof is not None:
            changes["structure.dof"] = dof
        points.append(with_overrides(base, **changes))
    return points


def _reusable(path: Path, content_hash: str) -> dict | None:
    if not path.exists():
        return None
    try:
        from .io import Result

        res = Result(path)
    except (OSError, KeyError):
        return None
    same = res.attrs.get("scenario_hash") == content_hash
    same = same and res.attrs.get("solver_revision") == solver_revision()
    if same and res.attrs.get("vivsim_version") == __version__ and res.summary:
        return {k: (v.item() if hasattr(v, "item") else v) for k, v in res.summary.items()}
    return None


def run_point(text: str, out: str) -> PointResult:
    """Run one scenario (given as YAML text) to `out`; never raises for a failed run."""
    from . import runner

    loaded = load_text(text)
    path = Path(out)
    start = time.perf_counter()
    previous = _reusable(path, loaded.content_hash)
    if previous is not None:
        return PointResult(loaded.scenario.name, out, True, previous, "", 0.0, reused=True)
    try:
        _, summary, _ = runner.run(loaded, out=path)
        clean = {k: float(v) for k, v in summary.items()}
        return PointResult(loaded.scenario.name, out, True, clean, "", time.perf_counter() - start)
    except VivsimError as exc:
        return PointResult(
            loaded.scenario.name, out, False, {}, str(exc), time.perf_counter() - start
        )
    except Exception as exc:  # noqa: BLE001 - record and go on; the sweep must survive a point
        msg = f"{type(exc).__name__}: {exc} | {traceback.format_exc(limit=3)!r}"
        return PointResult(loaded.scenario.name, out, False, {}, msg, time.perf_counter() - start)


def warm_numba_cache(points: list[LoadedScenario]) -> None:
    """Compile the CFD kernels once, here, before workers read the cache: one step of a tiny
    grid compiles every kernel for the same argument types as any grid."""
    if any(p.scenario.fluid.model == "navier-stokes" for p in points):
        from .fluid.base import BodyMotion
        from .fluid.navier_stokes import NavierStokes

        model = NavierStokes(reynolds=100.0, n_theta=32, n_r=16, r_outer=10.0)
        model.set_time_step(model.stable_dt())
        model.advance(0.0, model.stable_dt(), BodyMotion())


def run_many(
    points: list[LoadedScenario],
    out_dir: Path,
    jobs: int | None = None,
    scheduler: str | None = None,
    progress=None,
) -> list[PointResult]:
    """Run every point; results in the order of `points`. `progress(done, total)` is called."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    tasks = [(p.text, str(out_dir / f"{p.scenario.name}.h5")) for p in points]
    warm_numba_cache(points)
    results: list[PointResult | None] = [None] * len(tasks)
    done = 0
    if scheduler:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed

        with Client(scheduler) as client:
            futures = {client.submit(run_point, *t, pure=False): i for i, t in enumerate(tasks)}
            for fut in dask_completed(futures):
                results[futures[fut]] = fut.result()
                done += 1
                if progress:
                    progress(done, len(tasks))
        return results  # type: ignore[return-value]
    jobs = max(1, jobs or os.cpu_count() or 1)
    if jobs == 1 or len(tasks) == 1:
        for i, t in enumerate(tasks):
            results[i] = run_point(*t)
            if progress:
                progress(i + 1, len(tasks))
        return results  # type: ignore[return-value]
    with ProcessPoolExecutor(
        max_workers=min(jobs, len(tasks)), mp_context=get_context("spawn")
    ) as pool:
        futures = {pool.submit(run_point, *t): i for i, t in enumerate(tasks)}
        for fut in as_completed(futures):
            results[futures[fut]] = fut.result()
            done += 1
            if progress:
                progress(done, len(tasks))
    return results  # type: ignore[return-value]


SWEEP_COLUMNS = ("ur", "y_max_over_D", "x_amplitude_over_D", "f_y_over_f_n", "strouhal",
                 "cd_mean", "wall_time_s", "status", "error")  # fmt: skip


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
        })  # fmt: skip
    return rows


def write_csv(rows: list[dict], path: Path) -> Path:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else list(SWEEP_COLUMNS))
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    os.replace(tmp, path)
    return path


def plot_sweep(rows: list[dict], path: Path, title: str, reference: bool = True) -> Path:
    """Amplitude response y_max/D against Ur, with the literature's points."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .reference import load_reference

    fig, ax = plt.subplots(figsize=(6, 4))
    ur = np.array([r["ur"] for r in rows])
    amp = np.array([r["y_max_over_D"] for r in rows], dtype=float)
    ax.plot(ur, amp, "o-", color="k", label="vivsim")
    if reference:
        d = load_reference()["sweep"]["one_dof_m2"]
        lo, hi = np.array(d["y_max_low"]), np.array(d["y_max_high"])
        ax.errorbar(
            d["ur"],
            (lo + hi) / 2,
            yerr=(hi - lo) / 2,
            fmt="s",
            mfc="none",
            capsize=3,
            color="C3",
            label=d["label"],
        )
    ax.set(xlabel="reduced velocity Ur = U / (f_n D)", ylabel="y_max / D", title=title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path
