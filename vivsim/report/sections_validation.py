"""Report sections 11-13: forced oscillation, the fixed cylinder over Re, and the
moving-body convergence study (runs: vivsim.report.runs_validation)."""

from __future__ import annotations

import math

import numpy as np

from vivsim.body.motion import williamson_strouhal
from vivsim.post.metrics import dominant_frequency, window
from vivsim.report import figures
from vivsim.report.context import Context, solves_flow
from vivsim.report.metrics import (
    CODES_AGREEMENT,
    FLAGS,
    codes_agree,
    grid_spacing,
    halves_rms,
    observed_order,
    percent_difference,
)
from vivsim.report.prose import lead
from vivsim.report.runs_validation import STUDY_RADII
from vivsim.report.sections_actuation import covers, openfoam_results, unsettled
from vivsim.report.tables import Table, fmt, pct
from vivsim.scenario import derive

#: a fixed cylinder's St is 'inside' when within this fraction of Williamson's fit
ST_TOLERANCE = 0.02
#: the default grid's amplitude 'agrees' with the best estimate within this fraction
STUDY_AGREEMENT = 0.01
#: the study's quantities: summary key -> label
STUDY_KEYS = {"y_max": "y_max/D", "x_amplitude": "x'/D", "f_y/f_n": "f_y/f_n"}


def _inside(value: float, lo: float, hi: float) -> str:
    if not math.isfinite(value):
        return "n/a"
    return "inside" if lo <= value <= hi else "outside"


def _secondhand(ref: dict, runs: dict) -> str:
    """vivsim against the two point values found secondhand (reference.yaml 'forced')."""
    parts = []
    for point in ref.get("secondhand", []):
        run = runs.get(point["frequency_ratio"])
        if run is None:
            continue
        d = {k: percent_difference(run.value(k), point[k]) for k in ("cd_mean", "cl_rms")}
        parts.append(f"at f/f_0 = {point['frequency_ratio']:g} mean C_D {point['cd_mean']:g} "
                     f"and C_L rms {point['cl_rms']:g} (vivsim {d['cd_mean']:+.1f} % and "
                     f"{d['cl_rms']:+.1f} %)")  # fmt: skip
    if not parts:
        return ""
    return "Two point values found secondhand, not used as bands: " + "; ".join(parts) + "."


def section11(ctx: Context) -> str:
    names = list(ctx.plan.forced.values())
    runs = {ratio: ctx.run(name) for ratio, name in ctx.plan.forced.items()}
    if any(r is None for r in runs.values()):
        return ctx.missing(*names)
    ref = ctx.ref["forced"]["guilmineau2002"]
    cases = {c["frequency_ratio"]: c for c in ref["cases"]}
    t = Table("table11_forced", f"Forced transverse oscillation, Re {ref['reynolds']:g}, "
              f"A/D = {ref['amplitude']:g}: vivsim against Guilmineau & Queutey (2002)",
              {"ratio": "f/f_0", "run": "run", "cd_mean": "mean C_D", "cd_low": "lit. low",
               "cd_high": "lit. high", "cd_status": "C_D", "cl_rms": "C_L rms",
               "cl_low": "lit. low", "cl_high": "lit. high", "cl_status": "C_L rms",
               "lock_in": "f_L/f"})  # fmt: skip
    inside, total = 0, 0
    ramp = runs[next(iter(runs))].scenario.structure.motion.ramp_periods
    for ratio, run in runs.items():
        case = cases.get(ratio, {"cd_mean": [math.nan] * 2, "cl_rms": [math.nan] * 2})
        f = ratio * ref["strouhal_fixed"]
        status = {k: _inside(run.value(k), *case[k]) for k in ("cd_mean", "cl_rms")}
        inside += sum(v == "inside" for v in status.values())
        total += sum(v != "n/a" for v in status.values())
        t.add(ratio=ratio, run=run.name, cd_mean=run.value("cd_mean"), cd_low=case["cd_mean"][0],
              cd_high=case["cd_mean"][1], cd_status=status["cd_mean"],
              cl_rms=run.value("cl_rms"), cl_low=case["cl_rms"][0], cl_high=case["cl_rms"][1],
              cl_status=status["cl_rms"], lock_in=run.value("strouhal") / f)  # fmt: skip
    opening = lead(
        f"{inside} of {total} values lie inside the literature's bands, which are approximate "
        f"and wide: a value inside is consistent with the literature, not a precise match.",
        _secondhand(ref, runs),
        "These runs use the wake-oscillator model, which has no wake to lock: the table only "
        "checks that the section renders." if not solves_flow(runs[next(iter(runs))]) else "")
    caption = ("Mean C_D, the r.m.s. of C_L about its mean and the lift's frequency over the "
               "forcing's (f_L/f, 1 = locked on), after the lift saturates, against the "
               "literature's bands.")
    methods = (
        f"The cylinder's motion is prescribed, y = A sin(2 pi f t) after a {ramp:g}-period C2 "
        f"ramp (structure.motion); f_0 = St_0 U / D with the source's St_0 = "
        f"{ref['strouhal_fixed']:g}. Mean C_D and the r.m.s. of C_L about its mean are taken "
        f"after the lift saturates (vivsim.post.metrics). The bands are APPROXIMATE and wide "
        f"(recalled from the paper's table and figures, with the spread to Lu & Dalton 1996; "
        f"vivsim/data/reference.yaml 'forced' says what is certain); a value is 'inside' when "
        f"within its band. The two secondhand point values come from a public benchmark file "
        f"naming this source; which paper they are from is not stated, so they are not used "
        f"as bands.")
    return "\n".join([opening, ctx.table(t, caption, methods),
                      _forced_against_openfoam(ctx, runs, ref["strouhal_fixed"])])


