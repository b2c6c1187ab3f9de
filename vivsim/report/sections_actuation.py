"""Report section 16: flow actuation at Re 100 (runs: vivsim.report.runs_validation).

The rotation sweep against where the literature says shedding stops, and each open-loop
actuated case against vivsim's own OpenFOAM run of it (validation/openfoam, analysed by
validation/openfoam/actuation.py into results/validation/openfoam_actuation.json).
The sweep's values are vivsim's last WINDOW time units; against OpenFOAM both codes' are
taken over OpenFOAM's window where the vivsim run covers it (else vivsim's last WINDOW).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from vivsim.post.metrics import dominant_frequency
from vivsim.report.context import Context
from vivsim.report.metrics import (
    CODES_AGREEMENT,
    NEAR_ZERO,
    NEAR_ZERO_TOLERANCE,
    codes_agree,
    halves_rms,
    percent_difference,
)
from vivsim.report.prose import lead
from vivsim.report.tables import Table, fmt, pct

#: both codes' statistics over the last this many time units of a run
WINDOW = 100.0
#: no shedding: the lift's half peak-to-peak below this fraction of |mean C_L|
STEADY = 1e-3
#: shedding 'decays': the last tenth of the window's amplitude below this fraction of the
#: first tenth's
DECAYING = 0.5
#: OpenFOAM's case of each vivsim run: section 16's roles -> validation/openfoam/<case>
OPENFOAM_CASES = {"rotary": "rotaryOscillationRe100", "jets": "jetsRe100"}
#: the quantities compared with OpenFOAM: key -> (label, OpenFOAM's key, of the jets)
COMPARED = {"mean_Cd": ("mean C_D", "mean_Cd", "mean_Cd_with_jet_reaction"),
            "mean_Cl": ("mean C_L", "mean_Cl", "mean_Cl_with_jet_reaction"),
            "Cl_rms": ("C_L rms", "Cl_rms", "Cl_rms"),
            "St": ("f_L D / U", "St_fft", "St_fft"),
            "mean_Cm": ("mean C_M", "mean_Cm", "mean_Cm")}  # fmt: skip


def covers(run, window) -> bool:
    """Does the run's record span `window` = (start, end), to within its last sample
    interval at the end (None: no)?"""
    if window is None:
        return False
    t = run.result.timeseries["t"]
    last_step = t[-1] - t[-2] if len(t) > 1 else 0.0
    return bool(t[0] <= window[0] and t[-1] >= window[1] - last_step - 1e-9)


def window_stats(run, window: tuple[float, float] | None = None) -> dict:
    """A run's statistics over `window` (None: its last WINDOW time units), as
    actuation.py takes OpenFOAM's: means, C_L's r.m.s. and half peak-to-peak, its FFT
    peak, its decay."""
    ts = run.result.timeseries
    t = ts["t"]
    w = t >= t[-1] - WINDOW if window is None else (t >= window[0]) & (t <= window[1])
    cl = ts["cl"][w]
    tenth = max(len(cl) // 10, 2)
    amplitude = 0.5 * float(np.ptp(cl))
    out = {"mean_Cd": float(ts["cd"][w].mean()), "mean_Cl": float(cl.mean()),
           "Cl_rms": float(cl.std()), "Cl_amplitude": amplitude,
           "mean_Cm": float(ts["cm"][w].mean()) if "cm" in ts else math.nan,
           "power": float(ts["actuator_power"][w].mean()) if "actuator_power" in ts else math.nan}
    out["steady"] = amplitude < STEADY * abs(out["mean_Cl"]) or amplitude < 1e-6
    out["St"] = math.nan if out["steady"] else dominant_frequency(t[w], cl)
    first, last = np.ptp(cl[:tenth]), np.ptp(cl[-tenth:])
    out["decaying"] = bool(not out["steady"] and last < DECAYING * first)
    return out


def shedding(stats: dict) -> str:
    return "none" if stats["steady"] else "decaying" if stats["decaying"] else "yes"


def openfoam_results(path: Path) -> dict:
    """The OpenFOAM runs' entries by case ({} where none has been analysed)."""
    if not Path(path).is_file():
        return {}
    data = json.loads(Path(path).read_text())
    return {k: v for k, v in data.items() if isinstance(v, dict) and "case" in v}


def halves_change(first: float, second: float) -> float:
    """The change of a value from a window's first half to its second, percent of the
    first (nan where both are below NEAR_ZERO: a percentage of nothing)."""
    if max(abs(first), abs(second)) < NEAR_ZERO:
        return math.nan
    return 100.0 * (second - first) / max(abs(first), NEAR_ZERO)


