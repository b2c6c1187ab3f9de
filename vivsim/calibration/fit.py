"""`vivsim calibrate`: the wake oscillator fitted to vivsim's own Navier-Stokes runs.

Data: a fixed-cylinder run at the user's Re (C_D0, the starting St and C_L0) and a
free-vibration sweep at their m*, Re and dof (y_max/D and f_y/f_n against Ur).

Fit, in two stages:
0. C_L0, St and C_D0 are the fixed cylinder's own lift amplitude, Strouhal number and mean
   drag (`FROM_FIXED_CYLINDER`): the model's wake behind a cylinder held still (or
   controlled to rest) is then the solver's, which is the state a controller drives to;
1. the five coefficients `FITTED` of vivsim.fluid.wake_oscillator (epsilon, A, the stall
   parameter and the two Ur-exponents of the coupling) by least squares on
   log y_max and, weighted by FREQUENCY_WEIGHT, log f_y/f_n (scipy.optimize.least_squares
   from STARTS seeded random starts; the best is kept). This power-law coupling cannot
   follow the steep edges of lock-in (y_max doubles within 0.5 Ur there);
2. with `coupling='table'` (the default), the coupling A at each fitted Ur, solved so
   that the model's y_max equals the Navier-Stokes one there (epsilon and the rest kept
   from stage 1): `fluid.wake.coupling_by_ur`, interpolated in log A between the points.
   It matches the fitted points by construction, so they prove nothing: the test is
   `--holdout` (Navier-Stokes points the fit never sees, e.g. between the fitted ones)
   and the leave-one-out errors (each interior point predicted from a table without it,
   over twice the spacing) that the file records.
Each trial integrates the model's equations for every Ur at once (vivsim.fluid.
wake_response).

Output: a YAML file with the coefficients (what `fluid.wake.calibration` reads), where
they hold (`validity`: the targets' Re and m*, dof and fitted Ur range; vivsim warns
outside it), the targets, the model's response and its errors, the lock-in bands, and
the runs used.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from vivsim.fluid.wake_oscillator.calibration_files import validity_of_targets

#: the coefficients the fit sets (keys of fluid.wake); the others keep their defaults
FITTED = ("epsilon", "A", "stall", "A_exponent", "epsilon_exponent")
#: keys of fluid.wake taken from the fixed-cylinder run: Targets field -> coefficient
FROM_FIXED_CYLINDER = {"cl_amplitude": "cl0", "strouhal": "strouhal", "cd0": "cd0"}
#: bounds of the fit, (low, high); positive ones are fitted in log space
BOUNDS = {"epsilon": (1e-3, 10.0), "A": (0.1, 200.0), "stall": (1e-3, 5.0),
          "A_exponent": (-6.0, 6.0), "epsilon_exponent": (-6.0, 6.0)}  # fmt: skip
SIGNED = {"A_exponent", "epsilon_exponent"}
#: weight of the frequency residuals against the amplitude ones
FREQUENCY_WEIGHT = 0.5
#: random starts of the fit
STARTS = 24
#: each model trial: RESPONSE_TIME s from rest at dt MODEL_DT, the last half analysed
RESPONSE_TIME = 250.0
MODEL_DT = 0.02
#: the couplings `vivsim calibrate --coupling` offers (the first is the default)
COUPLINGS = ("table", "power")
#: bracket of the coupling A in the amplitude-matching solve (stage 2), and its bisections
TABLE_A_RANGE = (0.1, 200.0)
TABLE_BISECTIONS = 48
#: a model point within this fraction of the Navier-Stokes y_max passes; lock-in band
#: edges within this many Ur (issue 16's acceptance)
AMPLITUDE_TOLERANCE = 0.10
BAND_TOLERANCE = 0.5
#: `--refine`: the finest spacing (Ur) refinement may reach
MIN_SPACING = 0.125
#: `--refine`, then: an interval still changing by more than JUMP_CHANGE at MIN_SPACING may
#: hold a jump (a lock-in edge, which no spacing resolves). It is bisected, and so is each
#: half that still changes by more than JUMP_CHANGE, down to EDGE_SPACING: halving a smooth
#: rise about halves its change of log y_max, so it stops within a round or two, while a
#: jump keeps its whole change in one half and ends bracketed EDGE_SPACING wide. The
#: model's own jump then lies within EDGE_SPACING of the solver's.
JUMP_CHANGE = 0.3
EDGE_SPACING = 1 / 128


@dataclass(frozen=True)
class Targets:
    """The Navier-Stokes data a calibration fits (one sweep at one m*, Re and dof)."""

    reynolds: float
    mass_ratio: float
    damping_ratio: float
    dof: tuple[str, ...]
    cd0: float  # fixed cylinder's mean drag
    strouhal: float  # fixed cylinder's St
    cl_amplitude: float  # fixed cylinder's lift amplitude
    ur: tuple[float, ...]
    y_max: tuple[float, ...]
    f_ratio: tuple[float, ...]
    x_amplitude: tuple[float, ...]
    runs: dict = field(default_factory=dict)  # name -> {solver_revision, path}

    @classmethod
    def from_document(cls, doc: dict) -> Targets:
        """The targets a calibration file records (its `targets` section)."""
        t = doc["targets"]
        return cls(**{**t, **{k: tuple(t[k]) for k in ("dof", "ur", "y_max", "f_ratio",
                                                       "x_amplitude")}})  # fmt: skip


def model_response(coefficients: dict, mass_ratio: float, damping_ratio: float, dof,
                   urs, A=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The wake model's y_max/D, x'/D and f_y/f_n at each Ur (free vibration from rest);
    `A`: the coupling at each Ur instead of the coefficients' (stage 2 of the fit)."""
    from vivsim.fluid.wake_oscillator import free_response_at
    from vivsim.fluid.wake_oscillator.parameters import WakeOscillatorParameters

    return free_response_at(WakeOscillatorParameters(**coefficients), mass_ratio,
                            damping_ratio, dof, urs, A, RESPONSE_TIME, MODEL_DT)  # fmt: skip


