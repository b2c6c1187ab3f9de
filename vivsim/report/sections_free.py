"""Report section 3: free vibration without and with uncertainty, fixed against free flow."""

from __future__ import annotations

import json
import math

import numpy as np

from vivsim.post.metrics import MIN_PERIODS, free_vibration_metrics
from vivsim.report import figures
from vivsim.report.context import Context
from vivsim.report.metrics import frequency_ratio_xy, percent_difference
from vivsim.report.prose import lead
from vivsim.report.sections_control import DECISIVE
from vivsim.report.tables import Table, fmt, pct

#: the uncertain free run's 'after' window starts this long after the uncertainty
SETTLE = 20.0


def window_metrics(run, start: float, end: float) -> dict:
    """Free-vibration metrics of `run` over [start, end] (vivsim.post.metrics definitions, the
    saturation test applied inside the window) and a flag if it holds < MIN_PERIODS."""
    ts = {k: v[(run.result.timeseries["t"] >= start - 1e-9)
               & (run.result.timeseries["t"] <= end + 1e-9)]
          for k, v in run.result.timeseries.items()}  # fmt: skip
    derived = json.loads(run.result.attrs.get("derived", "{}"))
    m = free_vibration_metrics(ts, float(derived.get("natural_frequency", 0.0)), end)
    f = m["strouhal"]  # the dominant C_L frequency (Hz, = f D / U)
    span = end - m["saturation_time"]
    m["short"] = not (math.isfinite(f) and f * span >= MIN_PERIODS)
    m["window"] = (m["saturation_time"], end)
    return m


def section3(ctx: Context) -> str:
    fixed = ctx.run(ctx.plan.grids["default"])
    free, unc = ctx.paper("free"), ctx.paper("free-uncertain")
    if free is None or unc is None:
        return ctx.missing(ctx.plan.paper["free"], ctx.plan.paper["free-uncertain"])
    table, claims = _free_table(ctx, fixed, free, unc)
    out = [lead(*claims), table, *_free_figures(ctx, fixed, free, unc)]
    out.append(_vorticity(ctx, fixed, free))
    return "\n".join(out)


def _free_table(ctx: Context, fixed, free, unc) -> tuple[str, list[str]]:
    """Table 3: one row per regime (the uncertain run split at the uncertainty's start);
    and the opening's sentences on it."""
    paper = ctx.ref["paper"]["suppression"]["free"]
    t = Table("table3_free", "Free vibration of the paper's cylinder (Ur = 5, m* = 2.0)",
              {"run": "run", "window": "window (s)", "y_max": "y_max/D",
               "paper_y_max": "paper y_max/D", "x_amplitude": "x'/D", "f_ratio": "f_y/f_n",
               "cd_mean": "mean C_D", "cl_amplitude": "C_L amplitude",
               "strouhal": "St (fixed) or dominant C_L frequency f D/U (moving)",
               "note": "note"})  # fmt: skip
    t_unc, u_end = unc.uncertainty_start, unc.result.timeseries["t"][-1]
    rows = []
    if fixed is not None:
        rows.append((fixed, math.nan, 0.0, fixed.result.timeseries["t"][-1]))
    rows += [(free, paper["y_max"], 0.0, free.result.timeseries["t"][-1]),
             (unc, math.nan, 0.0, t_unc), (unc, paper["y_max_uncertain"], t_unc + SETTLE, u_end)]
    after = None
    for run, ref_y, start, end in rows:
        m = window_metrics(run, start, end)
        if run is unc and start > 0:
            after = m
        note = f"window < {MIN_PERIODS} periods: indicative only" if m["short"] else ""
        t.add(run=run.name, window=f"{m['window'][0]:.0f}-{m['window'][1]:.0f}", y_max=m["y_max"],
              paper_y_max=ref_y, x_amplitude=m["x_amplitude"], f_ratio=m["f_y/f_n"],
              cd_mean=m["cd_mean"], cl_amplitude=m["cl_amplitude"], strouhal=m["strouhal"],
              note=note)  # fmt: skip
    y0, y1 = free.value("y_max"), (after or {}).get("y_max", unc.value("y_max"))
    ours_up = percent_difference(y1, y0)
    paper_up = percent_difference(paper["y_max_uncertain"], paper["y_max"])
    claims = [
        f"Free vibration gives y_max/D = {fmt(y0)} "
        f"({pct(percent_difference(y0, paper['y_max']))} from the paper's {paper['y_max']}), "
        f"and {fmt(y1)} with the uncertainty on "
        f"({pct(percent_difference(y1, paper['y_max_uncertain']))} from the paper's "
        f"{paper['y_max_uncertain']}).",
        f"The uncertainty changes y_max by {pct(ours_up)} in vivsim and by {pct(paper_up)} in "
        f"the paper.",
        _drag_note(fixed, free),
    ]
    caption = (f"One row per regime: the uncertain run is split at the uncertainty's start "
               f"({unc.uncertainty_start:g} s), its second row from "
               f"{unc.uncertainty_start + SETTLE:g} s, so no metric mixes the two regimes.")
    methods = (
        "Each row's metrics are those of vivsim.post.metrics over its window (the saturation "
        f"test applied inside it); a window of fewer than {MIN_PERIODS} periods is marked "
        f"indicative. The uncertain run's second window starts {SETTLE:g} s after the "
        f"uncertainty switches on. {_uncertainty_note(unc)} The mean drag of the fixed and the "
        f"free cylinder are called the same when within {100 * DECISIVE:g} % of each other.")
    return ctx.table(t, caption, methods), claims


