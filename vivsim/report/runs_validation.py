"""The report's validation runs beyond the paper's (sections 11-13 and 16; vivsim.report.runs):

- forced oscillation: scenarios/forced-re185.yaml at the f/f_0 of FORCED_RATIOS;
- the fixed cylinder over Re (REYNOLDS): fixed-re150.yaml at each Re (Re 150 is the
  convergence study's default run), longer near the onset of shedding (REYNOLDS_END);
- the moving-body study at Ur = 5 (the sweep's base, 1-DOF and 2-DOF): the sweep's Ur = 5
  run is the default level; three grids (GRID_FACTORS), the time step at STUDY_CFLS and
  the outer radius at STUDY_RADII (n_r scaled so that the log-polar cells keep their
  shape, n_r ~ ln(2 r_outer) / dtheta);
- flow actuation at Re 100: rotating-re100.yaml at each of ROTATION_RATES, the rotary
  oscillation and the jets (ACTUATION_RUNS); the rotary oscillation also on the fine grid,
  at a smaller time step and in a larger domain (ACTUATION_CHECKS).
"""

from __future__ import annotations

import math
from pathlib import Path

from vivsim.fluid import registry as fluids
from vivsim.report.mode import GRID_FACTORS, prepare, scaled_grid
from vivsim.scenario import load, with_overrides

#: forcing frequencies f / f_0 of the forced runs (those of reference.yaml 'forced')
FORCED_RATIOS = (0.8, 1.0, 1.1, 1.2)
#: the fixed cylinder's Reynolds numbers (Re 150: the convergence study's default run)
REYNOLDS = (60.0, 80.0, 100.0, 150.0, 200.0)
#: longer runs where shedding grows slowly (close to its onset at Re ~ 47)
REYNOLDS_END = {60.0: 300.0, 80.0: 250.0}
#: the moving-body study: Ur, CFL targets beyond the scenario's, outer radii (in the
#: scenario's r_outer) beyond 1
STUDY_UR = 5.0
STUDY_CFLS = (0.35, 0.25)
STUDY_RADII = (1.5, 2.0)
#: the constant rotation rates alpha = Omega R / U of section 16 (rotating-re100.yaml)
ROTATION_RATES = (0.5, 1.0, 1.5, 1.8, 1.9, 2.0)
#: section 16's other flow-actuation runs: role -> scenario file
ACTUATION_RUNS = {"rotary": "rotary-oscillation-re100.yaml", "jets": "jets-re100.yaml"}
#: the flow-actuation runs rerun on the convergence study's fine grid, at this CFL target
#: and with the study's largest outer radius: is vivsim's own value resolved where the two
#: codes disagree?
ACTUATION_CHECKS = ("rotary",)
ACTUATION_CHECK_CFL = 0.25


def radius_grid(grid, factor: float) -> dict:
    """r_outer times `factor` and n_r scaled by ln(2 r_outer) (to a multiple of 4), so
    that the log-polar cells keep the aspect ratio of the scenario's grid."""
    r = grid.r_outer * factor
    n_r = 4 * round(grid.n_r * math.log(2 * r) / math.log(2 * grid.r_outer) / 4)
    return {"fluid.grid.r_outer": r, "fluid.grid.n_r": n_r}


def plan_validation(plan, scenarios: Path, mode) -> None:
    """Add sections 11-13's runs to `plan` (after the paper's, the sweeps' and the grids')."""
    forced = prepare(load(Path(scenarios) / "forced-re185.yaml"), mode)
    for ratio in FORCED_RATIOS:
        name = f"{forced.scenario.name}-f{ratio:.2f}"
        loaded = with_overrides(forced, name=name,
                                **{"structure.motion.y.frequency_ratio": ratio})  # fmt: skip
        plan.forced[ratio] = plan.add(loaded)
    fixed = load(Path(scenarios) / "fixed-re150.yaml")
    for re in REYNOLDS:
        if re == fixed.scenario.flow.reynolds:
            plan.reynolds[re] = plan.grids["default"]
            continue
        end = REYNOLDS_END.get(re, fixed.scenario.time.end)
        loaded = with_overrides(fixed, name=f"fixed-re{re:03.0f}", **{
            "flow.reynolds": re, "time.end": end, "output.fields_every": 0.0,
            "description": f"fixed cylinder, Re {re:g}, default grid"})  # fmt: skip
        plan.reynolds[re] = plan.add(prepare(loaded, mode))
    for label, names in plan.sweep.items():
        default = next(n for n in names if n.endswith(f"ur{STUDY_UR:05.2f}"))
        parent = plan.points[default]
        study = {"default": default}
        for level, factor in GRID_FACTORS.items():
            if factor != 1.0:
                kid = with_overrides(parent, name=f"{default}-{level}",
                                     **scaled_grid(parent.scenario, factor))  # fmt: skip
                study[level] = plan.add(kid)
        for cfl in STUDY_CFLS:
            kid = with_overrides(parent, name=f"{default}-cfl{cfl:g}", **{"fluid.cfl": cfl})
            study[f"cfl{cfl:g}"] = plan.add(kid)
        for factor in STUDY_RADII:
            changes = radius_grid(parent.scenario.fluid.grid, factor)
            r = changes["fluid.grid.r_outer"]
            study[f"r{r:g}"] = plan.add(with_overrides(parent, name=f"{default}-r{r:g}",
                                                       **changes))  # fmt: skip
        plan.study[label] = study
    plan_actuation(plan, scenarios, mode)


def plan_actuation(plan, scenarios: Path, mode) -> None:
    """Section 16's runs: the rotation sweep and the other flow actuators' open-loop runs
    (none where the report's model has no wall to actuate: section 16 says so)."""
    rotating = load(Path(scenarios) / "rotating-re100.yaml")
    if "rotation" not in fluids.entry(mode.model or rotating.scenario.fluid.model).actuators:
        return
    rotating = prepare(rotating, mode)
    for alpha in ROTATION_RATES:
        loaded = with_overrides(rotating, name=f"rotating-re100-a{alpha:.2f}", **{
            "actuator.command.mean": alpha,
            "description": f"fixed cylinder rotating at alpha {alpha:g}, Re 100"})  # fmt: skip
        plan.rotation[alpha] = plan.add(loaded)
    for role, file in ACTUATION_RUNS.items():
        plan.actuation[role] = plan.add(prepare(load(Path(scenarios) / file), mode))
    for role in ACTUATION_CHECKS:
        base = plan.points[plan.actuation[role]]
        wide = radius_grid(base.scenario.fluid.grid, STUDY_RADII[-1])
        levels = {"fine": scaled_grid(base.scenario, GRID_FACTORS["fine"]),
                  f"cfl{ACTUATION_CHECK_CFL:g}": {"fluid.cfl": ACTUATION_CHECK_CFL},
                  f"r{wide['fluid.grid.r_outer']:g}": wide}
        plan.actuation_checks[role] = {
            level: plan.add(with_overrides(base, name=f"{base.scenario.name}-{level}", **keys))
            for level, keys in levels.items()}  # fmt: skip