def unsettled(halves: dict[str, dict[str, tuple[float, float]]]) -> str:
    """The sentence naming the cases whose C_L r.m.s. changes between the window's halves
    by more than CODES_AGREEMENT percent, in either code (label -> code -> (first half,
    second half)); '' when every case is settled. Such a run is still leaving its
    transient, so its difference from the other code measures the transient too."""
    drifting = []
    for label, codes in halves.items():
        moves = [f"{code} {a:.3g} then {b:.3g}, {halves_change(a, b):+.0f} %"
                 for code, (a, b) in codes.items()
                 if abs(halves_change(a, b)) > CODES_AGREEMENT]  # nan compares False
        if moves:
            drifting.append(f"{label} ({'; '.join(moves)})")
    if not drifting:
        return ""
    return (f"C_L rms still changes by more than {CODES_AGREEMENT:g} % between the first and "
            f"the second half of the window in {', '.join(drifting)}: those runs are still "
            "leaving their transient, and their differences include it.")


def section16(ctx: Context) -> str:
    checks = [n for levels in ctx.plan.actuation_checks.values() for n in levels.values()]
    names = [*ctx.plan.rotation.values(), *ctx.plan.actuation.values(), *checks]
    if not names:
        return ("Not run: the report's fluid model has no wall to actuate (rotation and jets "
                "need the Navier-Stokes model).\n")
    runs = {name: ctx.run(name) for name in names}
    if any(r is None for r in runs.values()):
        return ctx.missing(*names)
    stats = {name: window_stats(run) for name, run in runs.items()}
    openfoam = openfoam_results(ctx.openfoam_actuation)
    parts = [_rotation_sweep(ctx, stats), _against_openfoam(ctx, runs, openfoam)]
    return "\n".join(parts + [_resolution(ctx, runs, openfoam)] if checks else parts)


def _rotation_sweep(ctx: Context, stats: dict) -> str:
    ref = ctx.ref["rotation"]["kang1999"]
    lo, hi = ref["shedding_stops"]
    t = Table("table16_rotation", f"Cylinder rotating at constant alpha = Omega R / U, Re "
              f"{ref['reynolds']:g}: forces, torque and shedding",
              {"alpha": "alpha", "run": "run", "cl": "mean C_L", "cd": "mean C_D",
               "cm": "mean C_M", "cl_amp": "C_L amplitude", "st": "f_L D / U",
               "shedding": "shedding", "power": "power (W/m)"})  # fmt: skip
    rows = []
    for alpha, name in ctx.plan.rotation.items():
        s = stats[name]
        rows.append((alpha, shedding(s)))
        t.add(alpha=alpha, run=name, cl=s["mean_Cl"], cd=s["mean_Cd"], cm=s["mean_Cm"],
              cl_amp=s["Cl_amplitude"], st=s["St"], shedding=shedding(s), power=s["power"])
    shedding_at = [a for a, state in rows if state == "yes"]
    stopped_at = [a for a, state in rows if state != "yes"]
    opening = lead(_stops_where(shedding_at, stopped_at, lo, hi, ref["reynolds"]))
    caption = ("Means over the last 100 time units; 'decaying' means the lift's oscillation "
               "still shrinks by half or more across that window.")
    methods = (
        f"Fixed cylinder, Re 100, default grid, rotating counter-clockwise at alpha = Omega R "
        f"/ U from t = 0 (scenarios/rotating-re100.yaml with actuator.command.mean = alpha). "
        f"C_M = M_z / (rho U^2 D^2 / 2), M_z the fluid's torque, counter-clockwise positive; "
        f"power = -M_z Omega, what the motor puts in. Shedding 'none': the lift's half "
        f"peak-to-peak below {STEADY:g} |mean C_L|; 'decaying': the last tenth of the window's "
        f"peak-to-peak below {DECAYING:g} of the first tenth's. The literature's band "
        f"[{lo:g}, {hi:g}] is APPROXIMATE and secondhand (vivsim/data/reference.yaml "
        f"'rotation'); the sweep is consistent with it when the lowest alpha without sustained "
        f"shedding lies in the band and every alpha with it lies below its top.")
    return "\n".join([opening, ctx.table(t, caption, methods)])


