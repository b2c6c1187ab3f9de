"""How the report changes the scenarios it runs: quick mode (coarse, short runs) and a
swap of every scenario to one fluid model; and the grid scalings its studies share.

Quick mode keeps the physics of each scenario and shortens what costs time: the fluid
model's coarse keys (its registry entry's `coarse`: a coarse Navier-Stokes grid), 60 s
instead of 200 s, the controller at 30 s and the uncertainty at 35 s (the paper's 5 s gap
kept), a sweep over whole Ur values only.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from vivsim.batch.sweep import parse_range
from vivsim.common.errors import ScenarioError
from vivsim.fluid import registry as fluids
from vivsim.fluid.navier_stokes.parameters import SCENARIO_MIN_GRID
from vivsim.scenario import LoadedScenario, Scenario, with_overrides

QUICK_END = 60.0
QUICK_CONTROLLER_START = 30.0
QUICK_UNCERTAINTY_START = 35.0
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
#: short names of `--model` beside the registry's own
MODEL_ALIASES = {"wake": "wake-oscillator", "ns": "navier-stokes"}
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
            models = [self.model] if self.model else list(fluids.names())
            coarse = "".join(
                f"{m}: " + ", ".join(f"{k} {v:g}" for k, v in fluids.entry(m).coarse.items())
                + "; " for m in models if fluids.entry(m).coarse)  # fmt: skip
            parts.append(
                f"QUICK MODE: {coarse}runs of {QUICK_END:g} s, controller on at "
                f"{QUICK_CONTROLLER_START:g} s, uncertainty at {QUICK_UNCERTAINTY_START:g} s"
            )
        if self.model:
            parts.append(f"every scenario swapped to the {self.model} model")
        return "; ".join(parts)


def resolve_mode(quick: bool, models: str | None, urs) -> Mode:
    name = models if models is not None else os.environ.get(MODEL_ENV) or None
    model = None
    if name is not None:
        allowed = {**{n: n for n in fluids.names()}, **MODEL_ALIASES}
        if name not in allowed:
            raise ScenarioError(
                f"report models: '{name}' is not allowed; use one of {', '.join(allowed)}"
            )
        model = allowed[name]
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
        changes.update(fluids.entry(model).coarse)
        changes["time.end"] = min(QUICK_END, s.time.end)
        if s.controller is not None:
            changes["controller.start"] = QUICK_CONTROLLER_START
        if s.uncertainty is not None:
            changes["uncertainty.start"] = QUICK_UNCERTAINTY_START
    changes.update(extra)
    return with_overrides(loaded, **changes) if changes else loaded


def scaled_grid(s: Scenario, factor: float) -> dict:
    """n_theta and n_r scaled by `factor` (n_theta to a multiple of 8, n_r of 4; r_outer kept)."""
    g = s.fluid.grid
    n_theta = max(SCENARIO_MIN_GRID["n_theta"], 8 * round(g.n_theta * factor / 8))
    n_r = max(SCENARIO_MIN_GRID["n_r"], 4 * round(g.n_r * factor / 4))
    return {"fluid.grid.n_theta": n_theta, "fluid.grid.n_r": n_r}