def forced_case(ratio: float) -> str:
    """OpenFOAM's case of the forced run at f/f_0: validation/openfoam/forcedRe185, run as
    forcedRe185_f<ratio>."""
    return f"forcedRe185_f{ratio:.1f}"


#: the quantities compared with OpenFOAM: label -> OpenFOAM's key
FORCED_COMPARED = {"mean C_D": "mean_Cd", "C_L rms": "Cl_rms",
                   "C_L amplitude at f": "Cl_at_f_amplitude",
                   "f_L / f": "lift_dominant_frequency_over_f"}  # fmt: skip


def forced_window_stats(ts: dict, start: float, end: float, f: float) -> dict:
    """A forced run's values over [start, end], as actuation.py takes OpenFOAM's: the
    means, C_L's r.m.s. about its mean, its amplitude at the forcing frequency f (least
    squares) and its dominant frequency over f."""
    w = (ts["t"] >= start) & (ts["t"] <= end)
    t, cl = ts["t"][w], ts["cl"][w]
    basis = np.stack([np.sin(2 * math.pi * f * t), np.cos(2 * math.pi * f * t),
                      np.ones_like(t)], axis=1)  # fmt: skip
    a, b, _ = np.linalg.lstsq(basis, cl, rcond=None)[0]
    return {"mean C_D": float(ts["cd"][w].mean()), "C_L rms": float(cl.std()),
            "C_L amplitude at f": float(math.hypot(a, b)),
            "f_L / f": dominant_frequency(t, cl) / f}  # fmt: skip


def own_window(t: np.ndarray, theirs: tuple[float, float]) -> tuple[float, float]:
    """The window of a run that ends before OpenFOAM's window `theirs`: its last stretch as
    long as OpenFOAM's, but no more than the second half of its record (start-up out)."""
    span = min(theirs[1] - theirs[0], (t[-1] - t[0]) / 2)
    return float(t[-1] - span), float(t[-1])


