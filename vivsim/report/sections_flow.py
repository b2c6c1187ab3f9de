"""Report sections 1-3: the fixed cylinder, the validation sweep, free vibration."""

from __future__ import annotations

import math

import numpy as np

from vivsim.batch.sweep import sweep_table
from vivsim.report import figures
from vivsim.report.context import Context, solves_flow
from vivsim.report.metrics import (
    FLAGS,
    FORMAL_ORDER,
    LIFT_SATURATION_LEVEL,
    P_MAX_FACTOR,
    P_MIN,
    ROUND_OFF,
    SKIP_FRACTION,
    grid_spacing,
    observed_order,
    percent_difference,
    saturated_fixed_metrics,
)
from vivsim.report.prose import and_join, lead
from vivsim.report.tables import Table, fmt, pct

FIXED_KEYS = {"cd_mean": "mean C_D", "cl_amplitude": "C_L amplitude", "strouhal": "St"}


def _inputs_note(run) -> str:
    if not solves_flow(run):
        return (" These runs use the wake-oscillator model, whose C_D0, C_L0 and St are inputs"
                " (Facchinetti et al. 2004), so this table checks the set-up, not a prediction.")
    return ""


def _versus(value: float, lo: float, hi: float, source: str) -> str:
    if not math.isfinite(value):
        return f"vivsim gives no value to compare with {source}"
    if lo <= value <= hi:
        return f"{fmt(value)} lies inside {source}'s {lo:g}-{hi:g}"
    off = pct(percent_difference(value, 0.5 * (lo + hi)))
    return f"{fmt(value)} is {off} from the middle of {source}'s {lo:g}-{hi:g}"


def _closer(run, lit: dict, paper: dict) -> str:
    """Which of the literature and the paper each of vivsim's values is nearer to (a clause,
    '' when nothing compares)."""
    near = {"literature": [], "paper": []}
    for key, ref in paper.items():
        v = run.value(key)
        if math.isfinite(v):
            to_lit = abs(v - 0.5 * sum(lit[key]))
            near["literature" if to_lit <= abs(v - ref) else "paper"].append(FIXED_KEYS[key])
    parts = [f"{' and '.join(v)} {'is' if len(v) == 1 else 'are'} nearer the {k}"
             for k, v in near.items() if v]  # fmt: skip
    return f"vivsim's {'; its '.join(parts)}" if parts else ""


def section1(ctx: Context) -> str:
    fixed = ctx.run(ctx.plan.grids["default"])
    if fixed is None:
        return ctx.missing(ctx.plan.grids["default"])
    table, claims = _fixed_table(ctx, fixed)
    convergence, claim = _convergence(ctx)
    return "\n".join([lead(*claims, claim), table, convergence])


def _fixed_table(ctx: Context, fixed) -> tuple[str, list[str]]:
    """Table 1 and the opening's sentences on it."""
    lit, paper = ctx.ref["fixed"]["re150"], ctx.ref["paper"]["fixed_re150"]
    foam = ctx.ref["openfoam"]["re150"]
    t = Table("table1_fixed", "Fixed cylinder at Re = 150 against the paper and the literature",
              {"quantity": "quantity", "run": "run", "vivsim": "vivsim",
               "paper": "Ilbeigi et al. (2025)", "literature_low": "Qu et al. (2013) low",
               "literature_high": "Qu et al. (2013) high", "openfoam": "OpenFOAM (reference case)",
               "vs_literature_percent": "vivsim vs literature mid (%)"})  # fmt: skip
    paper_values = {"cd_mean": paper["cd_mean"], "cl_amplitude": paper["cl_max"]}
    for key, name in FIXED_KEYS.items():
        lo, hi = lit[key]
        off = percent_difference(fixed.value(key), 0.5 * (lo + hi))
        t.add(quantity=name, run=fixed.name, vivsim=fixed.value(key),
              paper=paper_values.get(key, math.nan), literature_low=lo, literature_high=hi,
              openfoam=foam[key], vs_literature_percent=off)  # fmt: skip
    st_lit = 0.5 * sum(lit["strouhal"])
    steps = 1.0 / (st_lit * ctx.ref["paper"]["time_step"])
    closer = _closer(fixed, lit, paper_values)
    claims = [
        f"Mean C_D {_versus(fixed.value('cd_mean'), *lit['cd_mean'], 'Qu et al.')}, the C_L "
        f"amplitude {_versus(fixed.value('cl_amplitude'), *lit['cl_amplitude'], 'Qu et al.')} "
        f"and St {_versus(fixed.value('strouhal'), *lit['strouhal'], 'Qu et al.')}.",
        f"The paper's C_D = {paper['cd_mean']} and maximum C_L = {paper['cl_max']} are "
        f"{pct(percent_difference(paper['cd_mean'], 0.5 * sum(lit['cd_mean'])))} and "
        f"{pct(percent_difference(paper['cl_max'], 0.5 * sum(lit['cl_amplitude'])))} from the "
        f"literature's middle{f'; {closer}' if closer else ''}.",
    ]
    caption = ("vivsim's values beside the paper's, Qu et al.'s (2013) range and an OpenFOAM "
               "reference case; the last column is vivsim against the middle of that range."
               + _inputs_note(fixed))
    methods = (
        "Mean C_D, the C_L amplitude and St are over the run summary's window (from 20 % of "
        "the run; vivsim.post.metrics). A value 'lies inside' when it is within Qu et al.'s "
        "range, else its difference from the range's middle is given; of the two values the "
        "paper gives, each of vivsim's is called nearer the literature or the paper by its "
        "distance to the range's middle and to the paper's value. The paper's offsets from "
        "the literature are consistent with its first-order implicit time step of "
        f"{ctx.ref['paper']['time_step']} s (about {steps:.0f} steps per shedding period) "
        "damping the shedding.")  # fmt: skip
    return ctx.table(t, caption, methods), claims


