"""Numbers the report derives from the runs: grid-convergence order, resampled costs, ...

The run's own metrics (y_max windows, suppression, SSE/MSE/RMSE/MAE, frequencies) are
defined once, in vivsim.analysis, and read from each file's /summary; this module only
adds what compares runs with each other or with the paper's sampling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analysis import cost_metrics, dominant_frequency, window

#: the paper's sampling of its cost table (its time step; Ilbeigi et al. 2025, 'Simulation Cost')
PAPER_SAMPLE_INTERVAL = 0.2


@dataclass(frozen=True)
class Convergence:
    """Three-grid study of one quantity (fine f1, default f2, coarse f3)."""

    kind: str  # 'monotone', 'oscillatory', 'diverging', 'identical', 'n/a'
    order: float = math.nan
    extrapolated: float = math.nan
    gci_fine_percent: float = math.nan


def observed_order(f1: float, f2: float, f3: float, h1: float, h2: float, h3: float,
                   iterations: int = 100) -> Convergence:
    """Observed order p and the Richardson value from three grids, fine (1) to coarse (3).

    Constant ratio r: p = ln((f3 - f2) / (f2 - f1)) / ln r. For r21 != r32 (rounded cell
    counts) the fixed-point form of Celik et al. (2008), J. Fluids Eng. 130, 078001 is used;
    it reduces to the formula above when r21 = r32. p is defined only for monotone
    convergence, 0 < (f2 - f1) / (f3 - f2) < 1; otherwise 'n/a'.
    """
    values = (f1, f2, f3)
    if not all(math.isfinite(v) for v in values):
        return Convergence("n/a")
    e21, e32 = f2 - f1, f3 - f2
    scale = max(abs(v) for v in values) or 1.0
    if abs(e21) <= 1e-12 * scale and abs(e32) <= 1e-12 * scale:
        return Convergence("identical")
    if abs(e32) <= 1e-12 * scale or e21 / e32 < 0:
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
    extrapolated = (r21**p * f1 - f2) / (r21**p - 1)
    gci = 1.25 * abs(e21 / f1) / (r21**p - 1) * 100 if f1 != 0 else math.nan
    return Convergence("monotone", p, extrapolated, gci)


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
