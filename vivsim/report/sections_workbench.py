"""Report section 14: the calibrated wake oscillator against vivsim's Navier-Stokes sweep.

It reads the packaged calibration (vivsim/data/calibrations/paper-re150.yaml, written by
`vivsim calibrate`) and recomputes the model's response from its coefficients; the
Navier-Stokes values are the ones the file records (fitted and hold-out points).
"""

from __future__ import annotations

import numpy as np

from vivsim.calibration.fit import (
    AMPLITUDE_TOLERANCE,
    BAND_TOLERANCE,
    JUMP_CHANGE,
    Targets,
    band_check,
    model_response,
)
from vivsim.calibration.runs import jumps, unresolved
from vivsim.fluid.wake_oscillator.calibration_files import read_calibration
from vivsim.report import figures
from vivsim.report.context import Context
from vivsim.report.prose import lead
from vivsim.report.tables import Table

CALIBRATION = "paper-re150"


def section14(ctx: Context) -> str:
    doc = read_calibration(CALIBRATION)
    targets = Targets.from_document(doc)
    hold = doc.get("holdout") or {"ur": [], "navier_stokes_y_max": []}
    urs = np.array([*targets.ur, *hold["ur"]])
    y_ns = np.array([*targets.y_max, *hold["navier_stokes_y_max"]])
    order = np.argsort(urs)
    urs, y_ns = urs[order], y_ns[order]
    fitted = set(targets.ur)
    y_cal, _, _ = model_response(doc["coefficients"], targets.mass_ratio,
                                     targets.damping_ratio, targets.dof, urs)  # fmt: skip
    y_old, _, _ = model_response({"cd0": targets.cd0}, targets.mass_ratio,
                                 targets.damping_ratio, targets.dof, urs)  # fmt: skip
    cv = doc.get("leave_one_out") or {"ur": [], "error": []}
    left_out = dict(zip(cv["ur"], cv["error"]))
    t = Table("table14_calibration", "Wake oscillator against the Navier-Stokes sweep",
              {"ur": "Ur", "use": "point", "y_ns": "y_max/D Navier-Stokes",
               "y_cal": "y_max/D calibrated", "err_cal": "error calibrated (%)",
               "status": f"within {100 * AMPLITUDE_TOLERANCE:g} %",
               "err_cv": "error left out (%)", "y_old": "y_max/D Facchinetti et al.",
               "err_old": "error Facchinetti (%)"})  # fmt: skip
    for u, yn, yc, yo in zip(urs, y_ns, y_cal, y_old):
        err = 100 * (yc / yn - 1)
        t.add(ur=u, use="fitted" if u in fitted else "hold-out", y_ns=yn, y_cal=yc,
              err_cal=err, status="yes" if abs(err) <= 100 * AMPLITUDE_TOLERANCE else "no",
              err_cv=100 * left_out[u] if u in left_out else None,
              y_old=yo, err_old=100 * (yo / yn - 1))  # fmt: skip
    opening = lead(*_claims(doc, targets, urs, y_ns, y_cal, fitted))
    table = ctx.table(t, _caption(doc), _methods(doc, targets))
    path = figures.calibration(doc, ctx.figure_path("fig14_calibration"))
    figure = ctx.figure(path, "Calibrated wake oscillator", "y_max/D against Ur: "
                        "Navier-Stokes (filled: fitted, open: hold-out), the calibrated model "
                        "and Facchinetti et al.'s coefficients.")  # fmt: skip
    return "\n".join([opening, table, figure])


def _claims(doc: dict, targets: Targets, urs, y_ns, y_cal, fitted: set) -> list[str]:
    """Section 14's opening: the points within tolerance, the lock-in band, where the model
    is least certain; each decided by the numbers it cites."""
    band = band_check(doc["coefficients"], targets, urs, y_ns)
    held = [abs(yc / yn - 1) for u, yn, yc in zip(urs, y_ns, y_cal) if u not in fitted]
    n_ok = sum(abs(yc / yn - 1) <= AMPLITUDE_TOLERANCE for yn, yc in zip(y_ns, y_cal))
    cv = doc.get("leave_one_out") or {}
    errors = ([f"largest hold-out error {100 * max(held):.1f} %"] if held else []) + (
        [f"largest leave-one-out error {100 * cv['max_abs_error']:.1f} %"]
        if doc["coefficients"].get("coupling_by_ur") and cv.get("max_abs_error") is not None
        else [])  # fmt: skip
    claims = [
        f"{n_ok} of {len(urs)} points lie within {100 * AMPLITUDE_TOLERANCE:g} % of the "
        f"Navier-Stokes y_max" + (f" ({'; '.join(errors)})" if errors else "") + ".",
        f"Lock-in band (y_max at least half its peak): model Ur {band['model'][0]:.2f}-"
        f"{band['model'][1]:.2f}, Navier-Stokes {band['navier_stokes'][0]:.2f}-"
        f"{band['navier_stokes'][1]:.2f}: "
        + ("both edges within" if band["within_tolerance"] else "an edge is more than")
        + f" {BAND_TOLERANCE:g} Ur.",
    ]
    refined = doc["provenance"].get("refinement")
    gaps, located = (unresolved(doc), jumps(doc)) if refined else ([], [])
    if gaps or located:
        claims.append(
            f"Between neighbouring points of the refined sweep y_max still changes by more "
            f"than {100 * refined['tolerance']:g} % in {len(gaps)} intervals, where the model "
            f"is least certain"
            + ("; jumps located at " + ", ".join(f"Ur {a:g}-{b:g} ({100 * c:.0f} %)"
                                                 for a, b, c in located) if located else "")
            + ".")  # fmt: skip
    return claims


