"""Numbers the report derives from the runs: grid-convergence order, resampled costs, ...

The run's own metrics (y_max windows, suppression, SSE/MSE/RMSE/MAE, frequencies) are
defined once, in vivsim.post.metrics, and read from each file's /summary; this module only
adds what compares runs with each other or with the paper's sampling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vivsim.post.metrics import (
    cost_metrics,
    dominant_frequency,
    extrema_amplitude,
    saturation_time,
    window,
)

#: the paper's sampling of its cost table (its time step; Ilbeigi et al. 2025, 'Simulation Cost')
PAPER_SAMPLE_INTERVAL = 0.2


#: grid differences below this fraction of the value are round-off (the tables keep 4-6 digits)
ROUND_OFF = 5e-6
#: the solver's formal order in space (tests/test_mms.py: observed 1.9-2.0)
FORMAL_ORDER = 2.0
#: an observed order outside [P_MIN, P_MAX_FACTOR x formal] is not asymptotic
P_MIN, P_MAX_FACTOR = 0.5, 2.0
#: what each flagged kind means (for captions); 'monotone' is the only one with an order
FLAGS = {
    "round-off": f"the three values agree to within {ROUND_OFF:g} of the value (round-off)",
    "unresolved": "a grid difference is at round-off or within the window uncertainty",
    "oscillatory": "the differences change sign (not monotone)",
    "diverging": "the differences grow with refinement (not monotone)",
    "not asymptotic": f"p outside {P_MIN:g}-{P_MAX_FACTOR * FORMAL_ORDER:g} (not asymptotic)",
    "n/a": "a value is missing",
}
#: the fixed cylinder's statistics start once the lift envelope reaches this of its final level
LIFT_SATURATION_LEVEL = 0.99
#: ... and never in the run's first fifth (the impulsive start), as vivsim.post.metrics does
SKIP_FRACTION = 0.2


@dataclass(frozen=True)
class Convergence:
    """Three-grid study of one quantity (fine f1, default f2, coarse f3).

    Only kind 'monotone' has an order, a Richardson value and a GCI; every other kind (FLAGS)
    leaves them NaN, so a table prints 'n/a' and a figure draws no fitted line. raw_order is
    the p a 'not asymptotic' study computed (for diagnostics, not for printing).
    """

    kind: str  # 'monotone' or one of FLAGS
    order: float = math.nan
    extrapolated: float = math.nan
    gci_fine_percent: float = math.nan
    raw_order: float = math.nan

    @property
    def flagged(self) -> bool:
        return self.kind != "monotone"


def observed_order(f1: float, f2: float, f3: float, h1: float, h2: float, h3: float,
                   uncertainty: float = 0.0, formal_order: float = FORMAL_ORDER,
                   iterations: int = 100) -> Convergence:
    """Observed order p, the Richardson value and the fine-grid GCI from three grids, fine
    (1) to coarse (3); `uncertainty`: the values' own (absolute) uncertainty, e.g. a window's.

    Constant ratio r: p = ln((f3 - f2) / (f2 - f1)) / ln r. For r21 != r32 (rounded cell
    counts) the fixed-point form of Celik et al. (2008), J. Fluids Eng. 130, 078001 is used;
    it reduces to the formula above when r21 = r32. GCI_fine = 1.25 |e21 / f1| / (r21^p - 1).
    Flagged instead (no order, no GCI), in this order of tests:
    'round-off' when both differences are below ROUND_OFF of the value; 'unresolved' when one
    is below that or below `uncertainty` (its sign, and so p, is noise); 'oscillatory' or
    'diverging' unless 0 < (f2 - f1) / (f3 - f2) < 1; 'not asymptotic' when p < P_MIN or
    p > P_MAX_FACTOR * formal_order (e.g. p = 14.9 from a nearly zero fine-grid difference).
    """
    values = (f1, f2, f3)
    if not all(math.isfinite(v) for v in values):
        return Convergence("n/a")
    e21, e32 = f2 - f1, f3 - f2
    scale = max(abs(v) for v in values) or 1.0
    if max(abs(e21), abs(e32)) <= ROUND_OFF * scale:
        return Convergence("round-off")
    if min(abs(e21), abs(e32)) <= max(ROUND_OFF * scale, uncertainty):
        return Convergence("unresolved")
    if e21 / e32 < 0:
        return Convergence("oscillatory")
    if abs(e21 / e32) >= 1:
        return Convergence("diverging")
    r21, r32 = h2 / h1, h3 / h2
    p = math.log(e32 / e21) / math.log(r21)
    for _ in range(iterations):  # Celik's q(p) term: zero for r21 = r32
        q = math.log((r21**p - 1) / (r32**p - 1))
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-10:
            break
        p = p_new
    if not P_MIN <= p <= P_MAX_FACTOR * formal_order:
        return Convergence("not asymptotic", raw_order=p)
    extrapolated = (r21**p * f1 - f2) / (r21**p - 1)
    gci = 1.25 * abs(e21 / f1) / (r21**p - 1) * 100 if f1 != 0 else math.nan
    return Convergence("monotone", p, extrapolated, gci, p)


def fixed_cylinder_window(t: np.ndarray, cl: np.ndarray) -> tuple[float, float]:
    """[start, end] of a fixed cylinder's statistics: from the saturation of the lift.

    start: vivsim.post.metrics.saturation_time of C_L (about its mean) at LIFT_SATURATION_LEVEL
    of its final envelope, searched after the first SKIP_FRACTION of the run (the free-
    vibration rule, applied to the lift; the run's /summary uses the whole of [20 %, end]).
    """
    t0 = t[0] + SKIP_FRACTION * (t[-1] - t[0])
    after = t >= t0
    s = cl[after] - cl[after].mean()
    return saturation_time(t[after], s, LIFT_SATURATION_LEVEL), float(t[-1])


def fixed_cylinder_values(ts: dict, start: float, end: float) -> dict:
    """Mean C_D, C_L amplitude and St over [start, end] (vivsim.post.metrics definitions)."""
    w = window(ts["t"], start, end)
    return {"cd_mean": float(np.mean(ts["cd"][w])), "cl_amplitude": extrema_amplitude(ts["cl"][w]),
            "strouhal": dominant_frequency(ts["t"][w], ts["cl"][w])}  # fmt: skip


def saturated_fixed_metrics(ts: dict) -> dict:
    """The fixed cylinder's values over its saturated window, with their window uncertainty.

    {'window': (start, end), 'values': {...}, 'uncertainty': {...}}; the uncertainty of a
    value is |value(window) - value(second half of the window)|, which measures a residual
    drift and the finite number of cycles (for a stationary signal it is about half the
    difference between the two halves).
    """
    start, end = fixed_cylinder_window(ts["t"], ts["cl"])
    values = fixed_cylinder_values(ts, start, end)
    half = fixed_cylinder_values(ts, 0.5 * (start + end), end)
    return {"window": (start, end), "values": values,
            "uncertainty": {k: abs(values[k] - half[k]) for k in values}}  # fmt: skip


def halves_rms(t: np.ndarray, x: np.ndarray, span: tuple[float, float]) -> tuple[float, float]:
    """x's r.m.s. about its mean over each half of span = (a, b), [a, mid) and [mid, b], as
    the OpenFOAM entries' `halves` (validation/openfoam/actuation.py): two that agree say
    the state over the span is developed, two that differ that it still drifts."""
    a, b = span
    mid = 0.5 * (a + b)
    first, second = (t >= a) & (t < mid), (t >= mid) & (t <= b)
    return float(x[first].std()), float(x[second].std())


def grid_spacing(n_theta: int, n_r: int) -> float:
    """Representative cell size h = (cells)^(-1/2), for refinement ratios (2D grid)."""
    return 1.0 / math.sqrt(n_theta * n_r)


def resampled_cost(ts: dict, start: float, interval: float = PAPER_SAMPLE_INTERVAL) -> dict:
    """SSE, MSE, RMSE, MAE of y over [start, end] on samples every `interval` s.

    SSE grows with the number of samples; resampling at the paper's dt = 0.2 s makes it
    comparable with the paper's table. The samples are t = start + k interval (interpolated).
    """
    t, y = ts["t"], ts["y"]
    grid = np.arange(start, t[-1] + 1e-9, interval)
    cost = cost_metrics(np.interp(grid, t, y))
    cost["samples"] = len(grid)
    return cost


def samples_in(ts: dict, start: float) -> int:
    return int(np.count_nonzero(window(ts["t"], start, ts["t"][-1])))


def percent_difference(value: float, reference: float) -> float:
    """100 (value - reference) / reference: the paper's 'Difference (%)' rows."""
    if not (math.isfinite(value) and math.isfinite(reference)) or reference == 0:
        return math.nan
    return 100.0 * (value - reference) / reference


#: two codes 'agree' on a value within this many percent (issue 30's criterion)
CODES_AGREEMENT = 3.0
#: a reference below this in magnitude is compared in absolute terms (its percentage says
#: little), agreeing within NEAR_ZERO_TOLERANCE
NEAR_ZERO = 0.05
NEAR_ZERO_TOLERANCE = 0.01


def codes_agree(mine: float, theirs: float) -> tuple[float, bool]:
    """(percent difference, agreement) of a value against another code's: within
    CODES_AGREEMENT %, or within NEAR_ZERO_TOLERANCE where |theirs| < NEAR_ZERO."""
    d = percent_difference(mine, theirs)
    near_zero = abs(theirs) < NEAR_ZERO and abs(mine - theirs) < NEAR_ZERO_TOLERANCE
    return d, bool(abs(d) <= CODES_AGREEMENT or near_zero)


def reduction_percent(better: float, worse: float) -> float:
    """100 (worse - better) / worse: how much smaller `better` is (the paper's cost table)."""
    return -percent_difference(better, worse)


def suppression_percent(y_controlled: float, y_free: float) -> float:
    """100 (1 - y_max,controlled / y_max,free) against the matching free-vibration run."""
    if not (math.isfinite(y_controlled) and math.isfinite(y_free)) or y_free <= 0:
        return math.nan
    return 100.0 * (1.0 - y_controlled / y_free)


def estimation_error(ts: dict, start: float) -> dict:
    """RMS of Delta_hat - Delta and of Delta from `start` (uncertainty switch-on) to the end."""
    w = window(ts["t"], start, ts["t"][-1])
    err = ts["delta_hat"][w] - ts["delta"][w]
    rms_delta = float(np.sqrt(np.mean(ts["delta"][w] ** 2))) if np.any(w) else math.nan
    rms_err = float(np.sqrt(np.mean(err**2))) if np.any(w) else math.nan
    relative = 100 * rms_err / rms_delta if rms_delta > 0 else math.nan
    return {"rms_error": rms_err, "rms_delta": rms_delta, "relative_percent": relative}


def weight_drift(t: np.ndarray, w_hat: np.ndarray, start: float, tail: float = 0.2) -> dict:
    """Convergence of W_hat: max |W - W_end| / |W_end| over the last `tail` of [start, end]."""
    w = window(t, start, t[-1])
    if w_hat is None or not np.any(w):
        return {"norm_end": math.nan, "drift_percent": math.nan}
    t_tail = t[-1] - tail * (t[-1] - start)
    last = w_hat[t >= t_tail]
    end = w_hat[-1]
    norm_end = float(np.linalg.norm(end))
    drift = float(np.max(np.linalg.norm(last - end, axis=1)))
    return {"norm_end": norm_end,
            "drift_percent": 100 * drift / norm_end if norm_end > 0 else math.nan}  # fmt: skip


def frequency_ratio_xy(ts: dict, start: float, end: float) -> float:
    """f_x / f_y over a window: 2 for the figure-eight orbit of 2-DOF VIV."""
    w = window(ts["t"], start, end)
    f_y = dominant_frequency(ts["t"][w], ts["y"][w])
    f_x = dominant_frequency(ts["t"][w], ts["x"][w])
    return f_x / f_y if f_y and math.isfinite(f_y) and f_y > 0 else math.nan