def coupling_table(coefficients: dict, targets: Targets, urs=None, y_max=None) -> dict:
    """Stage 2: the coupling A at each Ur whose model y_max is the Navier-Stokes one,
    by bisection in log A over TABLE_A_RANGE (all points at once; a target out of reach
    gets the bracket's nearer end). Returns fluid.wake.coupling_by_ur: {ur, A}."""
    urs = np.asarray(targets.ur if urs is None else urs, dtype=float)
    goal = np.asarray(targets.y_max if y_max is None else y_max, dtype=float)
    base = {k: v for k, v in coefficients.items() if k != "coupling_by_ur"}
    low = np.full(urs.size, math.log(TABLE_A_RANGE[0]))
    high = np.full(urs.size, math.log(TABLE_A_RANGE[1]))
    args = (targets.mass_ratio, targets.damping_ratio, targets.dof, urs)
    rising = model_response(base, *args, A=np.exp(high))[0] >= model_response(
        base, *args, A=np.exp(low))[0]  # y_max grows with A (the usual case) or falls
    for _ in range(TABLE_BISECTIONS):
        mid = 0.5 * (low + high)
        y = np.nan_to_num(model_response(base, *args, A=np.exp(mid))[0], nan=np.inf)
        up = (y < goal) == rising  # the target lies above mid
        low, high = np.where(up, mid, low), np.where(up, high, mid)
    return {"ur": urs.tolist(), "A": np.exp(0.5 * (low + high)).tolist()}


def leave_one_out(coefficients: dict, targets: Targets) -> dict | None:
    """Each interior point of the coupling table predicted from the table without it."""
    table = coefficients.get("coupling_by_ur")
    if not table or len(table["ur"]) < 3:
        return None
    urs, errors, ys = [], [], []
    for i in range(1, len(table["ur"]) - 1):
        rest = {k: [v for j, v in enumerate(table[k]) if j != i] for k in ("ur", "A")}
        u = table["ur"][i]
        y = model_response({**coefficients, "coupling_by_ur": rest}, targets.mass_ratio,
                           targets.damping_ratio, targets.dof, [u])[0][0]  # fmt: skip
        y_ns = targets.y_max[list(targets.ur).index(u)]
        urs.append(u)
        ys.append(float(y))
        errors.append(float(y / y_ns - 1))
    return {"ur": urs, "y_max": ys, "error": errors,
            "max_abs_error": float(np.nanmax(np.abs(errors)))}  # fmt: skip


def _coefficients(vector, targets: Targets) -> dict:
    fitted = {name: float(v if name in SIGNED else math.exp(v)) for name, v in zip(FITTED, vector)}
    return {**fitted, **{key: float(getattr(targets, field))
                         for field, key in FROM_FIXED_CYLINDER.items()}}  # fmt: skip