def _drag_note(fixed, free) -> str:
    """The mean drag from the fixed to the free cylinder; 'rises' only beyond DECISIVE."""
    if fixed is None:
        return ""
    a, b = free.value("cd_mean"), fixed.value("cd_mean")
    values = f"({fmt(b)} to {fmt(a)})"
    if not (math.isfinite(a) and math.isfinite(b)):
        return ""
    if abs(a - b) <= DECISIVE * max(abs(a), abs(b)):
        return (f"The mean drag of the free cylinder is that of the fixed one within "
                f"{100 * DECISIVE:g} % {values}; the paper reports an increase.")
    verb = "rises" if a > b else "falls"
    agree = "as the paper also reports" if a > b else "unlike the paper, which reports a rise"
    return (f"The mean drag {verb} by {pct(percent_difference(a, b))} from the fixed to the "
            f"free cylinder {values}, {agree}.")


def _free_figures(ctx: Context, fixed, free, unc) -> list[str]:
    """Figures of section 3: y(t) and x(t), the orbit, the force coefficients."""
    paper = ctx.ref["paper"]["suppression"]["free"]
    out = []
    end = free.result.timeseries["t"][-1]
    sat = free.value("saturation_time")
    ratio = frequency_ratio_xy(free.result.timeseries, sat, end)
    levels = {"free": paper["y_max"], "free-uncertain": paper["y_max_uncertain"]}
    path = figures.free_response({"free": free, "free-uncertain": unc}, levels,
                                 ctx.figure_path("fig3_free_response"), ctx.mode.label)
    out.append(ctx.figure(path, "Free vibration, y(t) and x(t)", (
        f"The cross-flow amplitude saturates from t = {sat:.0f} s (paper: about "
        f"{ctx.ref['paper'].get('free_saturation_time', 80):g} s); x oscillates about a mean "
        f"in-line offset set by the mean drag, at {fmt(ratio)} times the frequency of y. The "
        f"dash-dotted lines are the paper's y_max, {paper['y_max']} and "
        f"{paper['y_max_uncertain']}."), (
        "The saturation time is where the amplitude reaches 95 % of its final envelope "
        "(vivsim.post.metrics); the frequency ratio is that of the dominant frequencies of x "
        "and y over the saturated window.")))
    u_end = unc.result.timeseries["t"][-1]
    windows = {"free": (sat, end),
               "free-uncertain": (0.5 * (unc.uncertainty_start + u_end), u_end)}  # fmt: skip
    path = figures.orbit({"free": free, "free-uncertain": unc}, windows,
                         ctx.figure_path("fig3_orbit"), ctx.mode.label)
    eight = "a figure-eight" if math.isfinite(ratio) and abs(ratio - 2) < 0.2 else "no clean eight"
    out.append(ctx.figure(path, "x-y orbit", (
        f"f_x / f_y = {fmt(ratio)} over the saturated window gives {eight} (the paper's orbit is "
        f"a figure-eight: the drag fluctuates at twice the lift frequency); the uncertain run "
        f"also carries the disturbance at "
        f"{unc.scenario.uncertainty.disturbance.angular_frequency / (2 * math.pi):.3g} Hz."), (
        f"The free run's orbit is over its saturated window, t = {sat:.0f}-{end:.0f} s, the "
        f"uncertain run's over the second half of its uncertain part, t = "
        f"{windows['free-uncertain'][0]:.0f}-{u_end:.0f} s; x is drawn about its mean. The "
        f"orbit is called a figure-eight when f_x / f_y is within 0.2 of 2.")))
    path = figures.forces({k: r for k, r in (("fixed", fixed), ("free", free),
                                             ("free-uncertain", unc)) if r is not None},
                          ctx.figure_path("fig3_forces"), ctx.mode.label)  # fmt: skip
    out.append(ctx.figure(path, "Lift and drag coefficients, fixed and free",
                          _lift_note(fixed, free), (
                              f"The C_L amplitudes are those of the runs' summaries; they are "
                              f"called about the same when within {100 * DECISIVE:g} % of "
                              f"each other.") if fixed is not None else ""))
    return out


