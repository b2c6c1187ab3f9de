"""Report sections 4-7: uncertainty estimation, suppression, NN against SMC, controllability."""

from __future__ import annotations

import json
import math

import numpy as np

from vivsim.common.units import UNITS
from vivsim.output.schema import CONTROLLER_STATES
from vivsim.post.metrics import CONTROLLED_WINDOW_DELAY as DELAY
from vivsim.post.metrics import window
from vivsim.report import figures_control as figs
from vivsim.report.context import Context
from vivsim.report.metrics import (
    estimation_error,
    reduction_percent,
    resampled_cost,
    samples_in,
    suppression_percent,
    weight_drift,
)
from vivsim.report.tables import Table, fmt

NN = ("nn-simple", "nn-composite")
METHODS = {"free": "free vibration", "nn-simple": "simple learning",
           "nn-composite": "composite learning", "smc": "sliding-mode control"}  # fmt: skip
COST = ("sse", "mse", "rmse", "mae")


def controllability_det(b: float, actuator_fraction: float = 0.0) -> float:
    """det M = -(b (1 + actuator_fraction))^2, the closed form that
    vivsim.control.controllability derives with sympy (tests/test_control_units.py checks
    the two agree), so the report does not need sympy."""
    return -((b * (1.0 + actuator_fraction)) ** 2)
#: a comparison between two methods is worded as one being better only when their values
#: differ by more than this fraction (otherwise: 'about the same')
DECISIVE = 0.10
#: weights whose norm moves by less than this (percent, last 20 % of the window) 'settle'
SETTLED_DRIFT_PERCENT = 10.0


def compare(a: float, b: float, name_a: str, name_b: str, lower_is_better: bool = True) -> str:
    """'A is better', 'B is better' or 'about the same', by the DECISIVE threshold."""
    if not (math.isfinite(a) and math.isfinite(b)) or max(abs(a), abs(b)) == 0:
        return "cannot be compared"
    if abs(a - b) <= DECISIVE * max(abs(a), abs(b)):
        return f"{name_a} and {name_b} are about the same (within {100 * DECISIVE:g} %)"
    a_better = (a < b) == lower_is_better
    return f"{name_a if a_better else name_b} is better"


def section4(ctx: Context) -> str:
    out = []
    runs = {k: ctx.paper(f"{k}-uncertain") for k in NN}
    if any(r is None for r in runs.values()):
        return "\n".join(out + [ctx.missing(*(ctx.plan.paper[f"{k}-uncertain"] for k in NN))])
    t = Table("table4_estimation", "Estimation of Delta by the RBF network (with uncertainty)",
              {"method": "method", "run": "run", "rms_delta": "RMS Delta (m/s^2)",
               "rms_error": "RMS(Delta_hat - Delta) (m/s^2)", "relative_percent": "relative (%)",
               "w_norm_end": f"|W_hat| at end ({CONTROLLER_STATES['w_hat'][0]})",
               "w_drift_percent": "W_hat drift, last 20 % (%)"})  # fmt: skip
    err, drift = {}, {}
    for kind, run in runs.items():
        ts = run.result.timeseries
        err[kind] = estimation_error(ts, run.uncertainty_start)
        drift[kind] = weight_drift(ts["t"], run.result.w_hat, run.controller_start)
        t.add(method=METHODS[kind], run=run.name, rms_delta=err[kind]["rms_delta"],
              rms_error=err[kind]["rms_error"], relative_percent=err[kind]["relative_percent"],
              w_norm_end=drift[kind]["norm_end"], w_drift_percent=drift[kind]["drift_percent"])
    e_s, e_c = (err[k]["relative_percent"] for k in NN)
    verdict = compare(e_c, e_s, "composite learning", "simple learning")
    agrees = verdict.startswith("composite")
    caption = (
        f"From the uncertainty's switch-on to the end, the estimate's RMS error is "
        f"{fmt(e_s)} % of Delta's RMS for simple and {fmt(e_c)} % for composite learning: "
        f"as a tracker of Delta, {verdict}"
        + ("; the paper too finds composite learning the closer ('closely tracks')."
           if agrees else "; the paper finds composite learning the closer.")
    )  # fmt: skip
    out.append(ctx.table(t, caption))
    path = figs.delta(runs, ctx.figure_path("fig4_delta"), ctx.mode.label)
    out.append(ctx.figure(path, "Delta_hat against Delta", (
        f"The applied Delta = Delta1(y) + Delta2 u + Delta3(t) and the network's estimate for "
        f"both learning laws; RMS errors {fmt(err['nn-simple']['rms_error'])} (simple) and "
        f"{fmt(err['nn-composite']['rms_error'])} m/s^2 (composite).")))
    path = figs.weights(runs, ctx.figure_path("fig4_w_hat"), ctx.mode.label)
    d_s, d_c = (drift[k]["drift_percent"] for k in NN)
    settled = [k for k, d in zip(("simple", "composite"), (d_s, d_c))
               if d <= SETTLED_DRIFT_PERCENT]  # fmt: skip
    how = ({2: "both settle", 1: f"only {settled[0] if settled else ''} learning settles",
            0: "neither settles"}[len(settled)]
           + f" (a move of at most {SETTLED_DRIFT_PERCENT:g} % of the final norm counts)")
    out.append(ctx.figure(path, "W_hat convergence", (
        f"Over the last 20 % of the controlled window the weights' norm moves by {fmt(d_s)} % "
        f"(simple) and {fmt(d_c)} % (composite) of its final value: {how}. A band rather "
        f"than a point is expected while Delta3 keeps changing (the paper's remark).")))
    return "\n".join(out)


