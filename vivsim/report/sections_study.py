"""Report sections 9-10: the controlled runs' time-step study, the randomised benchmark.

Every comparative sentence here is chosen by a condition on the numbers it cites, with the
threshold named in this module.
"""

from __future__ import annotations

import csv
import math

import numpy as np

from vivsim.control.variants import VARIANTS
from vivsim.report.context import Context
from vivsim.report.prose import lead
from vivsim.report.tables import Table, fmt

#: uncertain cases: controlled y_max at the two CFL targets must agree within this (issue 10)
CFL_AGREEMENT = 0.15
#: a nominal residual below this fraction of the free amplitude is round-off, not a residual
ROUND_OFF = 1e-9
#: the scheme's temporal order (force history linear over the step: second order)
EXPECTED_ORDER = 2.0
#: an observed order counts as the expected one within this
ORDER_TOLERANCE = 0.5


def seed_stats(ctx: Context, key: str, metric: str) -> tuple[float, float, int]:
    """Mean, sample standard deviation and count of `metric` over the network seeds."""
    values = [r.value(metric) for n in ctx.plan.seeds.get(key, []) if (r := ctx.run(n))]
    values = [v for v in values if math.isfinite(v)]
    if not values:
        return math.nan, math.nan, 0
    sd = float(np.std(values, ddof=1)) if len(values) > 1 else math.nan
    return float(np.mean(values)), sd, len(values)


def supported_decimals(a: float, b: float) -> int:
    """Decimals of a percentage that the difference |a - b| between two time steps leaves
    meaningful: the last quoted digit is at least that difference (at most 4)."""
    d = abs(a - b)
    if not math.isfinite(d):
        return 1
    if d == 0:
        return 4
    return int(min(4, max(0, math.floor(-math.log10(d)))))


def _classify(y5: float, y25: float, y_free: float) -> tuple[str, float]:
    """How a nominal residual behaves as dt halves: round-off, converging at the scheme's
    order, shrinking at another order, or not shrinking; with the observed order."""
    if max(y5, y25) < ROUND_OFF * y_free:
        return f"is below {ROUND_OFF:g} of the free amplitude at both time steps", math.nan
    order = math.log2(y5 / y25) if y5 > 0 and y25 > 0 else math.nan
    if not math.isfinite(order) or order <= 0.2:
        return "does not shrink with dt", order
    if abs(order - EXPECTED_ORDER) <= ORDER_TOLERANCE:
        return f"shrinks at the scheme's order {EXPECTED_ORDER:g}", order
    return f"shrinks with dt, at order {order:.2f} (not the scheme's {EXPECTED_ORDER:g})", order


