"""The report's runs: which scenarios (as vivsim.report.mode changes them), and the cache.

Every run goes through `vivsim.batch.sweep.run_many`, which reuses a result file whose
stored scenario hash and solver version match: that is the report's cache (README,
'Commands'). A run is named after its role in the report, so its file is `runs/NAME.h5`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from vivsim.batch.sweep import PointResult, run_forked, run_many, sweep_points
from vivsim.output.result_file import Result
from vivsim.report.mode import (
    CFL_STUDY,
    FORK_GROUP,
    GRID_FACTORS,
    PAPER_RUNS,
    QUICK_SEEDS,
    SEEDS,
    SWEEP_DOFS,
    Mode,
    prepare,
    scaled_grid,
)
from vivsim.report.runs_validation import plan_validation
from vivsim.scenario import LoadedScenario, Scenario, load, with_overrides
from vivsim.scenario.packaged import SWEEP_BASE


@dataclass
class Plan:
    """The report's runs by name, in the order they are submitted."""

    mode: Mode
    points: dict[str, LoadedScenario] = field(default_factory=dict)
    grids: dict[str, str] = field(default_factory=dict)  # convergence level -> run name
    sweep: dict[str, list[str]] = field(default_factory=dict)  # '2dof'/'1dof' -> run names
    paper: dict[str, str] = field(default_factory=dict)  # 'free', 'smc-uncertain', ... -> name
    #: 'nn-composite-uncertain', ... -> run names over the network seeds (SEEDS order)
    seeds: dict[str, list[str]] = field(default_factory=dict)
    #: 'free', 'smc', ... -> the run name of that paper case at CFL_STUDY
    cfl: dict[str, str] = field(default_factory=dict)
    #: f / f_0 -> forced-oscillation run; Re -> fixed-cylinder run (vivsim.report.runs_validation)
    forced: dict[float, str] = field(default_factory=dict)
    reynolds: dict[float, str] = field(default_factory=dict)
    #: alpha -> constant-rotation run; 'rotary', 'jets' -> the other flow-actuation runs
    rotation: dict[float, str] = field(default_factory=dict)
    actuation: dict[str, str] = field(default_factory=dict)
    #: 'rotary' -> {'fine', 'cfl0.25': run name}: vivsim's own resolution check of the case
    actuation_checks: dict[str, dict[str, str]] = field(default_factory=dict)
    #: '2dof'/'1dof' -> {'coarse', 'default', 'fine', 'cfl0.35', ..., 'r60', ...: run name}
    study: dict[str, dict[str, str]] = field(default_factory=dict)
    #: (parent, t_fork, children): runs forked from a shared free-vibration state
    forks: list[tuple[LoadedScenario, float, list[LoadedScenario]]] = field(default_factory=list)

    def add(self, loaded: LoadedScenario) -> str:
        self.points[loaded.scenario.name] = loaded
        return loaded.scenario.name


def plan_runs(scenarios: Path, mode: Mode) -> Plan:
    scenarios = Path(scenarios)
    plan = Plan(mode)
    fixed = prepare(load(scenarios / "fixed-re150.yaml"), mode)
    for level, factor in GRID_FACTORS.items():
        if factor == 1.0:
            plan.grids[level] = plan.add(fixed)
        else:
            name = f"{fixed.scenario.name}-{level}"
            loaded = with_overrides(fixed, name=name, **scaled_grid(fixed.scenario, factor))
            plan.grids[level] = plan.add(loaded)
    for kind in PAPER_RUNS:
        for suffix in ("", "-uncertain"):
            loaded = prepare(load(scenarios / f"paper-{kind}{suffix}.yaml"), mode)
            plan.paper[kind + suffix] = plan.add(loaded)
    _plan_forks(plan, scenarios, mode)
    base = load(scenarios / f"{SWEEP_BASE}.yaml")
    for label, dof in SWEEP_DOFS.items():
        renamed = prepare(base, mode, name=f"{base.scenario.name}-{label}")
        names = [plan.add(p) for p in sweep_points(renamed, list(mode.urs), dof)]
        plan.sweep[label] = names
    plan_validation(plan, scenarios, mode)
    return plan