def _stops_where(shedding_at: list, stopped_at: list, lo: float, hi: float, re: float) -> str:
    """The sentence on where the sweep's shedding stops, against the literature's band:
    consistent when sustained shedding is seen only below the lowest alpha without it,
    that alpha lies in the band and every shedding alpha below the band's top."""
    band = (f"at Re {re:g} between alpha {lo:g} and {hi:g} (Kang, Choi & Lee 1999; "
            f"Stojkovic et al. 2002, as cited, not read here)")
    if not shedding_at or not stopped_at:
        seen = "shedding at every alpha run" if shedding_at else "no shedding at any alpha run"
        return (f"The sweep shows {seen}, so it does not locate where shedding stops; the "
                f"literature places the end of shedding {band}.")
    last_on, first_off = max(shedding_at), min(stopped_at)
    consistent = last_on < first_off and lo <= first_off <= hi + 1e-9 and last_on <= hi
    return (f"The sweep shows sustained shedding up to alpha {last_on:g} and none sustained "
            f"from alpha {first_off:g}: {'consistent' if consistent else 'not consistent'} "
            f"with the literature, which places its end {band}.")


def _against_openfoam(ctx: Context, runs: dict, openfoam: dict) -> str:
    cases = {f"rotatingRe100_a{a:.1f}": name for a, name in ctx.plan.rotation.items()}
    cases.update({OPENFOAM_CASES[role]: name for role, name in ctx.plan.actuation.items()})
    t = Table("table16_openfoam", "Flow actuation at Re 100: vivsim against OpenFOAM on the "
              "same cases", {"case": "case", "quantity": "quantity", "vivsim": "vivsim",
                             "openfoam": "OpenFOAM", "difference": "difference (%)",
                             "agree": f"within {CODES_AGREEMENT:g} %"})  # fmt: skip
    compared, agree, not_run, own_window, halves = 0, 0, [], [], {}
    others = {OPENFOAM_CASES[role] for role in ctx.plan.actuation}
    for case, name in cases.items():
        entry = openfoam.get(case)
        if entry is None:
            not_run.append(case)
            if case in others:  # not in the sweep's table: its own values, for the record
                mine = window_stats(runs[name])
                for key, (label, _, _) in COMPARED.items():
                    t.add(case=case, quantity=label, vivsim=fmt(mine[key]),
                          openfoam="not run", difference="n/a", agree="n/a")
            continue
        same, rows = _case_rows(case, runs[name], entry, halves)
        own_window += [] if same else [case]
        for label, mine, theirs, d, ok in rows:
            compared, agree = compared + 1, agree + ok
            t.add(case=case, quantity=label, vivsim=fmt(mine), openfoam=fmt(theirs),
                  difference=pct(d), agree="yes" if ok else "no")
    missing = (f" OpenFOAM has not been run on {len(not_run)} of the {len(cases)} cases "
               f"({', '.join(not_run)}): they are compared with nothing here."
               if not_run else "")
    if not compared and not t.rows:
        return lead(f"No OpenFOAM run of these cases has been analysed yet.{missing}")
    opening = lead(f"{agree} of {compared} values agree with OpenFOAM within "
                   f"{CODES_AGREEMENT:g} %." if compared else
                   "No OpenFOAM run of these cases has been analysed yet.", missing.strip(),
                   unsettled(halves))  # fmt: skip
    caption = ("Both codes over OpenFOAM's window of the same case; the jets' forces include "
               "the jets' reaction in both.")
    own = (f" except {', '.join(own_window)}, whose vivsim run does not span it: there "
           f"vivsim's last {WINDOW:g} time units" if own_window else "")
    methods = (
        "OpenFOAM v1912 (pimpleFoam, the reference mesh of ../shared/reference/openfoam, one "
        "core; second-order backward time stepping at a fixed dt, linearUpwind convection; "
        "vivsim's convection is QUICK), cases in validation/openfoam/<case>, analysed by "
        "validation/openfoam/"
        "actuation.py into results/validation/openfoam_actuation.json (definitions there). "
        "Rotation: rotatingWallVelocity; jets: the cylinder patch split into two 10-degree "
        "slots with a cosine wall-normal velocity, flow rate Q = 0.05 U D, its forceCoeffs "
        "(pressure and viscous stress) plus the reaction of the momentum flux through the "
        f"slots. A value whose reference is below {NEAR_ZERO:g} in magnitude agrees within "
        f"{NEAR_ZERO_TOLERANCE:g} absolute (its percentage is not meaningful). OpenFOAM's "
        "windows (its runs' last 100 time units, from t = 40 at the earliest): "
        f"{_windows(openfoam, cases)}; vivsim's the same{own}.")
    return "\n".join([opening, ctx.table(t, caption, methods)])


