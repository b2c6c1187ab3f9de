"""Numeric limits a scenario must meet beyond each key's own range (vivsim.scenario).

Each key's range is checked by its pydantic model; these are the limits that involve
overflow of derived values or several keys at once. Every violation is one ScenarioError
line naming the key, its value and what is allowed, before anything is allocated:

- structure: m* and Ur (given, or derived from mass and stiffness) within
  [LOW, HIGH] below, f_n,x / f_n,y within FREQUENCY_RATIO, every derived value finite;
- fluid.grid.r_outer <= MAX_R_OUTER (the log-polar grid's spacing overflows beyond);
- output.fields_every and output.checkpoint_every <= MAX_INTERVAL (steps between events
  must be a finite integer);
- uncertainty.start < time.end (an uncertainty that never acts is a mistake).
"""

from __future__ import annotations

import math

from vivsim.common.errors import ScenarioError
from vivsim.scenario.derived import derive

#: m* = m / (rho pi D^2 / 4): below, b = 1/m overflows the control law; above, nothing moves
MASS_RATIO = (1e-6, 1e9)
#: Ur = U / (f_n D): f_n from 1e-9 to 1e6 Hz
REDUCED_VELOCITY = (1e-6, 1e9)
#: f_n,x / f_n,y
FREQUENCY_RATIO = (1e-6, 1e6)
#: outer radius of the Navier-Stokes grid (D)
MAX_R_OUTER = 1e5
#: longest snapshot or checkpoint interval (s): ~30,000 years, i.e. never
MAX_INTERVAL = 1e12


def _range_error(key: str, value: float, bounds: tuple[float, float], what: str = "") -> str:
    lo, hi = bounds
    return f"{key}: {value:.6g}{what} is not allowed: must be between {lo:g} and {hi:g}"


def _check_structure(s) -> None:
    st = s.structure
    if not math.isfinite(st.frequency_ratio) or not (
        FREQUENCY_RATIO[0] <= st.frequency_ratio <= FREQUENCY_RATIO[1]
    ):
        raise ScenarioError(
            _range_error("structure.frequency_ratio", st.frequency_ratio, FREQUENCY_RATIO)
        )
    if not st.dof:
        return  # a fixed cylinder: mass and stiffness are not used
    for key, bounds in (("mass_ratio", MASS_RATIO), ("reduced_velocity", REDUCED_VELOCITY)):
        value = getattr(st, key)
        if value is not None and not bounds[0] <= value <= bounds[1]:
            raise ScenarioError(_range_error(f"structure.{key}", value, bounds))
    given = ", ".join(
        f"{k} = {getattr(st, k):.6g}"
        for k in ("mass", "mass_ratio", "stiffness", "reduced_velocity")
        if getattr(st, k) is not None
    )
    try:
        d = derive(s)
        values = [d.mass, d.mass_ratio, d.stiffness_y, d.stiffness_x, d.natural_frequency,
                  d.reduced_velocity, d.b, d.damping_y, d.damping_x]  # fmt: skip
        finite = all(math.isfinite(v) for v in values) and d.natural_frequency > 0
    except (OverflowError, ZeroDivisionError, ValueError):
        finite = False
    if not finite:
        raise ScenarioError(
            f"structure: {given} give a natural frequency, stiffness or damping that is not a "
            f"finite positive number, which is not allowed: m* must be within "
            f"{MASS_RATIO[0]:g}..{MASS_RATIO[1]:g} and Ur within "
            f"{REDUCED_VELOCITY[0]:g}..{REDUCED_VELOCITY[1]:g}"
        )
    for label, value, bounds in (("m*", d.mass_ratio, MASS_RATIO),
                                 ("Ur", d.reduced_velocity, REDUCED_VELOCITY)):  # fmt: skip
        if not bounds[0] <= value <= bounds[1]:
            raise ScenarioError(
                f"structure: {given} gives {label} = {value:.6g}, which is not allowed: "
                f"{label} must be between {bounds[0]:g} and {bounds[1]:g}"
            )


def _check_times(s) -> None:
    for key in ("fields_every", "checkpoint_every"):
        value = getattr(s.output, key)
        if not value <= MAX_INTERVAL:
            raise ScenarioError(
                f"output.{key}: {value:.6g} is not allowed: must be <= {MAX_INTERVAL:g} s "
                "(0 = never)"
            )
    u = s.uncertainty
    if u is not None and u.start >= s.time.end:
        raise ScenarioError(
            f"uncertainty.start: {u.start:.6g} is not allowed: must be < time.end "
            f"({s.time.end:.6g}), or the uncertainty never acts"
        )


def check_limits(s) -> None:
    """Raise ScenarioError for the first limit `s` (a validated Scenario) breaks."""
    r_outer = s.fluid.grid.r_outer
    if not r_outer <= MAX_R_OUTER:
        raise ScenarioError(
            f"fluid.grid.r_outer: {r_outer:.6g} is not allowed: must be <= {MAX_R_OUTER:g} (D)"
        )
    _check_structure(s)
    _check_times(s)
