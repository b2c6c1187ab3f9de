"""Report sections 4-6: uncertainty estimation, suppression, NN against SMC."""

from __future__ import annotations

import math

import numpy as np

from vivsim.output.schema import CONTROLLER_STATES
from vivsim.post.metrics import CONTROLLED_WINDOW_DELAY as DELAY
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
from vivsim.report.prose import lead
from vivsim.report.tables import Table, fmt

NN = ("nn-simple", "nn-composite")
METHODS = {"free": "free vibration", "nn-simple": "simple learning",
           "nn-composite": "composite learning", "smc": "sliding-mode control"}  # fmt: skip
COST = ("sse", "mse", "rmse", "mae")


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
    runs = {k: ctx.paper(f"{k}-uncertain") for k in NN}
    if any(r is None for r in runs.values()):
        return ctx.missing(*(ctx.plan.paper[f"{k}-uncertain"] for k in NN))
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
    d_s, d_c = (drift[k]["drift_percent"] for k in NN)
    settled = [k for k, d in zip(("simple", "composite"), (d_s, d_c))
               if d <= SETTLED_DRIFT_PERCENT]  # fmt: skip
    how = {2: "both settle", 1: f"only {settled[0] if settled else ''} learning settles",
           0: "neither settles"}[len(settled)]
    opening = lead(
        f"From the uncertainty's switch-on to the end, the estimate's RMS error is {fmt(e_s)} % "
        f"of Delta's RMS for simple and {fmt(e_c)} % for composite learning: as a tracker of "
        f"Delta, {verdict}"
        + ("; the paper too finds composite learning the closer ('closely tracks')."
           if agrees else "; the paper finds composite learning the closer."),
        f"Over the last 20 % of the controlled window the weights' norm moves by {fmt(d_s)} % "
        f"(simple) and {fmt(d_c)} % (composite) of its final value: {how}.")  # fmt: skip
    table = ctx.table(t, (
        "The estimate's error from the uncertainty's switch-on to the end, and the weights' "
        "norm at the end with its drift over the last 20 % of the controlled window."), (
        "RMS Delta and RMS(Delta_hat - Delta) are over [uncertainty start, end]; 'relative' is "
        "their ratio. The drift is the largest distance |W_hat - W_hat(end)| over the last "
        "20 % of the controlled window, as a percentage of |W_hat(end)|; the weights 'settle' "
        "when it "
        f"is at most {SETTLED_DRIFT_PERCENT:g} %. One learning law is called the better "
        f"tracker only when the relative errors differ by more than {100 * DECISIVE:g} %."))
    path = figs.delta(runs, ctx.figure_path("fig4_delta"), ctx.mode.label)
    delta = ctx.figure(path, "Delta_hat against Delta", (
        f"The applied Delta = Delta1(y) + Delta2 u + Delta3(t) and the network's estimate for "
        f"both learning laws; RMS errors {fmt(err['nn-simple']['rms_error'])} (simple) and "
        f"{fmt(err['nn-composite']['rms_error'])} m/s^2 (composite)."))
    path = figs.weights(runs, ctx.figure_path("fig4_w_hat"), ctx.mode.label)
    weights = ctx.figure(path, "W_hat convergence", (
        "The network's output weights against time, from 2 s before the controller starts. "
        "A band rather than a point is expected while Delta3 keeps changing (the paper's "
        "remark)."))
    return "\n".join([opening, table, delta, weights])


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
    start = next((r.controller_start for r, _, _ in rows.values() if r and r.controller_start),
                 math.nan)  # fmt: skip
    caption = (
        f"Controlled y_max is the largest |y| from {start + DELAY:g} s ({DELAY:g} s after the "
        f"controller starts) to the end; suppression is against the matching free run (free, "
        f"or free with uncertainty). The ensemble columns give the spread over the network "
        f"seeds; section 9 the digits the time step supports.")
    methods = (variant_note(ctx) + " Suppression is 100 (1 - y_max,controlled / y_max,free). "
               "One learning law is called better only when the residual amplitudes differ by "
               f"more than {100 * DECISIVE:g} %.")
    table = ctx.table(t, caption, methods)
    return "\n".join([_suppression_opening(rows, paper), table,
                      _controlled_figure(ctx, paper)])


def _suppression_opening(rows: dict, paper: dict) -> str:
    """Section 5's opening: the suppression of each learning law and which is better."""
    ys, yc = rows["nn-simple"][1], rows["nn-composite"][1]
    ratio = ys / yc if yc > 0 else math.nan
    p_ratio = paper["nn-simple"]["y_max"] / paper["nn-composite"]["y_max"]
    return lead(
        f"Composite learning suppresses {fmt(rows['nn-composite'][2])} % "
        f"({fmt(rows['nn-composite-uncertain'][2])} % with uncertainty) against the paper's "
        f"{paper['nn-composite']['suppression']} % "
        f"({paper['nn-composite']['suppression_uncertain']} %), simple learning "
        f"{fmt(rows['nn-simple'][2])} % ({fmt(rows['nn-simple-uncertain'][2])} %) against "
        f"{paper['nn-simple']['suppression']} % "
        f"({paper['nn-simple']['suppression_uncertain']} %).",
        f"The residual amplitude of simple learning is {fmt(ratio)} times that of composite "
        f"learning (paper: {p_ratio:.1f}): "
        f"{compare(yc, ys, 'composite learning', 'simple learning')}.")