def _case_rows(case: str, run, entry: dict, halves: dict) -> tuple[bool, list]:
    """(over OpenFOAM's window?, [(label, vivsim, OpenFOAM, difference %, agree)]) of one
    case; its C_L rms halves of both codes go into `halves` where OpenFOAM has them."""
    window = entry.get("window")
    same = covers(run, window)
    mine = window_stats(run, window if same else None)
    if "halves" in entry:  # is either code's window developed?
        halves[case] = {"OpenFOAM": tuple(entry["halves"]["Cl_rms"])}
        if same:
            ts = run.result.timeseries
            halves[case] = {"vivsim": halves_rms(ts["t"], ts["cl"], window), **halves[case]}
    rows = []
    for key, (label, of_key, jets_key) in COMPARED.items():
        theirs = entry.get(jets_key if case.startswith("jets") else of_key)
        theirs = math.nan if theirs is None else float(theirs)
        if math.isfinite(percent_difference(mine[key], theirs)):
            rows.append((label, mine[key], theirs, *codes_agree(mine[key], theirs)))
    return same, rows


def _windows(openfoam: dict, cases: dict) -> str:
    """'case t = a-b, ...' of the analysed OpenFOAM runs among `cases` ('none')."""
    found = [f"{c} t = {e['window'][0]:.0f}-{e['window'][1]:.0f}"
             for c, e in openfoam.items() if c in cases and "window" in e]
    return ", ".join(found) or "none"


#: vivsim's values checked for resolution where the codes differ: key -> label
RESOLVED = {"mean_Cd": "mean C_D", "Cl_rms": "C_L rms", "St": "f_L D / U"}


def _resolution(ctx: Context, runs: dict, openfoam: dict) -> str:
    """vivsim's own check of the cases in ctx.plan.actuation_checks: its values over
    OpenFOAM's window on the fine grid and at a smaller dt against the default run's, and
    the sentence that says whether vivsim's value is resolved (every change within
    CODES_AGREEMENT) where it differs from OpenFOAM's."""
    t = Table("table16_resolution", "vivsim's own resolution check of the flow-actuation "
              "cases it compares with OpenFOAM", {"case": "case", "quantity": "quantity",
                                                  "level": "run", "vivsim": "vivsim",
                                                  "change": "change from default (%)"})
    sentences = []
    for role, levels in ctx.plan.actuation_checks.items():
        case = OPENFOAM_CASES[role]
        window = openfoam.get(case, {}).get("window")
        named = {"default": ctx.plan.actuation[role], **levels}
        spans = all(covers(runs[n], window) for n in named.values())
        values = {level: window_stats(runs[n], window if spans else None)
                  for level, n in named.items()}  # fmt: skip
        worst = 0.0
        for key, label in RESOLVED.items():
            for level, v in values.items():
                change = percent_difference(v[key], values["default"][key])
                if level != "default":
                    worst = max(worst, abs(change))
                t.add(case=case, quantity=label, level=named[level], vivsim=fmt(v[key]),
                      change="0" if level == "default" else pct(change))
        sentences.append(_resolved_sentence(case, worst, levels, spans))
    caption = ("vivsim's values over OpenFOAM's window (where every run spans it, else their "
               "last 100 time units) on the default grid, the convergence study's fine grid, "
               "at a smaller time step and with a larger outer radius.")
    methods = ("The fine grid scales n_theta and n_r by 1.5 (vivsim.report.mode.scaled_grid, "
               "r_outer kept); the smaller time step sets fluid.cfl to the run's value; the "
               "larger domain scales r_outer and n_r as the moving-body study's radii do "
               "(vivsim.report.runs_validation.radius_grid). A case is resolved in vivsim when "
               f"every change is within {CODES_AGREEMENT:g} %.")
    return "\n".join([lead(*sentences), ctx.table(t, caption, methods)])


def _resolved_sentence(case: str, worst: float, levels: dict, spans: bool) -> str:
    where = "over OpenFOAM's window" if spans else "over their last 100 time units"
    runs = ", ".join(levels)
    if worst <= CODES_AGREEMENT:
        return (f"On {case}, vivsim's mean C_D, C_L rms and f_L change by at most "
                f"{worst:.2g} % {where} on the {runs} runs, within {CODES_AGREEMENT:g} %: "
                f"vivsim's own values are resolved, so a difference from OpenFOAM larger than "
                f"that lies between the two codes' discretisations, not in vivsim's grid, time "
                f"step or domain.")
    return (f"On {case}, vivsim's values change by up to {worst:.2g} % {where} on the "
            f"{runs} runs, more than {CODES_AGREEMENT:g} %: vivsim's values are not resolved "
            f"there, and part of the difference from OpenFOAM is vivsim's own resolution.")