def section9(ctx: Context) -> str:
    pairs = {k: (ctx.paper(k), ctx.run(ctx.plan.cfl.get(k))) for k in ctx.plan.paper}
    if any(a is None or b is None for a, b in pairs.values()):
        return ctx.missing(*[ctx.plan.cfl.get(k) for k, (a, b) in pairs.items() if b is None])
    cfl0 = next(iter(pairs.values()))[0].scenario.fluid.cfl
    cfl1 = next(iter(pairs.values()))[1].scenario.fluid.cfl
    t = Table("table9_timestep", f"Controlled y_max (D) at CFL {cfl0:g} and {cfl1:g}",
              {"case": "case", "dt0": f"dt at CFL {cfl0:g} (s)", "y0": f"y_max, CFL {cfl0:g}",
               "dt1": f"dt at CFL {cfl1:g} (s)", "y1": f"y_max, CFL {cfl1:g}",
               "difference": "relative difference", "order": "observed order",
               "verdict": "verdict", "suppression": "suppression (%), digits dt supports"})
    lines, worst, same_dt = [], 0.0, False
    for key, (a, b) in pairs.items():
        same_dt |= float(a.result.attrs["dt"]) == float(b.result.attrs["dt"])
        free = ctx.paper("free-uncertain" if key.endswith("uncertain") else "free")
        metric = "y_max" if key.startswith("free") else "y_max_controlled"
        y0, y1 = a.value(metric), b.value(metric)
        rel = abs(y0 - y1) / max(abs(y1), 1e-300)
        y_free = free.value("y_max")
        s0, s1 = (100 * (1 - y / y_free) for y in (y0, y1))
        order, verdict = math.nan, ""
        if key.startswith("free"):
            verdict = f"free amplitude; within {100 * rel:.2f} %"
        elif key.endswith("uncertain"):
            worst = max(worst, rel)
            ok = rel <= CFL_AGREEMENT
            verdict = (f"{'agree' if ok else 'differ'} within {100 * CFL_AGREEMENT:g} % "
                       f"({100 * rel:.2f} %)")  # fmt: skip
        else:
            verdict, order = _classify(y0, y1, y_free)
        digits = supported_decimals(s0, s1)
        shown = "-" if key.startswith("free") else f"{s1:.{digits}f}"
        t.add(case=key, dt0=float(a.result.attrs["dt"]), y0=y0, dt1=float(b.result.attrs["dt"]),
              y1=y1, difference=rel, order=order, verdict=verdict, suppression=shown)
        if not key.startswith("free") and not key.endswith("uncertain"):
            lines.append(f"{key}: the residual {verdict}")
    caption = ("Suppression is quoted to the decimals that the difference between the two time "
               "steps leaves meaningful.")
    if same_dt:  # e.g. the wake oscillator, whose dt follows the shedding period, not a CFL
        opening = lead("The time step did not change with the CFL target for this model, so "
                       "this section is no time-step study.")
        return "\n".join([opening, ctx.table(t, caption, _timestep_methods(cfl0, cfl1))])
    ok = worst <= CFL_AGREEMENT
    opening = lead(
        f"With uncertainty the controlled y_max changes by at most {100 * worst:.2f} % when dt "
        f"halves (CFL {cfl0:g} -> {cfl1:g}), {'within' if ok else 'outside'} the "
        f"{100 * CFL_AGREEMENT:g} % tolerance: "
        + ("the uncertain residuals are set by the controller, not by dt." if ok else
           "those residuals still depend on dt."),
        f"Without uncertainty: {'; '.join(lines)}." if lines else "")  # fmt: skip
    return "\n".join([opening, ctx.table(t, caption, _timestep_methods(cfl0, cfl1))])


def _timestep_methods(cfl0: float, cfl1: float) -> str:
    return (
        f"Every paper case is run again with the CFL target halved ({cfl0:g} -> {cfl1:g}, so "
        f"dt halves), forked from the free run at the controller's switch-on. With "
        f"uncertainty the two time steps agree when the controlled y_max differ by at most "
        f"{100 * CFL_AGREEMENT:g} %. Without uncertainty the residual is classified: below "
        f"{ROUND_OFF:g} of the free amplitude at both time steps is round-off (the nominal law "
        f"cancels the sensed lift exactly; what is left is the decaying switch-on transient, "
        f"not a time-step error); otherwise the observed order log2(y_max(dt) / y_max(dt/2)) "
        f"is the scheme's when within {ORDER_TOLERANCE:g} of {EXPECTED_ORDER:g}, and at most "
        f"0.2 means the residual does not shrink. The suppression's decimals are those at "
        f"which the two time steps' suppressions still agree (at most 4).")


