"""The report's runs: which scenarios, how quick mode and a model swap change them, the cache.

Every run goes through `vivsim.sweep.run_many`, which reuses a result file whose stored
scenario hash and solver version match: that is the report's cache (README, 'Commands'). A run
is named after its role in the report, so its file is `runs/NAME.h5`.

Quick mode keeps the physics of each scenario and shortens what costs time: a coarse
Navier-Stokes grid, 60 s instead of 200 s, the controller at 30 s and the uncertainty at
35 s (the paper's 5 s gap kept), a sweep over whole Ur values only.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

from vivsim.batch.sweep import PointResult, parse_range, run_forked, run_many, sweep_points
from vivsim.output.result_file import Result
from vivsim.report.runs_validation import FORCED_RATIOS, REYNOLDS, plan_validation  # noqa: F401
from vivsim.scenario import LoadedScenario, Scenario, load, with_overrides

QUICK_END = 60.0
QUICK_CONTROLLER_START = 30.0
QUICK_UNCERTAINTY_START = 35.0
QUICK_GRID = {"n_theta": 64, "n_r": 48, "r_outer": 15.0}
QUICK_URS = [3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
FULL_URS = "3:9:0.5"
#: grid factors of the convergence study: a constant refinement ratio of 1.5
GRID_FACTORS = {"coarse": 2.0 / 3.0, "default": 1.0, "fine": 1.5}
#: the paper's runs (file stem after 'paper-'), free vibration first
PAPER_RUNS = ("free", "smc", "nn-simple", "nn-composite")
SWEEP_DOFS = {"2dof": ["x", "y"], "1dof": ["y"]}
#: network seeds of the ensembles (seed 1 is the paper run itself); quick mode: the first two
SEEDS = (1, 2, 3, 4, 5)
QUICK_SEEDS = (1, 2)
#: the time-step study: every paper case again at this CFL target (the scenarios use 0.5)
CFL_STUDY = 0.25
#: children per forked group (sweep.run_group): each group recomputes the free phase once
FORK_GROUP = 4
MODEL_ALIASES = {"wake": "wake-oscillator", "wake-oscillator": "wake-oscillator",
                 "ns": "navier-stokes", "navier-stokes": "navier-stokes"}  # fmt: skip
#: environment variable that swaps every scenario to one fluid model (e.g. 'wake')
MODEL_ENV = "VIVSIM_REPORT_MODEL"


@dataclass(frozen=True)
class Mode:
    """How the report changes the scenarios: quick or as they are, and an optional model swap."""

    quick: bool = False
    model: str | None = None
    urs: tuple[float, ...] = ()

    @property
    def label(self) -> str:
        """The warning put on every caption in quick or swapped mode ('' otherwise)."""
        parts = []
        if self.quick:
            g = QUICK_GRID
            grid = ("" if self.model == "wake-oscillator" else f"Navier-Stokes grid "
                    f"{g['n_theta']} x {g['n_r']} (r_outer {g['r_outer']:g} D), ")  # fmt: skip
            parts.append(
                f"QUICK MODE: {grid}runs of {QUICK_END:g} s, controller on at "
                f"{QUICK_CONTROLLER_START:g} s, uncertainty at {QUICK_UNCERTAINTY_START:g} s"
            )
        if self.model:
            parts.append(f"every scenario swapped to the {self.model} model")
        return "; ".join(parts)


def resolve_mode(quick: bool, models: str | None, urs) -> Mode:
    name = models if models is not None else os.environ.get(MODEL_ENV) or None
    model = None
    if name is not None:
        if name not in MODEL_ALIASES:
            from vivsim.common.errors import ScenarioError

            raise ScenarioError(
                f"report models: '{name}' is not allowed; use one of {', '.join(MODEL_ALIASES)}"
            )
        model = MODEL_ALIASES[name]
    if urs is None:
        urs = QUICK_URS if quick else parse_range(FULL_URS)
    # The Ur = 5 table needs the Ur = 5 point.
    urs = sorted(set(float(u) for u in urs) | {5.0})
    return Mode(quick=quick, model=model, urs=tuple(urs))


def prepare(loaded: LoadedScenario, mode: Mode, **extra) -> LoadedScenario:
    """The scenario as the report runs it (model swap, quick-mode times and grid, `extra`)."""
    s = loaded.scenario
    changes: dict = {}
    if mode.model is not None and s.fluid.model != mode.model:
        changes["fluid.model"] = mode.model
    model = mode.model or s.fluid.model
    if mode.quick:
        changes["time.end"] = min(QUICK_END, s.time.end)
        if s.controller is not None:
            changes["controller.start"] = QUICK_CONTROLLER_START
        if s.uncertainty is not None:
            changes["uncertainty.start"] = QUICK_UNCERTAINTY_START
        if model == "navier-stokes":
            changes.update({f"fluid.grid.{k}": v for k, v in QUICK_GRID.items()})
    changes.update(extra)
    return with_overrides(loaded, **changes) if changes else loaded


def scaled_grid(s: Scenario, factor: float) -> dict:
    """n_theta and n_r scaled by `factor` (n_theta to a multiple of 8, n_r of 4; r_outer kept)."""
    g = s.fluid.grid
    n_theta = max(32, 8 * round(g.n_theta * factor / 8))
    n_r = max(16, 4 * round(g.n_r * factor / 4))
    return {"fluid.grid.n_theta": n_theta, "fluid.grid.n_r": n_r}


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
    base = load(scenarios / "validation-sweep-base.yaml")
    for label, dof in SWEEP_DOFS.items():
        renamed = prepare(base, mode, name=f"{base.scenario.name}-{label}")
        names = [plan.add(p) for p in sweep_points(renamed, list(mode.urs), dof)]
        plan.sweep[label] = names
    plan_validation(plan, scenarios, mode)
    return plan


#: what each report section reads from the plan: its fields (names or dicts of names),
#: and whether it needs the forked groups (the seed ensembles and the CFL study)
SECTION_NEEDS = {
    1: (("grids",), False), 2: (("sweep", "paper:free"), False), 3: (("paper",), False),
    4: (("paper",), True), 5: (("paper",), True), 6: (("paper",), True),
    7: (("paper",), True), 9: (("paper",), True), 10: ((), False), 11: (("forced",), False),
    12: (("reynolds",), False), 13: (("study",), False), 14: ((), False),
}  # fmt: skip


def restrict(plan: Plan, sections: list[int]) -> Plan:
    """The part of `plan` that `sections` need (section 8, the run times, needs it all)."""
    if 8 in sections:
        return plan
    names, forks = set(), False
    for number in sections:
        fields, needs_forks = SECTION_NEEDS[number]
        forks = forks or needs_forks
        for f in fields:
            attr, _, key = f.partition(":")
            value = getattr(plan, attr)
            value = {key: value[key]} if key else value
            for v in value.values():
                names.update(v.values() if isinstance(v, dict) else
                              [v] if isinstance(v, str) else v)  # fmt: skip
    points = {n: p for n, p in plan.points.items() if n in names}
    return replace(plan, points=points, forks=plan.forks if forks else [])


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