def _forced_against_openfoam(ctx: Context, runs: dict, strouhal: float) -> str:
    """Section 11's second table: each forced run against OpenFOAM's run of the same
    case, over OpenFOAM's window."""
    openfoam = openfoam_results(ctx.openfoam_actuation)
    t = Table("table11_openfoam", "Forced transverse oscillation: vivsim against OpenFOAM "
              "on the same cases", {"ratio": "f/f_0", "quantity": "quantity", "vivsim": "vivsim",
                                    "openfoam": "OpenFOAM", "difference": "difference (%)",
                                    "agree": f"within {CODES_AGREEMENT:g} %"})  # fmt: skip
    compared, agree, not_run, windows, halves, shorter = 0, 0, [], [], {}, 0
    for ratio, run in runs.items():
        entry = openfoam.get(forced_case(ratio))
        if entry is None:
            not_run.append(f"{ratio:g}")
            continue
        ts, f = run.result.timeseries, ratio * strouhal
        same = covers(run, entry["window"])
        start, end = entry["window"] if same else own_window(ts["t"], entry["window"])
        windows.append(f"f/f_0 {ratio:g}: t = {start:.0f}-{end:.0f}"
                       + ("" if same else f" (OpenFOAM's {entry['window'][0]:.0f}-"
                                          f"{entry['window'][1]:.0f})"))
        shorter += 0 if same else 1
        mine = forced_window_stats(ts, start, end, f)
        if "halves" in entry:  # is either code's window developed?
            mine_halves = {"vivsim": halves_rms(ts["t"], ts["cl"], (start, end))} if same else {}
            halves[f"f/f_0 {ratio:g}"] = {**mine_halves,
                                          "OpenFOAM": tuple(entry["halves"]["Cl_rms"])}
        for label, key in FORCED_COMPARED.items():
            theirs = entry.get(key)
            if theirs is None or not math.isfinite(mine[label]):
                continue
            d, ok = codes_agree(mine[label], float(theirs))
            compared, agree = compared + 1, agree + ok
            t.add(ratio=ratio, quantity=label, vivsim=fmt(mine[label]), openfoam=fmt(theirs),
                  difference=pct(d), agree="yes" if ok else "no")
    missing = (f"OpenFOAM has not been run at f/f_0 = {', '.join(not_run)}: compared with "
               f"nothing here." if not_run else "")
    if not compared:
        return lead("No OpenFOAM run of the forced cases has been analysed yet.", missing)
    short = (f"{shorter} of {len(windows)} vivsim runs end before "
             "OpenFOAM's window and are taken over the end of their own record, as long as "
             "OpenFOAM's window but at most its second half: their differences include the "
             "flows' development." if shorter else "")
    opening = lead(f"Against OpenFOAM on the same cases, {agree} of {compared} values agree "
                   f"within {CODES_AGREEMENT:g} %.", missing, short, unsettled(halves))
    caption = ("Both codes over the same window of the same prescribed motion where vivsim's "
               "run spans OpenFOAM's (see methods); 1 in f_L / f "
               "means the lift is locked on to the forcing.")
    methods = (
        "OpenFOAM v1912 (pimpleFoam, the reference mesh of ../shared/reference/openfoam "
        "translating rigidly with the cylinder, one core; validation/openfoam/forcedRe185 with "
        "vivsim's ramp), analysed by validation/openfoam/actuation.py into "
        "results/validation/openfoam_actuation.json. Both codes' force is the fluid's on the "
        "body in the inertial frame. Windows (vivsim's; OpenFOAM's in brackets where it "
        "differs): " + "; ".join(windows) + ".")
    return "\n".join([opening, ctx.table(t, caption, methods)])


def _fixed_references(ctx: Context, re: float) -> tuple[list, str, bool]:
    """(drag band, its source, approximate?) of the fixed cylinder at Re."""
    key = f"re{re:.0f}"
    if key in ctx.ref["fixed"]:
        return ctx.ref["fixed"][key]["cd_mean"], "Qu et al. (2013)", False
    low = ctx.ref["fixed_low_re"]
    return low[key]["cd_mean"], low["source"], bool(low["approximate"])