def _controlled_figure(ctx: Context, paper: dict) -> str:
    """Figure 5: y(t) and |y| under simple and composite learning."""
    panels = {}
    for title, suffix in (("without uncertainty", ""), ("with uncertainty", "-uncertain")):
        runs = {k: ctx.paper(k + suffix) for k in ("free", *NN)}
        if all(r is not None for r in runs.values()):
            panels[title] = runs
    if not panels:
        return ""
    levels = {"without uncertainty": {k: paper[k]["y_max"] for k in NN},
              "with uncertainty": {k: paper[k]["y_max_uncertain"] for k in NN}}
    path = figs.controlled(panels, levels, ctx.figure_path("fig5_controlled"), ctx.mode.label)
    settle = {k: ctx.paper(k).value("settling_time") if ctx.paper(k) else math.nan
              for k in NN}  # fmt: skip
    conv = ctx.ref["paper"].get("convergence_time", {})
    return ctx.figure(path, "Controlled cross-flow response", (
        f"y(t) and |y| (log scale) under simple and composite learning, the dash-dotted lines "
        f"the paper's controlled y_max. Without uncertainty |y| stays below 2 % of the free "
        f"amplitude from {fmt(settle['nn-composite'])} s after switch-on for composite and "
        f"{fmt(settle['nn-simple'])} s for simple learning (paper: about "
        f"{conv.get('nn-composite', 2):g} s and {conv.get('nn-simple', 10):g} s)."), (
        "The settling time is the run summary's (vivsim.post.metrics): from the controller's "
        "switch-on to the time after which |y| stays below 2 % of the free amplitude; the "
        "log-scale panels start at the switch-on."))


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
    pairs = {s: (ctx.paper("nn-composite" + s), ctx.paper("smc" + s)) for s in ("-uncertain", "")}
    if any(r is None for r in pairs["-uncertain"]):
        return ctx.missing(ctx.plan.paper["nn-composite-uncertain"],
                           ctx.plan.paper["smc-uncertain"])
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
    cost = (
        f"With uncertainty, composite learning lowers SSE by {fmt(red['sse'])} % "
        f"({fmt(red['sse_paper_dt'])} % on samples every 0.2 s), MSE by {fmt(red['mse'])} %, "
        f"RMSE by {fmt(red['rmse'])} % and MAE by {fmt(red['mae'])} % against SMC; the paper "
        f"has {paper['difference_percent']['sse']}, {paper['difference_percent']['mse']}, "
        f"{paper['difference_percent']['rmse']} and {paper['difference_percent']['mae']} %.")
    caption = (f"SSE is a sum, so it scales with the sample count: compare the 0.2 s column (the "
               f"paper's dt, about {paper_samples:.0f} samples by its SSE/MSE) with the paper's "
               f"SSE; MSE, RMSE and MAE do not depend on it.")
    methods = ("The costs are of y against y_d = 0 over [controller start, end] on vivsim's "
               "own samples; the 0.2 s columns resample y at t = start + 0.2 k (interpolated). "
               "The difference rows are 100 (SMC - NN) / SMC, as in the paper's table.")
    table = ctx.table(t, caption, methods)
    figure, verdict = _nn_vs_smc_figure(ctx, pairs)
    return "\n".join([lead(cost, verdict), table, figure])


def _nn_vs_smc_figure(ctx: Context, pairs: dict) -> tuple[str, str]:
    """Figure 6: NN composite learning against SMC; and the verdict the numbers decide."""
    panels = {("with uncertainty" if s else "without uncertainty"): dict(zip(("nn-composite",
              "smc"), p)) for s, p in pairs.items() if all(r is not None for r in p)}  # fmt: skip
    path = figs.nn_vs_smc(panels, ctx.figure_path("fig6_nn_vs_smc"), ctx.mode.label)
    nn, smc = pairs["-uncertain"]
    more = reduction_percent(nn.value("y_max_controlled"), smc.value("y_max_controlled"))
    claim = ctx.ref["paper"].get("smc_comparison", {}).get("more_suppression_percent", 80)
    verdict = compare(nn.value("y_max_controlled"), smc.value("y_max_controlled"),
                      "composite learning", "SMC")  # fmt: skip
    sentence = (
        f"With uncertainty the controlled y_max is {fmt(nn.value('y_max_controlled'))} under the "
        f"NN and {fmt(smc.value('y_max_controlled'))} under SMC, {fmt(more)} % smaller (paper: "
        f"'nearly {claim} % more suppression'): {verdict}.")
    figure = ctx.figure(path, "NN composite learning against SMC", (
        f"|y| under composite-learning NN control and under SMC (log scale), from 10 s before "
        f"the controller starts; with uncertainty the controlled y_max is "
        f"{fmt(nn.value('y_max_controlled'))} under the NN and "
        f"{fmt(smc.value('y_max_controlled'))} under SMC."), (
        f"One controller is called better only when the controlled y_max differ by more than "
        f"{100 * DECISIVE:g} %."))
    return figure, sentence
