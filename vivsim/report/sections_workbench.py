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
from vivsim.calibration.runs import jumps, plot_calibration, unresolved
from vivsim.fluid.wake_oscillator.calibration_files import read_calibration
from vivsim.report.context import Context
from vivsim.report.tables import Table

CALIBRATION = "paper-re150"


def section14(ctx: Context) -> str:
    out = []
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
    caption = _caption(doc, targets, urs, y_ns, y_cal, cv, fitted)
    out.append(ctx.table(t, caption))
    path = plot_calibration(doc, ctx.figure_path("fig14_calibration"))
    out.append(ctx.figure(path, "Calibrated wake oscillator", "y_max/D against Ur: "
                          "Navier-Stokes (filled: fitted, open: hold-out), the calibrated "
                          "model and Facchinetti et al.'s coefficients."))  # fmt: skip
    return "\n".join(out)


def _caption(doc: dict, targets: Targets, urs, y_ns, y_cal, cv: dict, fitted: set) -> str:
    """Table 14's caption: the method, and what the numbers it cites say."""
    band = band_check(doc["coefficients"], targets, urs, y_ns)
    held = [abs(yc / yn - 1) for u, yn, yc in zip(urs, y_ns, y_cal) if u not in fitted]
    n_ok = sum(abs(yc / yn - 1) <= AMPLITUDE_TOLERANCE for yn, yc in zip(y_ns, y_cal))
    table = doc["coefficients"].get("coupling_by_ur")
    method = (
        "the coupling A solved at each fitted point so that the model's y_max equals the "
        "solver's there (fluid.wake.coupling_by_ur, interpolated in log A), so the fitted "
        "points agree by construction and prove nothing: the hold-out points (run, never "
        "fitted) and the leave-one-out errors (each interior fitted point predicted from "
        "the table without it, over twice the spacing) are the test. "
        if table else "")
    refined, refinement = doc["provenance"].get("refinement"), ""
    if refined and refined["added_ur"]:
        refinement = (f"The sweep was refined (`--refine {refined['tolerance']:g}`) where "
                   f"neighbouring Navier-Stokes y_max differed by more than "
                   f"{100 * refined['tolerance']:g} %, down to {refined['min_spacing']:g} Ur "
                   f"apart{', and closer at the jumps it left (below)' if jumps(doc) else ''}"
                   ": Ur "
                   f"{', '.join(f'{u:g}' for u in sorted(refined['added_ur']))} "
                   "were added to the fit. ")  # fmt: skip
        gaps = unresolved(doc)
        refinement += (f"At that spacing y_max still changes by more than "
                       f"{100 * refined['tolerance']:g} % in {len(gaps)} intervals ("
                       + ", ".join(f"Ur {a:g}-{b:g}: {100 * c:.0f} %" for a, b, c in gaps)
                       + "), where the model is least certain. ") if gaps else ""  # fmt: skip
        located = jumps(doc)
        refinement += (f"Intervals changing by more than {100 * JUMP_CHANGE:g} % there, and "
                       "their halves that still did, were then bisected down to "
                       f"{refined['edge_spacing']:g} Ur; jumps located: "
                       + ", ".join(f"Ur {a:g}-{b:g} ({100 * c:.0f} %)" for a, b, c in located)
                       + "; only inside such a bracket can the model's jump and the solver's "
                       "lie on different sides of a point. ") if located else ""  # fmt: skip
    cv_max = f"largest leave-one-out error {100 * cv['max_abs_error']:.1f} %" if table and \
        cv.get("max_abs_error") is not None else ""  # fmt: skip
    caption = (
        f"{doc['description']}; coefficients fitted by `vivsim calibrate` to the fitted "
        f"points (y_max/D and f_y/f_n), {method or 'the hold-out points run but not fitted. '}"
        f"{refinement}"
        f"{n_ok} of {len(urs)} points lie within {100 * AMPLITUDE_TOLERANCE:g} % "
        + (f"(largest hold-out error {100 * max(held):.1f} %"
           + (f"; {cv_max}" if cv_max else "") + "). " if held else ". ")
        + f"Lock-in band (y_max at least half its peak): model Ur {band['model'][0]:.2f}-"
        f"{band['model'][1]:.2f}, Navier-Stokes {band['navier_stokes'][0]:.2f}-"
        f"{band['navier_stokes'][1]:.2f}: "
        + ("both edges within" if band["within_tolerance"] else "an edge is more than")
        + f" {BAND_TOLERANCE:g} Ur. Coefficients: "
        + ", ".join(f"{k} {v:.4g}" for k, v in doc["coefficients"].items()
                    if k != "coupling_by_ur")
        + (f"; A from coupling_by_ur at {len(table['ur'])} Ur, {min(table['A']):.3g}-"
           f"{max(table['A']):.3g}" if table else "")
        + ". Navier-Stokes runs of solver revision(s) "
        + ", ".join(sorted({r['solver_revision'] for r in targets.runs.values()})) + "."
    )  # fmt: skip
    return caption