def section12(ctx: Context) -> str:
    runs = {re: ctx.run(name) for re, name in ctx.plan.reynolds.items()}
    if any(r is None for r in runs.values()):
        return ctx.missing(*ctx.plan.reynolds.values())
    lo_re, hi_re = ctx.ref["strouhal_fit"]["reynolds_range"]
    t = Table("table12_reynolds", "Fixed cylinder: St and mean C_D against Re",
              {"re": "Re", "run": "run", "strouhal": "St vivsim", "st_fit": "St Williamson fit",
               "st_diff": "St vs fit (%)", "st_status": "St", "cd_mean": "mean C_D",
               "cd_low": "C_D lit. low", "cd_high": "C_D lit. high", "cd_source": "C_D source",
               "cd_status": "C_D"})  # fmt: skip
    notes = []
    for re, run in runs.items():
        st, fit = run.value("strouhal"), williamson_strouhal(re)
        diff = percent_difference(st, fit)
        if lo_re < re < hi_re:
            st_status = "n/a" if not math.isfinite(diff) else (
                "inside" if abs(diff) <= 100 * ST_TOLERANCE else "outside")
        else:  # outside the fit's range: the Qu et al. band decides
            band = ctx.ref["fixed"].get(f"re{re:.0f}", {}).get("strouhal", [math.nan] * 2)
            st_status = f"{_inside(st, *band)} Qu et al. {band[0]:g}-{band[1]:g}"
            notes.append(f"Re {re:g} lies outside the fit's {lo_re:g} < Re < {hi_re:g}: its St "
                         f"is judged against Qu et al.'s band, the fit's value is shown only "
                         f"for comparison")  # fmt: skip
        band, source, approx = _fixed_references(ctx, re)
        t.add(re=re, run=run.name, strouhal=st, st_fit=fit, st_diff=diff, st_status=st_status,
              cd_mean=run.value("cd_mean"), cd_low=band[0], cd_high=band[1],
              cd_source=source + (" (approximate)" if approx else ""),
              cd_status=_inside(run.value("cd_mean"), *band))  # fmt: skip
    rows = t.rows
    st_in = sum(str(r["st_status"]).startswith("inside") for r in rows)
    cd_in = sum(r["cd_status"] == "inside" for r in rows)
    opening = lead(
        f"St lies inside at {st_in} of {len(rows)} Reynolds numbers and mean C_D at {cd_in} of "
        f"{len(rows)} (St within {100 * ST_TOLERANCE:g} % of Williamson's fit, C_D within the "
        f"literature's band).",
        "These runs use the wake-oscillator model, whose St and C_D are inputs: no prediction "
        "is checked." if not solves_flow(runs[next(iter(runs))]) else "")
    caption = ("St against Williamson's (1996) parallel-shedding fit (Qu et al.'s band outside "
               "the fit's range) and mean C_D against the literature's band.")
    methods = (
        f"St is the lift's frequency D/U, mean C_D over the run's window (vivsim.post.metrics). "
        f"Rule: St is 'inside' when within {100 * ST_TOLERANCE:g} % of Williamson's (1996) "
        f"parallel-shedding fit St = -3.3265/Re + 0.1816 + 1.6e-4 Re (for "
        f"{lo_re:g} < Re < {hi_re:g}); mean C_D is 'inside' when within the literature's band "
        f"(Qu et al. 2013 at Re 100-200; at Re 60 and 80 from Qu et al.'s 2013 value to "
        f"Henderson's 1995 fit, vivsim/data/reference.yaml 'fixed_low_re'). "
        + "".join(f"{n}. " for n in notes))
    return "\n".join([opening, ctx.table(t, caption, methods)])


def moving_values(ts: dict, start: float, natural_frequency: float) -> dict:
    """y_max/D, x'/D and f_y/f_n over [start, end] (vivsim.post.metrics definitions)."""
    w = window(ts["t"], start, ts["t"][-1])
    f = dominant_frequency(ts["t"][w], ts["y"][w]) / natural_frequency
    return {"y_max": float(np.max(np.abs(ts["y"][w]))),
            "x_amplitude": float(0.5 * (np.max(ts["x"][w]) - np.min(ts["x"][w]))),
            "f_y/f_n": f}  # fmt: skip


def _study_level(run) -> dict:
    """The run's values over its saturated window, and their window uncertainty (the
    change when only the window's second half is used)."""
    ts, f_n = run.result.timeseries, derive(run.scenario).natural_frequency
    start = run.value("saturation_time")
    values = moving_values(ts, start, f_n)
    half = moving_values(ts, 0.5 * (start + ts["t"][-1]), f_n)
    g = run.scenario.fluid.grid
    return {"values": values, "noise": {k: abs(values[k] - half[k]) for k in values},
            "h": grid_spacing(g.n_theta, g.n_r), "dt": float(run.result.attrs["dt"]),
            "r_outer": g.r_outer, "grid": f"{g.n_theta} x {g.n_r}"}


def _three(levels: dict, keys: tuple, spacing: str, key: str):
    """observed_order over three levels (fine first) of one quantity."""
    f = [levels[k]["values"][key] for k in keys]
    h = [levels[k][spacing] for k in keys]
    noise = max(levels[k]["noise"][key] for k in keys)
    return observed_order(*f, *h, uncertainty=noise)