def _residuals(vector, targets: Targets) -> np.ndarray:
    coefficients = _coefficients(vector, targets)
    y, _, f = model_response(coefficients, targets.mass_ratio, targets.damping_ratio,
                             targets.dof, targets.ur)  # fmt: skip
    floor = 1e-6  # a diverged or silent trial is a large, finite residual
    ry = np.log(np.maximum(np.nan_to_num(y, nan=floor), floor) / np.asarray(targets.y_max))
    rf = np.log(np.maximum(np.nan_to_num(f, nan=floor), floor) / np.asarray(targets.f_ratio))
    return np.concatenate([ry, FREQUENCY_WEIGHT * rf])


def fit(targets: Targets, starts: int = STARTS, seed: int = 0, coupling: str = COUPLINGS[0]
        ) -> dict:  # fmt: skip
    """The fitted coefficients (FITTED plus cd0 from the fixed cylinder, and with
    coupling='table' the amplitude-matched coupling_by_ur)."""
    if coupling not in COUPLINGS:
        raise ValueError(f"coupling must be one of {COUPLINGS}, got {coupling!r}")
    coefficients = _fit_power_law(targets, starts, seed)
    if coupling == "table":
        coefficients["coupling_by_ur"] = coupling_table(coefficients, targets)
    return coefficients


def _fit_power_law(targets: Targets, starts: int, seed: int) -> dict:
    """Stage 1 (module docstring)."""
    from scipy.optimize import least_squares

    if len(targets.ur) < 3:
        raise ValueError("a calibration needs at least 3 reduced velocities")
    low = np.array([BOUNDS[n][0] if n in SIGNED else math.log(BOUNDS[n][0]) for n in FITTED])
    high = np.array([BOUNDS[n][1] if n in SIGNED else math.log(BOUNDS[n][1]) for n in FITTED])
    # the first start is Facchinetti's epsilon, A and gamma with constant coupling
    first = {"epsilon": 0.3, "A": 12.0, "stall": 0.8, "A_exponent": 0.0,
             "epsilon_exponent": 0.0}  # fmt: skip
    x0 = [np.clip([first[n] if n in SIGNED else math.log(first[n]) for n in FITTED], low, high)]
    rng = np.random.default_rng(seed)
    x0 += [rng.uniform(low, high) for _ in range(starts - 1)]
    best = None
    for start in x0:
        r = least_squares(_residuals, start, bounds=(low, high), args=(targets,),
                          diff_step=1e-4, max_nfev=200)  # fmt: skip
        if best is None or r.cost < best.cost:
            best = r
    return _coefficients(best.x, targets)


def _neighbour_changes(urs, y_max) -> tuple[np.ndarray, np.ndarray]:
    """Ur in increasing order and the relative change of y_max between neighbours (relative
    to the smaller of the two)."""
    order = np.argsort(urs)
    u, y = np.asarray(urs, dtype=float)[order], np.asarray(y_max, dtype=float)[order]
    return u, np.exp(np.abs(np.log(y[1:] / y[:-1]))) - 1


def refinement_points(urs, y_max, tolerance: float, min_spacing: float = MIN_SPACING
                      ) -> list[float]:  # fmt: skip
    """Where the Navier-Stokes sweep is too coarse for the table to follow it: the
    midpoints of neighbouring Ur whose y_max differ by more than `tolerance` (a table
    interpolated between two such points cannot be trusted to `tolerance` in between), as
    long as the halves stay at least `min_spacing` wide."""
    u, change = _neighbour_changes(urs, y_max)
    wide = np.diff(u) / 2 >= min_spacing - 1e-9
    return [round(float(m), 10) for m in (0.5 * (u[1:] + u[:-1]))[(change > tolerance) & wide]]


def unresolved_intervals(urs, y_max, tolerance: float, min_spacing: float = MIN_SPACING
                         ) -> list[tuple[float, float, float]]:  # fmt: skip
    """Where refinement stopped at `min_spacing` with neighbours still differing by more
    than `tolerance`: (Ur low, Ur high, relative change), the places to distrust most."""
    u, change = _neighbour_changes(urs, y_max)
    return [(float(a), float(b), float(c)) for a, b, c in zip(u, u[1:], change)
            if c > tolerance and (b - a) / 2 < min_spacing - 1e-9]  # fmt: skip


def jump_candidates(urs, y_max, min_spacing: float = MIN_SPACING
                    ) -> list[tuple[float, float]]:  # fmt: skip
    """Intervals (Ur low, Ur high) that refinement left at `min_spacing` and whose y_max
    still changes by more than JUMP_CHANGE: where a jump may hide (locate_jump)."""
    u, change = _neighbour_changes(urs, y_max)
    return [(float(a), float(b)) for a, b, c in zip(u, u[1:], change)
            if c > JUMP_CHANGE and (b - a) / 2 < min_spacing - 1e-9]  # fmt: skip