def _suppression_rows(ctx: Context):
    rows = {}
    for kind in ("free", "nn-simple", "nn-composite", "smc"):
        for unc in (False, True):
            key = kind + ("-uncertain" if unc else "")
            run = ctx.paper(key)
            free = ctx.paper("free-uncertain" if unc else "free")
            if run is None:
                rows[key] = (None, math.nan, math.nan)
                continue
            y = run.value("y_max") if kind == "free" else run.value("y_max_controlled")
            s = math.nan if kind == "free" or free is None else suppression_percent(
                y, free.value("y_max"))
            rows[key] = (run, y, s)
    return rows


def _seed_suppression(ctx: Context, key: str) -> tuple[float, float, int, str]:
    """Suppression over the network seeds of a paper case: mean, sd, count, 'mean +- sd'."""
    free = ctx.paper("free-uncertain" if key.endswith("uncertain") else "free")
    runs = [r for n in ctx.plan.seeds.get(key, []) if (r := ctx.run(n))]
    if free is None or len(runs) < 2:
        return math.nan, math.nan, len(runs), "-"
    v = [suppression_percent(r.value("y_max_controlled"), free.value("y_max")) for r in runs]
    mean, sd = float(np.mean(v)), float(np.std(v, ddof=1))
    return mean, sd, len(v), f"{mean:.3f} +- {sd:.3f}"


def variant_note(ctx: Context) -> str:
    """Which controller variant, seeds and time step the controlled tables use."""
    runs = [ctx.paper(k) for k in ctx.plan.paper if not k.startswith("free")]
    runs = [r for r in runs if r is not None]
    if not runs:
        return ""
    variants = sorted({r.scenario.controller.variant for r in runs})
    seeds = ctx.plan.seeds and max(len(v) for v in ctx.plan.seeds.values())
    dt = sorted({float(r.result.attrs["dt"]) for r in runs})
    return (
        f"Controller variant: {', '.join(variants)} (`controller.variant`; "
        f"vivsim.control.variants), the paper's gains; network seed 1 in the single-run "
        f"columns, seeds 1-{seeds} in the ensemble columns; dt = "
        f"{', '.join(f'{d:.6g}' for d in dt)} s (CFL {runs[0].scenario.fluid.cfl:g}); section "
        f"9 repeats every case at half the time step.\n"
    )


