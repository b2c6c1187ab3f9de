"""The report's runs: which scenarios, how quick mode and a model swap change them, the cache.

Every run goes through `vivsim.sweep.run_many`, which reuses a result file whose stored
scenario hash and solver version match: that is the report's cache (SPEC section 2). A run
is named after its role in the report, so its file is `runs/NAME.h5`.

Quick mode keeps the physics of each scenario and shortens what costs time: a coarse
Navier-Stokes grid, 60 s instead of 200 s, the controller at 30 s and the uncertainty at
35 s (the paper's 5 s gap kept), a sweep over whole Ur values only.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from ..io import Result
from ..scenario import LoadedScenario, Scenario, load, with_overrides
from ..sweep import PointResult, parse_range, run_many, sweep_points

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
            from ..errors import ScenarioError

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
    base = load(scenarios / "validation-sweep-base.yaml")
    for label, dof in SWEEP_DOFS.items():
        renamed = prepare(base, mode, name=f"{base.scenario.name}-{label}")
        names = [plan.add(p) for p in sweep_points(renamed, list(mode.urs), dof)]
        plan.sweep[label] = names
    return plan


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
        return {k: float(v) for k, v in self.result.summary.items()}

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
    points = list(plan.points.values())
    results = run_many(points, runs_dir, jobs=jobs, scheduler=scheduler, progress=progress)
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
