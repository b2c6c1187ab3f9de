"""Samples at t = k * sample_every between two time steps, at the order of the scheme.

The time step follows the fluid model's target (the CFL) alone; a sample that falls
inside a step is interpolated from the step's two ends: the displacements and velocities
by cubic Hermite interpolation with their own derivatives (velocity, acceleration), which
is 4th order in dt, everything else linearly (2nd order, the coupled scheme's order).
A sample within round-off of a step's end is that end's values exactly.
"""

from __future__ import annotations

import numpy as np

#: series interpolated by cubic Hermite -> the series that is their time derivative
DERIVATIVE = {"x": "vx", "y": "vy", "vx": "ax", "vy": "ay"}
#: a sample this close to a step's end (in units of dt) is taken as that end
SNAP = 1e-9


def hermite(p0: float, p1: float, m0: float, m1: float, s: float) -> float:
    """Cubic Hermite at the fraction s of an interval: values p, slopes m times its length."""
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (3 * s2 - 2 * s3) * p1
            + (s3 - s2) * m1)  # fmt: skip


def interpolate(before: dict, after: dict, s: float, dt: float) -> dict:
    """The row at the fraction s in [0, 1] of the step from `before` to `after`."""
    if s >= 1.0 - SNAP:
        return dict(after)
    out = {}
    for name, a in before.items():
        b = after[name]
        d = DERIVATIVE.get(name)
        if d is not None:
            out[name] = hermite(a, b, before[d] * dt, after[d] * dt, s)
        else:
            out[name] = a + s * (b - a)
    return out


def interpolate_states(before: dict, after: dict, s: float) -> dict:
    """Recorded controller states (arrays), linearly."""
    if s >= 1.0 - SNAP:
        return {k: np.array(v) for k, v in after.items()}
    return {k: np.asarray(v) + s * (np.asarray(after[k]) - np.asarray(v))
            for k, v in before.items()}  # fmt: skip


def due(next_index: int, interval: float, t1: float, dt: float, end: float) -> range:
    """The sample indices k >= next_index with k * interval <= min(t1, end), to round-off:
    the samples a step ending at t1 completes (the earlier ones are already taken)."""
    limit = min(t1, end) + SNAP * dt
    last = int(np.floor(limit / interval))
    while (last + 1) * interval <= limit:
        last += 1
    while last >= next_index and last * interval > limit:
        last -= 1
    return range(next_index, last + 1)