def section10(ctx: Context) -> str:
    path = ctx.robustness
    if not path.is_file():
        return f"Not available: `{path}` is missing; run `make robustness`.\n"
    with open(path, newline="") as f:
        rows = [{k: _num(v) for k, v in r.items()} for r in csv.DictReader(f)]
    s = robustness_summary(rows)
    t = Table("table10_robustness", "Randomised draws: suppression (%) and RMS of y (D)",
              {"draw": "draw", "reynolds": "Re", "ur": "Ur", "amplitude": "A (m/s^2)",
               "omega": "w (rad/s)", "smc": "SMC %", "simple": "simple %",
               "composite": "composite %", "smc_rms": "SMC RMS", "composite_rms": "composite RMS"})
    for r in rows:
        t.add(draw=int(r["draw"]), reynolds=r["reynolds"], ur=r["ur"], amplitude=r["amplitude"],
              omega=r["omega"], smc=r["smc_suppression"], simple=r["nn-simple_suppression"],
              composite=r["nn-composite_suppression"], smc_rms=r["smc_rms"],
              composite_rms=r["nn-composite_rms"])  # fmt: skip
    caption = (f"From `make robustness` ({path.name}), copied here as it was measured, not rerun "
               f"by `vivsim report`.")
    methods = (
        f"{path.name}'s date, and so the solver version it ran, are those in ROBUSTNESS.md "
        f"beside it, with the definitions, the fixed cases and the wall time. Composite "
        f"learning 'beats' SMC on a draw when both its controlled y_max and its RMS of y are "
        f"smaller; the targets are beating SMC on at least {100 * BEAT_FRACTION:.0f} % of the "
        f"draws and suppressing at least {MIN_SUPPRESSION:g} % on every draw with a "
        f"disturbance amplitude <= {MAX_AMPLITUDE_FOR_MIN:g} m/s^2.")
    return "\n".join([lead(robustness_sentences(s)), ctx.table(t, caption, methods)])


#: issue 10's targets for the randomised benchmark
BEAT_FRACTION = 0.9
MIN_SUPPRESSION = 98.0
MAX_AMPLITUDE_FOR_MIN = 1.0


def robustness_summary(rows: list[dict]) -> dict:
    """Counts the targets are judged on: composite beating SMC in both y_max and RMS, and
    its suppression on the draws with a disturbance amplitude <= MAX_AMPLITUDE_FOR_MIN."""
    def beats(kind):
        return [r[f"{kind}_y_max"] < r["smc_y_max"] and r[f"{kind}_rms"] < r["smc_rms"]
                for r in rows]  # fmt: skip

    mild = [r["nn-composite_suppression"] for r in rows
            if r["amplitude"] <= MAX_AMPLITUDE_FOR_MIN]  # fmt: skip
    n = len(rows)
    return {
        "draws": n,
        "composite_beats_smc": int(sum(beats("nn-composite"))),
        "simple_beats_smc": int(sum(beats("nn-simple"))),
        "beat_fraction": sum(beats("nn-composite")) / n if n else math.nan,
        "mild_draws": len(mild),
        "mild_at_least_min": int(sum(v >= MIN_SUPPRESSION for v in mild)),
        "mild_worst": min(mild) if mild else math.nan,
    }


def robustness_sentences(s: dict) -> str:
    """The summary's sentences, each decided by its target."""
    met1 = s["beat_fraction"] >= BEAT_FRACTION
    met2 = s["mild_at_least_min"] == s["mild_draws"]
    return (
        f"Composite learning beats SMC in both controlled y_max and RMS on "
        f"{s['composite_beats_smc']} of {s['draws']} draws ({100 * s['beat_fraction']:.0f} %), "
        f"{'meeting' if met1 else 'short of'} the {100 * BEAT_FRACTION:.0f} % target; on the "
        f"{s['mild_draws']} draws with a disturbance amplitude <= {MAX_AMPLITUDE_FOR_MIN:g} "
        f"m/s^2 it suppresses >= {MIN_SUPPRESSION:g} % on {s['mild_at_least_min']} (worst "
        f"{fmt(s['mild_worst'])} %), {'meeting' if met2 else 'short of'} the target of all. "
        f"Simple learning beats SMC in both on {s['simple_beats_smc']} of {s['draws']}."
    )


def _num(v: str):
    try:
        return float(v)
    except ValueError:
        return v


__all__ = ["robustness_summary", "robustness_sentences", "section9", "section10", "seed_stats",
           "supported_decimals", "VARIANTS"]
