"""The Navier-Stokes runs behind `vivsim calibrate`, its file and its figure.

The fixed cylinder is the packaged `fixed-re150` (or `--fixed`), the sweep the packaged
`validation-sweep-base` (or `--base`), both with the user's Re (and the sweep with their
m* and dof). Runs go to one folder; a completed run of the same scenario and solver is
reused (as in `vivsim sweep`), and with `reuse_any_revision` one of an older solver
revision too (its revision is recorded in the calibration file).
"""

from __future__ import annotations

import datetime
import math
import os
from pathlib import Path

import numpy as np
import yaml

from vivsim._version import __version__
from vivsim.calibration.fit import COUPLINGS, Targets
from vivsim.common.errors import OutputError, ScenarioError
from vivsim.common.paths import check_file, check_folder


def plan(fixed, base, reynolds: float | None, mass_ratio: float | None, dof, end):
    """(fixed-cylinder scenario, sweep base) with the user's overrides applied."""
    from vivsim.scenario import with_overrides
    from vivsim.simulation.runner import with_end

    changes = {} if reynolds is None else {"flow.reynolds": float(reynolds)}
    fixed = with_end(with_overrides(fixed, **changes), end)
    if reynolds is not None:
        fixed = with_overrides(fixed, name=f"{fixed.scenario.name}-re{reynolds:g}")
    sweep_changes = dict(changes)
    if mass_ratio is not None:
        sweep_changes.update({"structure.mass_ratio": float(mass_ratio), "structure.mass": None})
    if dof is not None:
        sweep_changes["structure.dof"] = list(dof)
    base = with_end(with_overrides(base, **sweep_changes), end)
    if not base.scenario.structure.dof:
        raise ScenarioError("calibrate: the sweep base has dof: [] (a fixed cylinder)")
    if fixed.scenario.structure.dof:
        raise ScenarioError("calibrate: --fixed must be a fixed cylinder (structure.dof: [])")
    return fixed, base


def run_all(loaded: list, runs_dir: Path, jobs, reuse_any_revision: bool, progress=None):
    """Each scenario's PointResult, in order; reused where a completed result exists."""
    from vivsim.batch import sweep as sw
    from vivsim.simulation.runner import completed_summary

    runs_dir = sw.prepare_out_dir(runs_dir)
    results, todo = [None] * len(loaded), []
    for i, item in enumerate(loaded):
        path = runs_dir / f"{item.scenario.name}.h5"
        old = completed_summary(path, item, any_revision=True) if reuse_any_revision else None
        if old is None:
            todo.append(i)
        else:
            results[i] = sw.PointResult(item.scenario.name, str(path), True, old, reused=True)
    reused = len(loaded) - len(todo)
    if progress:  # reused runs count as done, so the count is right from the start
        getattr(progress, "skip", lambda count: None)(reused)
        progress(reused, len(loaded))
    step = (lambda d, n: progress(reused + d, reused + n)) if progress else None
    ran = []
    if todo:
        ran = sw.run_many([loaded[i] for i in todo], runs_dir, jobs=jobs, progress=step)
    for i, r in zip(todo, ran):
        results[i] = r
    failed = [r for r in results if not r.ok]
    if failed:
        raise OutputError(f"calibrate: run {failed[0].name} failed: {failed[0].error[:200]}")
    return results


def revision_of(path: str) -> str:
    from vivsim.output import result_file as io

    return str(io.Result(Path(path)).attrs.get("solver_revision", "?"))


def targets_from(fixed_result, point_results, base, urs) -> Targets:
    """The fit's targets from the runs' summaries."""
    from vivsim.scenario import derive

    s, d = base.scenario, derive(base.scenario)
    fs = fixed_result.summary
    rows = [r.summary for r in point_results]
    runs = {r.name: {"path": r.path, "solver_revision": revision_of(r.path)}
            for r in [fixed_result, *point_results]}  # fmt: skip
    return Targets(
        reynolds=s.flow.reynolds, mass_ratio=d.mass_ratio, damping_ratio=s.structure.damping_ratio,
        dof=tuple(s.structure.dof), cd0=float(fs["cd_mean"]), strouhal=float(fs["strouhal"]),
        cl_amplitude=float(fs["cl_amplitude"]), ur=tuple(float(u) for u in urs),
        y_max=tuple(float(r["y_max"]) for r in rows),
        f_ratio=tuple(float(r.get("f_y_over_f_n", r.get("f_y/f_n"))) for r in rows),
        x_amplitude=tuple(float(r["x_amplitude"]) for r in rows), runs=runs,
    )  # fmt: skip