def _convergence_claim(studies: dict) -> str:
    """The opening's sentence on the grid study: orders where reported, flags otherwise."""
    monotone = [f"{FIXED_KEYS[k]} converges monotonically (observed order {c.order:.2f})"
                for k, c in studies.items() if not c.flagged]  # fmt: skip
    by_kind: dict[str, list[str]] = {}
    for k, c in studies.items():
        if c.flagged:
            by_kind.setdefault(c.kind, []).append(FIXED_KEYS[k])
    flagged = [f"{and_join(q)} ({kind})" for kind, q in by_kind.items()]
    parts = monotone + ([f"no order is given for {'; '.join(flagged)}"] if flagged else [])
    return f"On three grids, {'; '.join(parts)}." if parts else ""


def _convergence_methods(fine, default, coarse) -> str:
    """The grid study's procedure and the rule that flags a quantity (Methods)."""
    r21, r32 = default["h"] / fine["h"], coarse["h"] / default["h"]
    starts = ", ".join(f"{lv['window'][0]:.1f}" for lv in (coarse, default, fine))
    flags = "; ".join(f"{k}: {v}" for k, v in FLAGS.items() if k != "n/a")
    return (
        f"The grids scale n_theta and n_r of the scenario's grid by 2/3, 1 and 3/2 (r_outer "
        f"kept; refinement ratios r21 = {r21:.3f}, r32 = {r32:.3f}, from the cell counts). "
        f"Each value is taken over its run's window after the lift amplitude has saturated "
        f"({100 * LIFT_SATURATION_LEVEL:g} % of its final envelope, not before "
        f"{100 * SKIP_FRACTION:g} % of the run): from t = {starts} s (coarse, default, fine) to "
        f"the end, so the default column can differ in the last digits from the table above "
        f"(the run summary's window, from 20 % of the run); the window uncertainty is the "
        f"largest over the three runs of |value(window) - value(second half of the window)|. "
        f"No order, Richardson value or GCI is given for a flagged quantity: an order is "
        f"reported only for differences above round-off ({ROUND_OFF:g} of the value) and "
        f"the window uncertainty, monotone, with {P_MIN:g} <= p <= "
        f"{P_MAX_FACTOR * FORMAL_ORDER:g} (the scheme is nominally second order; flags: "
        f"{flags}).")  # fmt: skip