def section5(ctx: Context) -> str:
    out = [variant_note(ctx)]
    paper = ctx.ref["paper"]["suppression"]
    rows = _suppression_rows(ctx)
    t = Table("table5_suppression", "Comparison of suppression results (y_max in m, D = 1 m)",
              {"method": "method", "run": "run", "y_max": "y_max", "suppression": "% suppression",
               "paper_y_max": "paper y_max", "paper_suppression": "paper %",
               "run_uncertain": "run (uncertain)", "y_max_uncertain": "y_max, uncertain",
               "suppression_uncertain": "% suppression, uncertain",
               "paper_y_max_uncertain": "paper y_max, uncertain",
               "paper_suppression_uncertain": "paper %, uncertain",
               "seeds": "seeds", "seed_suppression": "% over seeds (mean +- sd)",
               "seed_suppression_uncertain": "% over seeds, uncertain (mean +- sd)"})  # fmt: skip
    for kind, method in METHODS.items():
        (r0, y0, s0), (r1, y1, s1) = rows[kind], rows[kind + "-uncertain"]
        p = paper.get(kind, {})
        ens = {u: _seed_suppression(ctx, kind + u) for u in ("", "-uncertain")}
        t.add(method=method, run=r0.name if r0 else "missing", y_max=y0, suppression=s0,
              paper_y_max=p.get("y_max"), paper_suppression=p.get("suppression"),
              run_uncertain=r1.name if r1 else "missing", y_max_uncertain=y1,
              suppression_uncertain=s1, paper_y_max_uncertain=p.get("y_max_uncertain"),
              paper_suppression_uncertain=p.get("suppression_uncertain"),
              seeds=ens[""][2] or None, seed_suppression=ens[""][3],
              seed_suppression_uncertain=ens["-uncertain"][3])  # fmt: skip
    ys, yc = rows["nn-simple"][1], rows["nn-composite"][1]
    ratio = ys / yc if yc > 0 else math.nan
    p_ratio = paper["nn-simple"]["y_max"] / paper["nn-composite"]["y_max"]
    start = next((r.controller_start for r, _, _ in rows.values() if r and r.controller_start),
                 math.nan)  # fmt: skip
    caption = (
        f"Controlled y_max is the largest |y| from {start + DELAY:g} s ({DELAY:g} s after the "
        f"controller "
        f"starts) to the end; suppression is against the matching free run (free, or free with "
        f"uncertainty). Composite learning suppresses {fmt(rows['nn-composite'][2])} % "
        f"({fmt(rows['nn-composite-uncertain'][2])} % with uncertainty) against the paper's "
        f"{paper['nn-composite']['suppression']} % "
        f"({paper['nn-composite']['suppression_uncertain']} %), simple learning "
        f"{fmt(rows['nn-simple'][2])} % ({fmt(rows['nn-simple-uncertain'][2])} %) against "
        f"{paper['nn-simple']['suppression']} % "
        f"({paper['nn-simple']['suppression_uncertain']} %). The residual amplitude of simple "
        f"learning is {fmt(ratio)} times that of composite learning (paper: {p_ratio:.1f}): "
        f"{compare(yc, ys, 'composite learning', 'simple learning')}. The ensemble columns "
        f"give the spread over the network seeds; section 9 the digits the time step supports."
    )
    out.append(ctx.table(t, caption))
    out.append(_controlled_figure(ctx, paper))
    return "\n".join(out)


def _controlled_figure(ctx: Context, paper: dict) -> str:
    """Figure 5: y(t) and |y| under simple and composite learning."""
    panels = {}
    for title, suffix in (("without uncertainty", ""), ("with uncertainty", "-uncertain")):
        runs = {k: ctx.paper(k + suffix) for k in ("free", *NN)}
        if all(r is not None for r in runs.values()):
            panels[title] = runs
    if panels:
        levels = {"without uncertainty": {k: paper[k]["y_max"] for k in NN},
                  "with uncertainty": {k: paper[k]["y_max_uncertain"] for k in NN}}
        path = figs.controlled(panels, levels, ctx.figure_path("fig5_controlled"),
                               ctx.mode.label)
        settle = {k: ctx.paper(k).value("settling_time") if ctx.paper(k) else math.nan
                  for k in NN}  # fmt: skip
        conv = ctx.ref["paper"].get("convergence_time", {})
        return ctx.figure(path, "Controlled cross-flow response", (
            f"y(t) and |y| (log scale) under simple and composite learning, the dash-dotted "
            f"lines the paper's controlled y_max; without uncertainty "
            f"|y| stays below 2 % of the free amplitude from {fmt(settle['nn-composite'])} s after "
            f"switch-on for composite and {fmt(settle['nn-simple'])} s for simple learning (paper:"
            f" about {conv.get('nn-composite', 2):g} s and {conv.get('nn-simple', 10):g} s)."))
    return ""