def _plan_forks(plan: Plan, scenarios: Path, mode: Mode) -> None:
    """Seed ensembles of the network runs and the paper cases at CFL_STUDY, each forked
    from the paper's free run at the controller's switch-on (all eight cases agree up to
    then), in groups of FORK_GROUP."""
    free = prepare(load(scenarios / "paper-free.yaml"), mode)
    t_fork = min(prepare(load(scenarios / f"paper-{k}.yaml"), mode).scenario.controller.start
                 for k in PAPER_RUNS if k != "free")  # fmt: skip
    seeds = QUICK_SEEDS if mode.quick else SEEDS
    kids = []
    for key, name in plan.paper.items():
        if key.startswith("nn-"):
            loaded = plan.points[name]
            plan.seeds[key] = [name]
            for seed in seeds[1:]:
                kid = with_overrides(loaded, name=f"{name}-seed{seed}",
                                     **{"controller.network.seed": seed})  # fmt: skip
                plan.seeds[key].append(kid.scenario.name)
                kids.append(kid)
    _add_groups(plan, free, t_fork, kids)
    cfl = {"fluid.cfl": CFL_STUDY}
    parent = with_overrides(free, name=f"{free.scenario.name}-cfl{CFL_STUDY:g}", **cfl)
    kids = []
    for key, name in plan.paper.items():
        kid = with_overrides(plan.points[name], name=f"{name}-cfl{CFL_STUDY:g}", **cfl)
        plan.cfl[key] = kid.scenario.name
        kids.append(kid)
    _add_groups(plan, parent, t_fork, kids)


def _add_groups(plan: Plan, parent: LoadedScenario, t_fork: float, kids: list) -> None:
    for i in range(0, len(kids), FORK_GROUP):
        plan.forks.append((parent, t_fork, kids[i : i + FORK_GROUP]))


@dataclass
class Run:
    """One finished (or failed) run: the worker's record and the result file's contents."""

    name: str
    point: PointResult
    result: Result | None
    scenario: Scenario

    @property
    def ok(self) -> bool:
        return self.result is not None

    @property
    def summary(self) -> dict:
        if self.result is None:
            return {}
        return {k: v if isinstance(v, str) else float(v)
                for k, v in self.result.summary.items()}  # fmt: skip

    def value(self, key: str) -> float:
        return self.summary.get(key, math.nan)

    @property
    def controller_start(self) -> float | None:
        c = self.scenario.controller
        return c.start if c is not None and c.kind != "none" else None

    @property
    def uncertainty_start(self) -> float | None:
        u = self.scenario.uncertainty
        return u.start if u is not None else None

    @property
    def switches(self) -> dict[str, float]:
        marks = {}
        if self.controller_start is not None:
            marks["controller on"] = self.controller_start
        if self.uncertainty_start is not None:
            marks["uncertainty on"] = self.uncertainty_start
        return marks


def execute(plan: Plan, runs_dir: Path, jobs, scheduler, progress) -> dict[str, Run]:
    """The plan's runs, then its forked groups (on the process pool; Dask runs the plain
    runs only, the groups go to local processes)."""
    points = list(plan.points.values())
    n_forked = sum(len(kids) for _, _, kids in plan.forks)
    total = len(points) + n_forked

    def plain_progress(done, _):
        if progress:
            progress(done, total)

    if hasattr(progress, "skip"):  # reused runs stay out of the ETA's rate (pool.execute)
        plain_progress.skip = progress.skip
    plain_progress(0, total)  # the count is known before the first run ends

    results = run_many(points, runs_dir, jobs=jobs, scheduler=scheduler, progress=plain_progress)
    sizes = [len(kids) for _, _, kids in plan.forks]

    def fork_progress(done_groups, _):
        if progress:
            progress(len(points) + sum(sizes[:done_groups]), total)

    grouped = run_forked(plan.forks, runs_dir, jobs=jobs, progress=fork_progress)
    for (_, _, kids), group in zip(plan.forks, grouped):
        points += kids
        results += group
    runs = {}
    for loaded, point in zip(points, results):
        res = None
        if point.ok:
            try:
                res = Result(point.path)
            except (OSError, KeyError) as exc:
                point.ok, point.error = False, f"cannot read {point.path}: {exc}"
        runs[loaded.scenario.name] = Run(loaded.scenario.name, point, res, loaded.scenario)
    return runs