def _study_rows(t: Table, dof: str, levels: dict) -> tuple[list[str], str]:
    """Table 13's rows of one DOF set (grid, time step, radius) and the default grid's
    verdict against the best y_max estimate (within STUDY_AGREEMENT or not)."""
    cfls = sorted((lv for lv in levels if lv.startswith("cfl")), key=lambda k: -float(k[3:]))
    radii = sorted((lv for lv in levels if lv.startswith("r")), key=lambda k: float(k[1:]))
    groups = {"grid": (("fine", "default", "coarse"), "h"),
              "time step": ((cfls[-1], cfls[0], "default"), "dt")}
    best = {}
    for name, (keys, spacing) in groups.items():
        for key, label in STUDY_KEYS.items():
            c = _three(levels, keys, spacing, key)
            vals = [levels[k]["values"][key] for k in reversed(keys)]
            t.add(dof=dof, study=f"{name}: {', '.join(reversed(keys))}", quantity=label,
                  low=vals[0], mid=vals[1], high=vals[2], convergence=c.kind,
                  order=c.order, richardson=c.extrapolated, gci=c.gci_fine_percent)
            if name == "grid" and key == "y_max":
                best = {"value": c.extrapolated if not c.flagged else vals[2],
                        "kind": "Richardson" if not c.flagged else "finest-grid"}
    for key, label in STUDY_KEYS.items():
        vals = [levels[k]["values"][key] for k in ("default", *radii)]
        t.add(dof=dof, study=f"outer radius: {', '.join(['default', *radii])}",
              quantity=label, low=vals[0], mid=vals[1], high=vals[2],
              convergence=f"{pct(percent_difference(vals[0], vals[2]))} vs largest",
              order=math.nan, richardson=math.nan, gci=math.nan)  # fmt: skip
    y0 = levels["default"]["values"]["y_max"]
    off = abs(y0 - best["value"]) / abs(best["value"]) if best["value"] else math.nan
    within = math.isfinite(off) and off <= STUDY_AGREEMENT
    verdict = (f"{dof.replace('dof', '-DOF')}: the default grid's y_max/D = {fmt(y0)} is "
               f"{'within' if within else 'not within'} {100 * STUDY_AGREEMENT:g} % "
               f"of the {best['kind']} value {fmt(best['value'])} ({100 * off:.2f} %)")
    return cfls, verdict


def section13(ctx: Context) -> str:
    names = [n for study in ctx.plan.study.values() for n in study.values()]
    if any(ctx.run(n) is None for n in names):
        return ctx.missing(*names)
    t = Table("table13_study", "Moving-body study: grid, time step and outer radius",
              {"dof": "dof", "study": "study", "quantity": "quantity", "low": "coarsest/1st",
               "mid": "default/2nd", "high": "finest/3rd", "convergence": "convergence",
               "order": "observed order p", "richardson": "Richardson value",
               "gci": "GCI fine (%)"})  # fmt: skip
    verdicts, all_levels, no_grid, cfls = [], {}, False, []
    for dof, study in ctx.plan.study.items():
        runs = {lv: ctx.run(n) for lv, n in study.items()}
        no_grid |= not solves_flow(runs["default"])
        levels = {lv: _study_level(r) for lv, r in runs.items()}
        all_levels[dof] = levels
        cfls, verdict = _study_rows(t, dof, levels)
        verdicts.append(verdict)
    opening = lead(
        f"{'; '.join(verdicts)}.",
        "These runs use the wake-oscillator model, which has no grid: the grid and radius rows "
        "are the same by construction (no grid), and are flagged." if no_grid else "")
    caption = ("Each value is over its run's saturated free-vibration window; an order, "
               "Richardson value and GCI only for monotone, asymptotic data (else the flag in "
               "'convergence'), and the outer-radius rows give the change against the largest "
               "radius.")
    table = ctx.table(t, caption, _study_methods(cfls))
    path = figures.study(all_levels, ctx.figure_path("fig13_study"), ctx.mode.label)
    cap = ("y_max/D of the 1-DOF and 2-DOF cylinders at Ur = 5 against the grid's cell size, "
           "the time step and the outer radius (each relative to the default run's)."
           + (" Wake-oscillator model: no grid." if no_grid else ""))
    figure = ctx.figure(path, "Moving-body convergence study", cap)
    return "\n".join([opening, table, figure])


def _study_methods(cfls: list[str]) -> str:
    flags = "; ".join(f"{k}: {v}" for k, v in FLAGS.items() if k != "n/a")
    radii_text = ", ".join(f"{f:g}" for f in STUDY_RADII)
    return (
        f"Each value is over its run's saturated free-vibration window (vivsim.post.metrics; "
        f"the window uncertainty is the change over the window's second half). Grids scale "
        f"n_theta and n_r by 2/3, 1, 3/2 (r_outer kept); time steps are CFL 0.5 (default), "
        f"{', '.join(c[3:] for c in cfls)}; outer radii are 1, {radii_text} times the default "
        f"with n_r scaled by ln(2 r_outer) (the log-polar cells keep their shape); the "
        f"outer-radius rows give the change of the default-radius value against the largest "
        f"radius, no order. An order, Richardson value and GCI are printed only for monotone, "
        f"asymptotic data (vivsim.report.metrics.observed_order; flags: {flags}). The default "
        f"grid 'agrees' with the best estimate (the Richardson value, else the finest grid) "
        f"when within {100 * STUDY_AGREEMENT:g} %.")