def _cost_rows(t: Table, pairs: dict) -> dict:
    """Table 6's rows of each regime (composite, SMC, their difference); the values by run."""
    values = {}
    for suffix, (nn, smc) in pairs.items():
        if nn is None or smc is None:
            continue
        tag = ", with uncertainty" if suffix else ", no uncertainty"
        for kind, run in (("nn-composite", nn), ("smc", smc)):
            ts = run.result.timeseries
            re = resampled_cost(ts, run.controller_start)
            values[kind + suffix] = {**{k: run.value(k) for k in COST}, "sse_paper_dt": re["sse"]}
            t.add(method=f"vivsim {METHODS[kind]}{tag}", run=run.name,
                  samples=samples_in(ts, run.controller_start), sse_paper_dt=re["sse"],
                  samples_paper_dt=re["samples"], **{k: run.value(k) for k in COST})
        a, b = values["nn-composite" + suffix], values["smc" + suffix]
        t.add(method=f"vivsim difference (%){tag}",
              **{k: reduction_percent(a[k], b[k]) for k in (*COST, "sse_paper_dt")})
    return values


def section6(ctx: Context) -> str:
    out = []
    pairs = {s: (ctx.paper("nn-composite" + s), ctx.paper("smc" + s)) for s in ("-uncertain", "")}
    if any(r is None for r in pairs["-uncertain"]):
        return "\n".join(out + [ctx.missing(ctx.plan.paper["nn-composite-uncertain"],
                                            ctx.plan.paper["smc-uncertain"])])
    paper = ctx.ref["paper"]["cost"]
    t = Table("table6_cost", "Comparison of simulation cost: y against y_d = 0 over "
              "[controller start, end]",
              {"method": "method", "run": "run", "samples": "samples", "sse": "SSE",
               "mse": "MSE", "rmse": "RMSE", "mae": "MAE", "samples_paper_dt": "samples at 0.2 s",
               "sse_paper_dt": "SSE at 0.2 s"})  # fmt: skip
    values = _cost_rows(t, pairs)
    for kind in ("nn-composite", "smc"):
        ens = [r for n in ctx.plan.seeds.get(kind + "-uncertain", []) if (r := ctx.run(n))]
        if len(ens) >= 2:
            stats = {k: np.array([r.value(k) for r in ens]) for k in COST}
            t.add(method=f"vivsim {METHODS[kind]}, with uncertainty, mean +- sd over "
                  f"{len(ens)} network seeds", samples=samples_in(ens[0].result.timeseries,
                  ens[0].controller_start),
                  **{k: f"{v.mean():.4g} +- {v.std(ddof=1):.2g}" for k, v in stats.items()})
    for kind, label in (("nn-composite", "paper NN-VIV suppression"),
                        ("smc", "paper sliding-mode control")):
        t.add(method=f"{label}, with uncertainty", **paper[kind])
    t.add(method="paper difference (%)", **paper["difference_percent"])
    a, b = values["nn-composite-uncertain"], values["smc-uncertain"]
    red = {k: reduction_percent(a[k], b[k]) for k in (*COST, "sse_paper_dt")}
    paper_samples = paper["nn-composite"]["sse"] / paper["nn-composite"]["mse"]
    caption = (
        f"With uncertainty, composite learning lowers SSE by {fmt(red['sse'])} % on vivsim's "
        f"samples and {fmt(red['sse_paper_dt'])} % on samples every 0.2 s, MSE by "
        f"{fmt(red['mse'])} %, RMSE by {fmt(red['rmse'])} % and MAE by {fmt(red['mae'])} % "
        f"against SMC; the paper has {paper['difference_percent']['sse']}, "
        f"{paper['difference_percent']['mse']}, {paper['difference_percent']['rmse']} and "
        f"{paper['difference_percent']['mae']} %. SSE is a sum, so it scales with the sample count:"
        f" compare the 0.2 s column (the paper's dt, about {paper_samples:.0f}"
        f" samples by its SSE/MSE) with the paper's SSE; MSE, RMSE and MAE do not depend on it."
    )
    out.append(ctx.table(t, caption))
    out.append(_nn_vs_smc_figure(ctx, pairs))
    return "\n".join(out)


