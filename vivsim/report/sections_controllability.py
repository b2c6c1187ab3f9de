"""Report section 7: det M of the Lie-bracket controllability matrix along the controlled
runs, against its closed form."""

from __future__ import annotations

import json
import math

import numpy as np

from vivsim.common.units import UNITS
from vivsim.post.metrics import window
from vivsim.report.context import Context
from vivsim.report.prose import lead
from vivsim.report.tables import Table, fmt


def controllability_det(b: float, actuator_fraction: float = 0.0) -> float:
    """det M = -(b (1 + actuator_fraction))^2, the closed form that
    vivsim.control.controllability derives with sympy (tests/test_control_units.py checks
    the two agree), so the report does not need sympy."""
    return -((b * (1.0 + actuator_fraction)) ** 2)


def section7(ctx: Context) -> str:
    runs = {n: ctx.paper(n) for n in ctx.plan.paper if not n.startswith("free")}
    runs = {ctx.plan.paper[k]: r for k, r in runs.items() if r is not None}
    if not runs:
        return ctx.missing(*ctx.plan.paper.values())
    t = Table("table7_controllability", "det M = -(b + Delta2)^2 along each controlled run",
              {"run": "run", "b": f"b = 1/m ({UNITS['b']})",
               "det_before": "det M before uncertainty",
               "theory_before": "-b^2", "det_after": "det M after uncertainty",
               "theory_after": "-(b + Delta2)^2", "min_abs_det": "min |det M|",
               "controllable": "controllable"})  # fmt: skip
    worst, singular, fractions = 0.0, [], set()
    for name, run in runs.items():
        ts = run.result.timeseries
        b = json.loads(run.result.attrs.get("derived", "{}")).get("b", math.nan)
        det = ts["controllability_det"]
        on = window(ts["t"], run.controller_start, ts["t"][-1])
        u0 = run.uncertainty_start
        before = on & (ts["t"] < u0 - 1e-9) if u0 is not None else on
        after = on & (ts["t"] >= u0 - 1e-9) if u0 is not None else np.zeros_like(on)
        frac = run.scenario.uncertainty.actuator_fraction if u0 is not None else 0.0
        if u0 is not None:
            fractions.add(frac)
        th0, th1 = controllability_det(b, 0.0), controllability_det(b, frac)
        d0 = float(np.mean(det[before])) if np.any(before) else math.nan
        d1 = float(np.mean(det[after])) if np.any(after) else math.nan
        worst = max(worst, abs(d0 - th0), abs(d1 - th1) if np.any(after) else 0.0)
        min_abs = float(np.min(np.abs(det[on]))) if np.any(on) else math.nan
        if not min_abs > 0:
            singular.append(name)
        t.add(run=name, b=b, det_before=d0, theory_before=th0, det_after=d1,
              theory_after=th1 if u0 is not None else math.nan, min_abs_det=min_abs,
              controllable=bool(min_abs > 0))  # fmt: skip
    table = ctx.table(t, (
        "det M averaged over the controlled window before and after the uncertainty's "
        "switch-on, against -b^2 and -(b + Delta2)^2, and its smallest magnitude."), (
        "det M is the determinant of M = [g, [f, g]], the Lie-bracket controllability matrix "
        "of the y axis (vivsim.control.controllability), recorded at every step; b = 1/m; a "
        "run is called controllable when its smallest |det M| "
        "over the controlled window is above zero. det M steps from -b^2 to -(b + Delta2)^2 "
        "when the uncertainty switches on and is constant otherwise: the condition depends on "
        "neither the state nor the lift, and only Delta2 = -b (no actuator) would make M "
        "singular."))
    return "\n".join([_controllability_opening(len(runs), worst, singular, fractions), table])


def _controllability_opening(n: int, worst: float, singular: list, fractions: set) -> str:
    """Section 7's opening: the largest gap to the analytic det M, whether it ever vanishes,
    and what the actuator loss does to it."""
    reach = ("never reaches zero in any of them, so the y axis stays controllable"
             if not singular else f"reaches zero in {len(singular)} ({', '.join(singular)}), "
             "where the y axis is not controllable")  # fmt: skip
    loss = [f"an actuator loss Delta2 = {f:g} b shrinks |det M| by "
            f"{100 * (1 - (1 + f) ** 2):.0f} %" for f in sorted(fractions) if f]  # fmt: skip
    return lead(
        f"Along the {n} controlled runs det M differs from the analytic -(b + Delta2)^2 by at "
        f"most {fmt(worst)} {UNITS['b_squared']} and {reach}.",
        f"With uncertainty, {'; '.join(loss)}." if loss else "")