def steep_halves(urs, y_max) -> list[tuple[float, float]]:
    """Of an interval's ends and midpoint (Ur and y_max, three each, in order), the halves
    whose y_max still changes by more than JUMP_CHANGE (locate_jumps bisects them on)."""
    u, change = _neighbour_changes(urs, y_max)
    return [(float(a), float(b)) for a, b, c in zip(u, u[1:], change) if c > JUMP_CHANGE]


def lock_in_band(urs, y_max) -> tuple[float, float]:
    """The Ur range where y_max is at least half its peak, edges interpolated linearly."""
    u, y = np.asarray(urs, dtype=float), np.asarray(y_max, dtype=float)
    half = 0.5 * np.nanmax(y)
    above = np.flatnonzero(y >= half)
    i, j = above[0], above[-1]
    lo = u[i] if i == 0 else u[i - 1] + (half - y[i - 1]) / (y[i] - y[i - 1]) * (u[i] - u[i - 1])
    hi = u[j] if j == len(u) - 1 else u[j] + (y[j] - half) / (y[j] - y[j + 1]) * (u[j + 1] - u[j])
    return float(lo), float(hi)


def evaluate(coefficients: dict, targets: Targets, urs=None, y_ns=None) -> dict:
    """The model against Navier-Stokes values at `urs` (default: the fit's own points)."""
    urs = targets.ur if urs is None else urs
    y_ns = np.asarray(targets.y_max if y_ns is None else y_ns, dtype=float)
    y, x, f = model_response(coefficients, targets.mass_ratio, targets.damping_ratio,
                             targets.dof, urs)  # fmt: skip
    error = y / y_ns - 1
    return {"ur": [float(u) for u in urs], "y_max": y.tolist(), "x_amplitude": x.tolist(),
            "f_ratio": f.tolist(), "error": error.tolist(),
            "max_abs_error": float(np.nanmax(np.abs(error))),
            "within_tolerance": bool(np.all(np.abs(error) <= AMPLITUDE_TOLERANCE))}  # fmt: skip


def band_check(coefficients: dict, targets: Targets, urs_ns, y_ns) -> dict:
    """Lock-in bands of the model (on a 0.05-Ur grid) and of the Navier-Stokes points."""
    fine = np.arange(min(urs_ns), max(urs_ns) + 1e-9, 0.05)
    y, _, _ = model_response(coefficients, targets.mass_ratio, targets.damping_ratio,
                             targets.dof, fine)  # fmt: skip
    model, ns = lock_in_band(fine, y), lock_in_band(urs_ns, y_ns)
    ok = abs(model[0] - ns[0]) <= BAND_TOLERANCE and abs(model[1] - ns[1]) <= BAND_TOLERANCE
    return {"navier_stokes": list(ns), "model": list(model), "within_tolerance": bool(ok),
            "model_curve": {"ur": fine.tolist(), "y_max": y.tolist()}}  # fmt: skip


def document(coefficients: dict, targets: Targets, holdout: dict | None, provenance: dict) -> dict:
    """The calibration file's content."""
    fitted = evaluate(coefficients, targets)
    urs, ys = list(targets.ur), list(targets.y_max)
    if holdout:
        checked = evaluate(coefficients, targets, holdout["ur"], holdout["y_max"])
        checked["navier_stokes_y_max"] = list(holdout["y_max"])
        pairs = sorted(zip([*urs, *holdout["ur"]], [*ys, *holdout["y_max"]]))
        urs, ys = [p[0] for p in pairs], [p[1] for p in pairs]
    else:
        checked = None
    band = band_check(coefficients, targets, urs, ys)
    curve = band.pop("model_curve")
    cross = leave_one_out(coefficients, targets)
    recorded = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(targets).items()}
    return {
        "format": 1,
        "description": f"wake-oscillator calibration, Re {targets.reynolds:g}, "
        f"m* = {targets.mass_ratio:g}, dof [{', '.join(targets.dof)}]",
        "validity": validity_of_targets(recorded),
        "coefficients": coefficients,
        "targets": recorded,
        "fit": fitted,
        "holdout": checked,
        "leave_one_out": cross,
        "lock_in": band,
        "model_curve": curve,
        "provenance": provenance,
    }