def _convergence(ctx: Context) -> tuple[str, str]:
    """Table 2 and Figure 1 (the grid study), and the opening's sentence on them."""
    names = ctx.plan.grids
    runs = {level: ctx.run(name) for level, name in names.items()}
    if any(r is None for r in runs.values()):
        return ctx.missing(*names.values()), ""
    levels, noise = [], {k: 0.0 for k in FIXED_KEYS}
    for level, run in runs.items():
        g = run.scenario.fluid.grid
        sat = saturated_fixed_metrics(run.result.timeseries)
        for k in FIXED_KEYS:  # the largest window uncertainty of the three grids
            noise[k] = max(noise[k], sat["uncertainty"][k])
        levels.append({"level": level, "n_theta": g.n_theta, "n_r": g.n_r,
                       "h": grid_spacing(g.n_theta, g.n_r), "window": sat["window"],
                       **{k: sat["values"][k] for k in FIXED_KEYS}})  # fmt: skip
    fine, default, coarse = (next(lv for lv in levels if lv["level"] == n)
                             for n in ("fine", "default", "coarse"))  # fmt: skip
    heads = {lv["level"]: f"{lv['level']} {lv['n_theta']} x {lv['n_r']}" for lv in levels}
    t = Table("table1_convergence", "Grid convergence of the fixed cylinder (three grids)",
              {"quantity": "quantity", "coarse": heads["coarse"], "default": heads["default"],
               "fine": heads["fine"], "uncertainty_percent": "window uncertainty (%)",
               "convergence": "convergence", "order": "observed order p",
               "richardson": "Richardson value", "gci_fine_percent": "GCI fine (%)"})  # fmt: skip
    studies = {}
    for key, name in FIXED_KEYS.items():
        c = observed_order(fine[key], default[key], coarse[key], fine["h"], default["h"],
                           coarse["h"], uncertainty=noise[key])  # fmt: skip
        studies[key] = c
        rel = 100 * noise[key] / abs(fine[key]) if fine[key] else math.nan
        t.add(quantity=name, coarse=coarse[key], default=default[key], fine=fine[key],
              uncertainty_percent=rel, convergence=c.kind, order=c.order,
              richardson=c.extrapolated, gci_fine_percent=c.gci_fine_percent)  # fmt: skip
    caption = (
        "Each grid's values over its saturated window; an observed order p, Richardson value "
        "and GCI only where the differences are resolved and monotone, else the flag in "
        "'convergence'."
        + (" The runs use the wake-oscillator model, which has no grid: the three values are "
           "the same by construction." if not solves_flow(runs["default"]) else ""))
    md = ctx.table(t, caption, _convergence_methods(fine, default, coarse))
    return md + "\n" + _convergence_figure(ctx, levels, studies, fine), _convergence_claim(studies)


def _convergence_figure(ctx: Context, levels: list, studies: dict, fine: dict) -> str:
    path = figures.convergence(levels, studies, {k: ctx.ref["fixed"]["re150"][k]
                               for k in FIXED_KEYS}, ctx.figure_path("fig1_convergence"),
                               ctx.mode.label)  # fmt: skip
    best = {k: studies[k].extrapolated if math.isfinite(studies[k].extrapolated) else fine[k]
            for k in FIXED_KEYS}  # fmt: skip
    cap = (f"Mean C_D, C_L amplitude and St against the cell size, the band Qu et al.'s range; "
           f"a star (Richardson value) and a dashed line (fitted f + C h^p) only where an order "
           f"is reported. The best estimates (Richardson, else the fine grid) are C_D "
           f"{fmt(best['cd_mean'])}, C_L {fmt(best['cl_amplitude'])}, St "
           f"{fmt(best['strouhal'])}.")  # fmt: skip
    return ctx.figure(path, "Grid convergence, fixed cylinder", cap,
                      "Each grid's values are over its saturated window (the table above); "
                      "flagged quantities get neither the star nor the fitted line.")


def _indicative(*rows) -> str:
    """The summaries' window warnings (vivsim.post.metrics), labelled by DOF ('' if none)."""
    labels = ("2-DOF", "1-DOF")
    return "; ".join(f"{lab}: {r['warnings']}" for lab, r in zip(labels, rows) if r.get("warnings"))


def _metric_warnings(point) -> str:
    """A point's window warnings alone: not the scenario's physics warnings, which are the
    same at every point (a file of an older vivsim has only `warnings`, which are them)."""
    s = point.summary
    return s.get("metric_warnings", s.get("warnings", ""))


def section2(ctx: Context) -> str:
    urs = list(ctx.mode.urs)
    points = {label: [ctx.runs[n].point for n in names]
              for label, names in ctx.plan.sweep.items()}  # fmt: skip
    rows = {label: [{**row, "warnings": _metric_warnings(p)}
                    for row, p in zip(sweep_table(urs, ps), ps)]
            for label, ps in points.items()}  # fmt: skip
    table, claims = _sweep_table(ctx, rows)
    amp = np.array([r["y_max_over_D"] for r in rows["2dof"]], dtype=float)
    peak = urs[int(np.nanargmax(amp))] if np.any(np.isfinite(amp)) else math.nan
    path = figures.sweep(rows, ctx.ref, ctx.figure_path("fig2_sweep"), ctx.mode.label)
    fig_caption = (f"vivsim's 2-DOF and 1-DOF sweeps with the 1-DOF literature's ranges (bars) "
                   f"and the paper's and Verma et al.'s Ur = 5 points; the 2-DOF peak is "
                   f"{fmt(np.nanmax(amp))} at Ur = {peak:g}, the paper's Ur = 5 value "
                   f"{ctx.ref['paper']['ur5']['y_max']}. The two Ur = 5 reference points are "
                   f"drawn slightly apart in Ur so that neither hides the other.")
    figure = ctx.figure(path, "Amplitude response, Re 150, m* = 2.56", fig_caption)
    return "\n".join([lead(*claims, _openfoam_one_dof(ctx, rows["1dof"])), table, figure,
                      _ur5(ctx)])