def _lift_note(fixed, free) -> str:
    if fixed is None:
        return ""
    text = (f"The C_L amplitude goes from {fmt(fixed.value('cl_amplitude'))} (fixed) to "
            f"{fmt(free.value('cl_amplitude'))} (free): ")
    a, b = free.value("cl_amplitude"), fixed.value("cl_amplitude")
    if abs(a - b) <= DECISIVE * max(abs(a), abs(b)):
        return text + (f"about the same (within {100 * DECISIVE:g} %; the paper's figure "
                       "'fixvsfree' shows a larger lift on the free cylinder).")
    return text + ("larger on the free cylinder, as in the paper's figure 'fixvsfree'."
                   if a > b else "larger on the fixed cylinder, unlike the paper.")


def _uncertainty_note(run) -> str:
    """What the uncertainty does to the free plant, from the run's own parameters."""
    u = run.scenario.uncertainty
    mass = json.loads(run.result.attrs.get("derived", "{}")).get("mass", math.nan)
    shift = math.sqrt(max(1.0 - u.stiffness_fraction * mass, 0.0)) - 1.0
    d = u.disturbance
    return (f"Delta1 = {u.stiffness_fraction:g} K y acts as an extra stiffness of "
            f"{-u.stiffness_fraction * mass:.2f} K in the y equation (f_n up by {pct(100 * shift)}"
            f") and Delta3 = {d.amplitude:g} sin({d.angular_frequency:.3g} t)"
            f" forces the cylinder at {d.angular_frequency / (2 * math.pi):.3g} Hz.")


def _vorticity(ctx: Context, fixed, free) -> str:
    have = [r for r in (fixed, free) if r is not None and r.result.has_fields
            and len(r.result.field_times) and r.result.grid is not None]  # fmt: skip
    if len(have) < 2:
        model = free.result.attrs.get("fluid_model", "?")
        return (f"**Vorticity snapshots, fixed against free:** not produced: the fixed and free "
                f"runs hold no field snapshots (fluid model '{model}'; snapshots need the "
                f"navier-stokes model and output.fields_every > 0).\n")
    res = free.result
    ts = res.timeseries
    sat = free.value("saturation_time")
    times = res.field_times
    y_at = np.interp(times, ts["t"], ts["y"])
    late = np.nonzero(times >= sat)[0]
    late = late if len(late) else np.arange(len(times))
    hi, lo = late[np.argmax(y_at[late])], late[np.argmin(y_at[late])]
    panels = [("fixed cylinder", fixed.result, len(fixed.result.field_times) - 1),
              (f"free, highest snapshot (y = {y_at[hi]:.2f} D)", res, int(hi)),
              (f"free, lowest snapshot (y = {y_at[lo]:.2f} D)", res, int(lo))]
    path = figures.vorticity(panels, ctx.figure_path("fig3_vorticity"), ctx.mode.label)
    peak = [_wake_peak(r, k) for _, r, k in panels]
    step = times[1] - times[0] if len(times) > 1 else 0
    return ctx.figure(path, "Vorticity, fixed against free cylinder", (
        f"The free panels show the snapshots nearest the highest and lowest positions (the "
        f"paper shows the exact extremes). The peak |omega| D/U in the wake, 1 D to 6 D from "
        f"the centre, is {fmt(peak[0])} for the fixed and {fmt(max(peak[1:]))} for the free "
        f"cylinder."), (
        f"Vorticity in the body-fixed frame (the cylinder at the origin), clipped to +-3 U/D; "
        f"the free run holds {len(times)} snapshots every {step:g} s, and its panels are "
        f"chosen among those after the amplitude has saturated; the fixed panel is the last "
        f"snapshot. The wake's peak leaves out r < 1 D, the wall layer."))


def _wake_peak(res, k: int) -> float:
    """max |vorticity| between r = 1 D and 6 D: the shed vortices, not the wall layer."""
    r = res.grid["r"]
    keep = (r >= 1.0) & (r <= 6.0)
    omega = res.field("vorticity", k)
    return float(np.max(np.abs(omega[:, keep]))) if np.any(keep) else math.nan