def _nn_vs_smc_figure(ctx: Context, pairs: dict) -> str:
    """Figure 6: NN composite learning against SMC, with the verdict the numbers decide."""
    panels = {("with uncertainty" if s else "without uncertainty"): dict(zip(("nn-composite",
              "smc"), p)) for s, p in pairs.items() if all(r is not None for r in p)}  # fmt: skip
    path = figs.nn_vs_smc(panels, ctx.figure_path("fig6_nn_vs_smc"), ctx.mode.label)
    nn, smc = pairs["-uncertain"]
    more = reduction_percent(nn.value("y_max_controlled"), smc.value("y_max_controlled"))
    claim = ctx.ref["paper"].get("smc_comparison", {}).get("more_suppression_percent", 80)
    verdict = compare(nn.value("y_max_controlled"), smc.value("y_max_controlled"),
                      "composite learning", "SMC")  # fmt: skip
    return ctx.figure(path, "NN composite learning against SMC", (
        f"With uncertainty the controlled y_max is {fmt(nn.value('y_max_controlled'))} under the "
        f"NN and {fmt(smc.value('y_max_controlled'))} under SMC, {fmt(more)} % smaller (paper: "
        f"'nearly {claim} % more suppression'): {verdict}."))


def section7(ctx: Context) -> str:
    out = []
    runs = {n: ctx.paper(n) for n in ctx.plan.paper if not n.startswith("free")}
    runs = {ctx.plan.paper[k]: r for k, r in runs.items() if r is not None}
    if not runs:
        return "\n".join(out + [ctx.missing(*ctx.plan.paper.values())])
    t = Table("table7_controllability", "det M = -(b + Delta2)^2 along each controlled run",
              {"run": "run", "b": f"b = 1/m ({UNITS['b']})",
               "det_before": "det M before uncertainty",
               "theory_before": "-b^2", "det_after": "det M after uncertainty",
               "theory_after": "-(b + Delta2)^2", "min_abs_det": "min |det M|",
               "controllable": "controllable"})  # fmt: skip
    theory, worst = {}, 0.0
    for name, run in runs.items():
        ts = run.result.timeseries
        b = json.loads(run.result.attrs.get("derived", "{}")).get("b", math.nan)
        det = ts["controllability_det"]
        on = window(ts["t"], run.controller_start, ts["t"][-1])
        u0 = run.uncertainty_start
        before = on & (ts["t"] < u0 - 1e-9) if u0 is not None else on
        after = on & (ts["t"] >= u0 - 1e-9) if u0 is not None else np.zeros_like(on)
        frac = run.scenario.uncertainty.actuator_fraction if u0 is not None else 0.0
        th0, th1 = controllability_det(b, 0.0), controllability_det(b, frac)
        theory[f"-b^2 = {th0:.3f}"] = th0
        if u0 is not None:
            theory[f"-(b + Delta2)^2 = {th1:.3f}"] = th1
        d0 = float(np.mean(det[before])) if np.any(before) else math.nan
        d1 = float(np.mean(det[after])) if np.any(after) else math.nan
        worst = max(worst, abs(d0 - th0), abs(d1 - th1) if np.any(after) else 0.0)
        min_abs = float(np.min(np.abs(det[on]))) if np.any(on) else math.nan
        t.add(run=name, b=b, det_before=d0, theory_before=th0, det_after=d1,
              theory_after=th1 if u0 is not None else math.nan, min_abs_det=min_abs,
              controllable=bool(min_abs > 0))  # fmt: skip
    caption = (
        f"det M recorded along each run matches the analytic -(b + Delta2)^2 to "
        f"{fmt(worst)} {UNITS['b_squared']} and never reaches zero, so the y axis stays "
        f"controllable; the "
        f"paper's 20 % actuator loss (Delta2 = -0.2 b) shrinks |det M| by 36 %, and only "
        f"Delta2 = -b (no actuator) would make M singular. det M steps from -b^2 to "
        f"-(b + Delta2)^2 when the uncertainty switches on and is constant otherwise: the "
        f"Lie-bracket condition depends on neither the state nor the lift."
    )
    out.append(ctx.table(t, caption))
    return "\n".join(out)