def _sweep_table(ctx: Context, rows: dict) -> tuple[str, list[str]]:
    """Table 3 (the sweep) and the opening's sentences on it."""
    urs = list(ctx.mode.urs)
    lit = ctx.ref["sweep"]["one_dof_m2"]
    t = Table("table2_sweep", "Amplitude response y_max/D against Ur (Re 150, m* = 2.56)",
              {"ur": "Ur", "y_max_2dof": "y_max/D 2-DOF", "x_amplitude_2dof": "x'/D 2-DOF",
               "f_ratio_2dof": "f_y/f_n 2-DOF", "y_max_1dof": "y_max/D 1-DOF",
               "f_ratio_1dof": "f_y/f_n 1-DOF", "literature_low": "literature 1-DOF low",
               "literature_high": "literature 1-DOF high", "status": "status",
               "note": "note"})  # fmt: skip
    inside, devs = 0, []
    for two, one in zip(rows["2dof"], rows["1dof"]):
        ur = two["ur"]
        k = next((i for i, u in enumerate(lit["ur"]) if abs(u - ur) < 1e-9), None)
        lo = lit["y_max_low"][k] if k is not None else math.nan
        hi = lit["y_max_high"][k] if k is not None else math.nan
        if k is not None and math.isfinite(one["y_max_over_D"]):
            inside += lo <= one["y_max_over_D"] <= hi
            devs.append(percent_difference(one["y_max_over_D"], 0.5 * (lo + hi)))
        t.add(ur=ur, y_max_2dof=two["y_max_over_D"], x_amplitude_2dof=two["x_amplitude_over_D"],
              f_ratio_2dof=two["f_y_over_f_n"], y_max_1dof=one["y_max_over_D"],
              f_ratio_1dof=one["f_y_over_f_n"], literature_low=lo, literature_high=hi,
              status=f"{two['status']}/{one['status']}",
              note=_indicative(two, one))  # fmt: skip
    amp = np.array([r["y_max_over_D"] for r in rows["2dof"]], dtype=float)
    lock = [u for u, a in zip(urs, amp) if math.isfinite(a) and a >= 0.5 * np.nanmax(amp)]
    peak = urs[int(np.nanargmax(amp))] if np.any(np.isfinite(amp)) else math.nan
    lock_text = f"{min(lock):g} <= Ur <= {max(lock):g}" if lock else "n/a"
    claims = [
        f"The 2-DOF response peaks at Ur = {peak:g} with y_max/D = {fmt(np.nanmax(amp))}, and "
        f"its large-amplitude (lock-in) branch spans {lock_text} against the paper's "
        f"5 < Ur < 7.",
        f"At the {len(devs)} Ur where the 1-DOF literature has points, {inside} of vivsim's "
        f"1-DOF amplitudes lie inside its range, with a mean deviation of "
        f"{pct(float(np.mean(np.abs(devs))) if devs else math.nan)} from its middle.",
    ]
    caption = ("y_max/D, x'/D and f_y/f_n of the 2-DOF and 1-DOF sweeps, with the 1-DOF "
               "literature's range where it has points (its m/(rho D^2) = 2 is m* = 2.55, the "
               "same cylinder).")
    methods = (
        "Each value is over its run's saturated window (vivsim.post.metrics); 'note' names a "
        "window too short for more than an indicative value. The large-amplitude (lock-in) "
        "branch is the range of Ur where the 2-DOF y_max is at least half its peak. The "
        "1-DOF literature's range at each Ur spans Ahn & Kallinderis (2006) and Borazjani et "
        "al. (2008); the mean deviation is the mean of |vivsim - middle| / middle over the Ur "
        "where it has points. The OpenFOAM cross-check is the 1-DOF case of "
        "results/validation/ONE_DOF.md (an independent code on an independent mesh); the two "
        f"codes 'agree' when within {100 * CODES_AGREE:g} % of each other.")
    return ctx.table(t, caption, methods), claims