def _caption(doc: dict) -> str:
    """Table 14's caption: what is fitted and what tests it."""
    test = ("The fitted points agree by construction (the coupling A is solved at each), so "
            "the hold-out points and the leave-one-out errors are the test."
            if doc["coefficients"].get("coupling_by_ur") else
            "The hold-out points were run but not fitted.")  # fmt: skip
    what = doc["description"]
    return (f"{what[:1].upper()}{what[1:]}: coefficients fitted by `vivsim calibrate` to "
            f"y_max/D and f_y/f_n at the fitted points. {test}")


def _methods(doc: dict, targets: Targets) -> str:
    """Table 14's Methods: the fit, the refinement log, the coefficients, the revisions."""
    table = doc["coefficients"].get("coupling_by_ur")
    method = (
        "The coupling A is solved at each fitted point so that the model's y_max equals the "
        "solver's there (fluid.wake.coupling_by_ur, interpolated in log A), so the fitted "
        "points agree by construction and prove nothing: the hold-out points (run, never "
        "fitted) and the leave-one-out errors (each interior fitted point predicted from "
        "the table without it, over twice the spacing) are the test. "
        if table else "The hold-out points were run but not fitted. ")
    coefficients = ", ".join(f"{k} {v:.4g}" for k, v in doc["coefficients"].items()
                             if k != "coupling_by_ur")  # fmt: skip
    if table:
        coefficients += (f"; A from coupling_by_ur at {len(table['ur'])} Ur, "
                         f"{min(table['A']):.3g}-{max(table['A']):.3g}")
    revisions = ", ".join(sorted({r["solver_revision"] for r in targets.runs.values()}))
    return (f"{method}{_refinement(doc)}A point is 'within' when its error is at most "
            f"{100 * AMPLITUDE_TOLERANCE:g} %; the lock-in band's edges agree when within "
            f"{BAND_TOLERANCE:g} Ur. Coefficients: {coefficients}. Navier-Stokes runs of "
            f"solver revision(s) {revisions}.")


def _refinement(doc: dict) -> str:
    """The refinement log of a calibration made with --refine ('' otherwise)."""
    refined = doc["provenance"].get("refinement")
    if not (refined and refined["added_ur"]):
        return ""
    text = (f"The sweep was refined (`--refine {refined['tolerance']:g}`) where neighbouring "
            f"Navier-Stokes y_max differed by more than {100 * refined['tolerance']:g} %, down "
            f"to {refined['min_spacing']:g} Ur apart"
            f"{', and closer at the jumps it left (below)' if jumps(doc) else ''}: Ur "
            f"{', '.join(f'{u:g}' for u in sorted(refined['added_ur']))} were added to the "
            f"fit. ")  # fmt: skip
    gaps = unresolved(doc)
    if gaps:
        text += (f"At that spacing y_max still changes by more than "
                 f"{100 * refined['tolerance']:g} % in {len(gaps)} intervals ("
                 + ", ".join(f"Ur {a:g}-{b:g}: {100 * c:.0f} %" for a, b, c in gaps)
                 + "), where the model is least certain. ")  # fmt: skip
    located = jumps(doc)
    if located:
        text += (f"Intervals changing by more than {100 * JUMP_CHANGE:g} % there, and their "
                 f"halves that still did, were then bisected down to "
                 f"{refined['edge_spacing']:g} Ur; jumps located: "
                 + ", ".join(f"Ur {a:g}-{b:g} ({100 * c:.0f} %)" for a, b, c in located)
                 + "; only inside such a bracket can the model's jump and the solver's lie on "
                 "different sides of a point. ")  # fmt: skip
    return text