def fit_provenance(command: str, wall_s: float) -> dict:
    from vivsim.simulation.runner import solver_revision

    return {"vivsim_version": __version__, "solver_revision": solver_revision(),
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "command": command, "fit_wall_time_s": round(wall_s, 1)}  # fmt: skip


def _plain(value):
    """YAML-safe: numpy scalars and arrays as Python numbers and lists."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_calibration(path: Path, doc: dict, force: bool) -> Path:
    """Write the file atomically; an existing one only with force."""
    if path.exists() and not force:
        raise ScenarioError(f"--out: {path} exists; nothing was written (--force replaces it)")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".partial")
    header = "# vivsim wake-oscillator calibration (vivsim calibrate); fluid.wake.calibration\n"
    try:
        tmp.write_text(header + yaml.safe_dump(_plain(doc), sort_keys=False), encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror}") from None
    return path


def plot_calibration(doc: dict, path: Path, label: str = "") -> Path:
    """y_max/D against Ur of a calibration: the Navier-Stokes points (filled: fitted; open
    and larger: hold-out, so that a hold-out point beside a fitted one still shows) and the
    model with and without its coefficients. `label`: a tag drawn on the figure (the
    report's quick mode)."""
    from vivsim.calibration.fit import model_response
    from vivsim.post.style import figure, legend_below, save, styled

    t, curve = doc["targets"], doc["model_curve"]
    y0, _, _ = model_response({"cd0": t["cd0"]}, t["mass_ratio"], t["damping_ratio"],
                              t["dof"], curve["ur"])  # fmt: skip
    with styled():
        fig, ax = figure(3.0)
        ax.plot(t["ur"], t["y_max"], "ko", ms=3, label="Navier-Stokes (fitted)")
        if doc.get("holdout"):
            h = doc["holdout"]
            ax.plot(h["ur"], h["navier_stokes_y_max"], "ks", mfc="none", ms=6,
                    label="Navier-Stokes (hold-out)")  # fmt: skip
        ax.plot(curve["ur"], curve["y_max"], "b-", label="wake model, calibrated")
        ax.plot(curve["ur"], y0, "r--", label="wake model, Facchinetti et al. (2004)")
        ax.set(xlabel="reduced velocity Ur", ylabel="y_max / D",
               title=f"Re {t['reynolds']:g}, m* = {t['mass_ratio']:.3g}, {len(t['dof'])}-DOF")
        ax.grid(True)
        legend_below(fig, ncols=1)
        return save(fig, path, label)


#: the fit's fewest fitted reduced velocities (vivsim.calibration.fit: five coefficients,
#: fitted on y_max and f_y/f_n at each)
MIN_FITTED = 3


def reduced_velocities(ur: str, holdout: str | None, coupling: str, runs_dir: Path, out: Path,
                       force: bool) -> tuple[list[float], list[float]]:  # fmt: skip
    """`calibrate`'s fitted and hold-out Ur from --ur and --holdout, every argument checked
    (check_coupling, check_arguments) before any run."""
    from vivsim.batch.sweep import parse_range

    check_coupling(coupling)
    urs = parse_range(ur, default_step=1.0)
    held = parse_range(holdout, 1.0, "--holdout") if holdout else []
    check_arguments(urs, held, runs_dir, out, force)
    return urs, held


def check_arguments(urs, holdout_urs, runs_dir: Path, out: Path, force: bool) -> None:
    """ScenarioError (exit 2), before any run, for every argument that can be checked:
    too few fitted points, a hold-out that is also fitted, --runs or --out in the way."""
    if len(urs) < MIN_FITTED:
        raise ScenarioError(f"--ur: {len(urs)} reduced velocit{'y' if len(urs) == 1 else 'ies'}"
                            f" given, which is not allowed: the fit needs at least "
                            f"{MIN_FITTED}")  # fmt: skip
    clash = sorted(set(urs) & set(holdout_urs))
    if clash:
        raise ScenarioError(f"--holdout: Ur {clash[0]:g} is also fitted (--ur); use other values")
    check_folder(runs_dir, "--runs", "the runs go into")
    check_file(out, "--out", (".yaml", ".yml"))
    if Path(out).exists() and not force:
        raise ScenarioError(f"--out: {out} exists; nothing was run (--force replaces it)")


def calibrate(fixed, base, urs, holdout_urs, runs_dir: Path, out: Path, *, jobs=None,
              reuse_any_revision=False, force=False, starts=None, coupling=COUPLINGS[0],
              refine=None, min_spacing=None, edge_spacing=None, command="", progress=None,
              log=None) -> dict:  # fmt: skip
    """Run (or reuse) the Navier-Stokes runs, refine the sweep where it is steep (`refine`,
    a tolerance; `refine_sweep`) and bisect the jumps it leaves (`locate_jumps`, to
    `edge_spacing`), fit, write `out` and its figure; the doc."""
    import time

    from vivsim.batch import sweep as sw
    from vivsim.calibration.fit import EDGE_SPACING, MIN_SPACING, STARTS, document, fit

    check_arguments(urs, holdout_urs, runs_dir, out, force)  # before hours of runs
    points = sw.sweep_points(base, [*urs, *holdout_urs])
    results = run_all([fixed, *points], runs_dir, jobs, reuse_any_revision, progress)
    fixed_result = results[0]
    fitted = dict(zip(urs, results[1:1 + len(urs)]))
    held = dict(zip(holdout_urs, results[1 + len(urs):]))
    added, jumps, min_spacing = [], [], min_spacing or MIN_SPACING
    edge_spacing = edge_spacing or EDGE_SPACING
    if refine is not None:
        more = {"jobs": jobs, "reuse_any_revision": reuse_any_revision, "progress": progress}
        added = refine_sweep(fitted, held, base, runs_dir, refine, min_spacing,
                             done=len(results), **more)  # fmt: skip
        bisected, jumps = locate_jumps(fitted, held, base, runs_dir, min_spacing,
                                       edge_spacing, done=len(results) + len(added), **more)
        added += bisected
    urs = sorted(fitted)
    targets = targets_from(fixed_result, [fitted[u] for u in urs], base, urs)
    if log:
        log(f"calibrate: fitting {len(urs)} points ({starts or STARTS} starts of stage 1; "
            "minutes)")  # fmt: skip
    start = time.perf_counter()
    coefficients = fit(targets, starts=starts or STARTS, coupling=coupling)
    holdout = None
    if held:
        hu = sorted(held)
        holdout = {"ur": hu, "y_max": [float(held[u].summary["y_max"]) for u in hu],
                   "runs": {held[u].name: revision_of(held[u].path) for u in hu}}  # fmt: skip
    prov = fit_provenance(command, time.perf_counter() - start)
    if refine is not None:
        prov["refinement"] = {"tolerance": refine, "min_spacing": min_spacing,
                              "added_ur": added, "edge_spacing": edge_spacing,
                              "jumps": [list(j) for j in jumps]}  # fmt: skip
    doc = document(coefficients, targets, holdout, prov)
    write_calibration(out, doc, force)
    plot_calibration(doc, out.with_suffix(".png"))
    return doc


def _add_points(urs, fitted: dict, held: dict, base, runs_dir: Path, jobs, reuse_any_revision,
                progress, done: int) -> int:  # fmt: skip
    """Put the Navier-Stokes points `urs` into `fitted`: a hold-out one is moved (not
    rerun), the others run (or reused) at once. Returns the runs counted done."""
    from vivsim.batch import sweep as sw

    for u in [u for u in urs if u in held]:
        fitted[u] = held.pop(u)
    todo = [u for u in urs if u not in fitted]
    if todo:
        step = (lambda d, n, off=done: progress(off + d, off + n)) if progress else None
        ran = run_all(sw.sweep_points(base, todo), runs_dir, jobs, reuse_any_revision, step)
        fitted.update(zip(todo, ran))
    return done + len(todo)


def refine_sweep(fitted: dict, held: dict, base, runs_dir: Path, tolerance: float,
                 min_spacing: float, *, jobs=None, reuse_any_revision=False, progress=None,
                 done: int = 0) -> list[float]:  # fmt: skip
    """Bisect the sweep where neighbouring amplitudes differ by more than `tolerance`
    (calibration.refinement_points), round by round, until none do or the spacing
    reaches `min_spacing`. `fitted` and `held` ({Ur: PointResult}) are updated in place;
    a hold-out Ur that refinement needs is fitted instead. Returns the Ur added."""
    from vivsim.calibration.fit import refinement_points

    added = []
    while True:
        urs = sorted(fitted)
        new = refinement_points(urs, [fitted[u].summary["y_max"] for u in urs], tolerance,
                                min_spacing)  # fmt: skip
        if not new:
            return added
        done = _add_points(new, fitted, held, base, runs_dir, jobs, reuse_any_revision,
                           progress, done)  # fmt: skip
        added += new


def locate_jumps(fitted: dict, held: dict, base, runs_dir: Path, min_spacing: float,
                 edge_spacing: float, *, jobs=None, reuse_any_revision=False, progress=None,
                 done: int = 0) -> tuple[list[float], list[tuple[float, float, float]]]:
    """Bisect each interval that refinement left with a change over JUMP_CHANGE
    (calibration.jump_candidates), and each half still changing by more than that
    (steep_halves), until the halves are at most `edge_spacing` wide; all brackets'
    midpoints of a round run at once. `fitted`/`held` are updated in place as in
    refine_sweep. Returns the Ur added and the jumps located: the brackets still changing
    by more than JUMP_CHANGE at `edge_spacing` (Ur low, Ur high, relative change)."""
    from vivsim.calibration.fit import jump_candidates, steep_halves

    def y(u):
        return fitted[u].summary["y_max"]

    urs = sorted(fitted)
    brackets = [(a, b) for a, b in jump_candidates(urs, [y(u) for u in urs], min_spacing)
                if b - a > edge_spacing + 1e-12]  # already as narrow as asked: left as is
    added, jumps = [], []
    while brackets:
        mids = [round(0.5 * (a + b), 12) for a, b in brackets]
        done = _add_points(mids, fitted, held, base, runs_dir, jobs, reuse_any_revision,
                           progress, done)  # fmt: skip
        added += mids
        halves = [h for (a, b), m in zip(brackets, mids)
                  for h in steep_halves((a, m, b), (y(a), y(m), y(b)))]  # fmt: skip
        brackets = [h for h in halves if h[1] - h[0] > edge_spacing + 1e-12]
        jumps += [(*h, math.exp(abs(math.log(y(h[1]) / y(h[0])))) - 1)
                  for h in halves if h[1] - h[0] <= edge_spacing + 1e-12]  # fmt: skip
    return added, sorted(jumps)


def check_coupling(coupling: str) -> None:
    """`--coupling` is one of calibration.COUPLINGS (exit 2 otherwise, before any run)."""
    from vivsim.calibration.fit import COUPLINGS

    if coupling not in COUPLINGS:
        raise ScenarioError(f"--coupling: '{coupling}' is not allowed: use "
                            f"{' or '.join(COUPLINGS)}")  # fmt: skip


def fit_summary(doc: dict) -> str:
    """One line: the fit's and the hold-out's largest error, and the lock-in bands."""
    f, h, band = doc["fit"], doc["holdout"], doc["lock_in"]
    cv = doc.get("leave_one_out")
    refined = doc["provenance"].get("refinement")
    return ((f"refined: Ur {', '.join(f'{u:g}' for u in refined['added_ur'])} added"
             + _unresolved_text(doc) + _jumps_text(doc) + "; "
            if refined and refined["added_ur"] else "")
            + f"fit: max |error| of y_max {100 * f['max_abs_error']:.1f} % at the fitted Ur"
            + (f", {100 * h['max_abs_error']:.1f} % at the hold-out Ur" if h else "")
            + (f", {100 * cv['max_abs_error']:.1f} % left out one at a time" if cv else "")
            + f"; lock-in band (y_max >= half its peak) Ur {band['model'][0]:.2f}-"
            f"{band['model'][1]:.2f} against Navier-Stokes {band['navier_stokes'][0]:.2f}-"
            f"{band['navier_stokes'][1]:.2f}")  # fmt: skip


def unresolved(doc: dict) -> list[tuple[float, float, float]]:
    """calibration.unresolved_intervals of a calibration file made with --refine."""
    from vivsim.calibration.fit import unresolved_intervals

    refined, t = doc["provenance"].get("refinement"), doc["targets"]
    if not refined:
        return []
    return unresolved_intervals(t["ur"], t["y_max"], refined["tolerance"],
                                refined["min_spacing"])  # fmt: skip


def _unresolved_text(doc: dict) -> str:
    gaps = unresolved(doc)
    return (f" ({len(gaps)} intervals still change by more than the tolerance at the "
            f"minimum spacing: " + ", ".join(f"Ur {a:g}-{b:g} {100 * c:.0f} %" for a, b, c in gaps)
            + ")") if gaps else ""  # fmt: skip


def jumps(doc: dict) -> list[tuple[float, float, float]]:
    """The jumps in y_max that `--refine` bisected (calibration_runs.locate_jumps): (Ur
    low, Ur high, relative change), each bracket at most the file's edge_spacing wide."""
    refined = doc["provenance"].get("refinement") or {}
    return [tuple(j) for j in refined.get("jumps") or []]


def _jumps_text(doc: dict) -> str:
    jumps_ = jumps(doc)
    return (f"; jumps in y_max located to {doc['provenance']['refinement']['edge_spacing']:g} "
            "Ur: " + ", ".join(f"Ur {a:g}-{b:g} {100 * c:.0f} %" for a, b, c in jumps_)
            ) if jumps_ else ""  # fmt: skip