#: two codes 'agree' on an amplitude within this fraction (the 1-DOF OpenFOAM cross-check)
CODES_AGREE = 0.05


def _openfoam_one_dof(ctx: Context, rows: list[dict]) -> str:
    """The OpenFOAM cross-check of the 1-DOF Ur 5 case (results/validation/ONE_DOF.md): one
    sentence, its conclusion decided by the numbers it cites."""
    of = ctx.ref["openfoam"].get("one_dof_re150")
    one = next((r for r in rows if abs(r["ur"] - of["ur"]) < 1e-9), None) if of else None
    if one is None or not math.isfinite(one["y_max_over_D"]):
        return ""
    vivsim, lit = one["y_max_over_D"], ctx.ref["sweep"]["one_dof_m2"]
    text = (f"OpenFOAM on the same 1-DOF cylinder at Ur {of['ur']:g} gives y_max/D "
            f"{of['y_max']:g}, and vivsim's value is "
            f"{pct(percent_difference(vivsim, of['y_max']))} from it")
    if of["ur"] not in lit["ur"]:
        return text + "."
    k = lit["ur"].index(of["ur"])
    low, high = lit["y_max_low"][k], lit["y_max_high"][k]
    agree = abs(percent_difference(vivsim, of["y_max"])) <= 100 * CODES_AGREE
    both_above = vivsim > high and of["y_max"] > high
    if agree and both_above:  # the conclusion, decided by the numbers it cites
        text += (f"; both lie above the literature's {low:g}-{high:g} and agree within "
                 f"{100 * CODES_AGREE:g} %, so the gap to the literature is not vivsim's alone")
    return text + "."


def _ur5(ctx: Context) -> str:
    two = next((ctx.runs[n] for n in ctx.plan.sweep["2dof"] if n.endswith("ur05.00")), None)
    one = next((ctx.runs[n] for n in ctx.plan.sweep["1dof"] if n.endswith("ur05.00")), None)
    paper, verma = ctx.ref["paper"]["ur5"], ctx.ref["verma2022"]["ur5"]
    t = Table("table2_ur5", "Amplitude and frequency response for Ur = 5",
              {"source": "source", "run": "run", "x_amplitude": "x'/D", "y_max": "y_max/D",
               "f_ratio": "f_y/f_ny"})  # fmt: skip
    keys = {"x_amplitude": "x_amplitude", "y_max": "y_max", "f_ratio": "f_y/f_n"}
    sources = [("vivsim 2-DOF, m* = 2.56", two), ("vivsim 1-DOF, m* = 2.56", one),
               ("vivsim paper cylinder, m* = 2.0", ctx.runs.get(ctx.plan.paper["free"]))]
    for label, run in sources:
        ok = run is not None and run.ok
        t.add(source=label, run=run.name if run else "",
              **{c: run.value(k) if ok else math.nan for c, k in keys.items()})  # fmt: skip
    t.add(source="Ilbeigi et al. (2025)", run="", **{c: paper[c] for c in keys})
    t.add(source="Verma et al. (2022)", run="", **{c: verma[c] for c in keys})
    ours = two if two is not None and two.ok else None
    diff = {c: percent_difference(ours.value(k), verma[c]) if ours else math.nan
            for c, k in keys.items()}  # fmt: skip
    t.add(source="vivsim 2-DOF vs Verma (%)", run="", **diff)
    t.add(source="paper vs Verma (%)", run="",
          **{c: percent_difference(paper[c], verma[c]) for c in keys})  # fmt: skip
    caption = (
        f"At Ur = 5, vivsim's 2-DOF y_max/D differs from Verma et al.'s by "
        f"{pct(diff['y_max'])} (the paper: "
        f"{pct(percent_difference(paper['y_max'], verma['y_max']))}), x'/D by "
        f"{pct(diff['x_amplitude'])} (paper: "
        f"{pct(percent_difference(paper['x_amplitude'], verma['x_amplitude']))}) and f_y/f_ny by "
        f"{pct(diff['f_ratio'])}."
    )
    methods = ("The vivsim rows are the Ur = 5 runs of the sweep (m* = 2.56) and the paper's "
               "own free cylinder (m* = 2.0, paper-free); the last two rows are differences "
               "from Verma et al. (2022). x'/D is the smallest and most grid- and "
               "window-sensitive of the three (half the peak-to-peak of a motion at twice the "
               "shedding frequency), so the largest relative differences are expected there.")
    return ctx.table(t, caption, methods)
