"""The wake-oscillator model (`fluid.model: wake-oscillator`): a van der Pol wake coupled
to the body (vivsim.fluid.wake_oscillator.model), for fast controller development.

This module is its registry entry (vivsim.fluid.registry); its keys are `fluid.wake`.
"""

from __future__ import annotations

import math

from vivsim.fluid.base import Cost, Flow, FluidEntry
from vivsim.fluid.wake_oscillator.parameters import (
    WakeOscillatorParameters,
    resolution_time_step,
)


def build(p: WakeOscillatorParameters, flow: Flow):
    from vivsim.fluid.wake_oscillator.model import WakeOscillator

    return WakeOscillator(p, reduced_velocity=flow.reduced_velocity)


def time_step(p: WakeOscillatorParameters, flow: Flow) -> float:
    return resolution_time_step(p.strouhal)


#: what the report's quick mode runs: 100 steps a shedding period instead of 250
COARSE = {"fluid.dt": 0.05}


def cost(p: WakeOscillatorParameters) -> Cost:
    return Cost(source=f"fluid.wake.strouhal: {p.strouhal:g}")


def free_response_at(p: WakeOscillatorParameters, mass_ratio: float, damping_ratio: float,
                     dof, urs, A=None, t_end: float = 250.0, dt: float = 0.02):  # fmt: skip
    """y_max/D, x'/D and f_y/f_n of the free vibration from rest at each Ur (compiled, all
    points at once; vivsim.fluid.wake_oscillator.response), over the second half of
    [0, t_end]; `A`: the coupling at each Ur instead of the coefficients'."""
    import numpy as np

    from vivsim.common.units import DISPLACED_MASS
    from vivsim.fluid.wake_oscillator.response import free_response

    urs = np.asarray(urs, dtype=float)
    mass = mass_ratio * DISPLACED_MASS
    omega_n = 2 * np.pi / urs  # U = D = 1: f_n = 1 / Ur
    k = mass * omega_n**2
    c = 2 * damping_ratio * mass * omega_n
    scaled = [p.at_reduced_velocity(u) for u in urs]
    coupling = np.array([a for a, _ in scaled]) if A is None else np.asarray(A, dtype=float)
    y, x, f = free_response(
        np.array([e for _, e in scaled]), coupling, k, k, c, c,
        p.cl0, p.strouhal, p.stall, p.cd0, p.added_mass_coefficient * DISPLACED_MASS, mass,
        "x" in dof, t_end, dt, t_end / 2,
    )  # fmt: skip
    return y, x, f * urs


def resolve(p: WakeOscillatorParameters, flow: Flow, active: bool) -> WakeOscillatorParameters:
    """`calibration: auto` picked for the scenario's Re, m* and dof."""
    return p.resolved(flow, active)


def warnings(p: WakeOscillatorParameters, flow: Flow) -> list[str]:
    """`auto` that found no calibration; a calibration used outside its validity (Re, m*,
    dof or the fitted Ur range). One line each, with the `vivsim calibrate` that fits it."""
    from vivsim.fluid.wake_oscillator import calibration_files as cf

    fixed = not flow.dof or not math.isfinite(flow.mass_ratio)
    command = "" if fixed else cf.calibrate_command(flow.reynolds, flow.mass_ratio, flow.dof,
                                                    flow.reduced_velocity)  # fmt: skip
    if p.auto_found_none:
        if fixed:
            return ["fluid.wake.calibration: auto found no packaged calibration for a fixed "
                    "or forced cylinder, so the generic coefficients of Facchinetti et al. "
                    "(2004) are used; name a calibration file (its C_L0, St and C_D0 are the "
                    "fixed cylinder's), or set fluid.wake.calibration: null to silence this"]
        covered = "; ".join(f"{n}: {cf.validity(n).describe()}" for n in cf.PACKAGED)
        return [f"fluid.wake.calibration: auto found no packaged calibration for Re "
                f"{flow.reynolds:g}, m* {flow.mass_ratio:.4g}, dof [{', '.join(flow.dof)}] "
                f"({covered}), so the generic coefficients of Facchinetti et al. (2004) are "
                f"used, whose lock-in amplitude at low m* is less than half the Navier-Stokes "
                f"solver's; calibrate this cylinder with `{command}` and name the file in "
                f"fluid.wake.calibration, or set it to null to silence this"]
    if p.calibration is None:
        return []
    name = p.calibration
    try:
        v = cf.validity(name)
    except ValueError as exc:
        return [f"fluid.wake.calibration: {exc}; its range cannot be checked"]
    if fixed:  # a cylinder held still: only the wake's Re (C_L0, St, C_D0) matters
        lo, hi = v.reynolds
        if lo <= flow.reynolds <= hi:
            return []
        return [f"fluid.wake.calibration '{name}' holds for {v.describe()}; this fixed or "
                f"forced cylinder's Re {flow.reynolds:g} lies outside it, so its C_L0, St and "
                f"C_D0 are another Re's; use a calibration fitted at this Re (vivsim "
                f"calibrate --reynolds {flow.reynolds:g})"]
    outside = v.outside(flow.reynolds, flow.mass_ratio, flow.dof, flow.reduced_velocity)
    if not outside:
        return []
    verb = "lies" if len(outside) == 1 else "lie"
    return [f"fluid.wake.calibration '{name}' holds for {v.describe()}; this scenario's "
            f"{', '.join(outside)} {verb} outside it, where its coefficients are extrapolated "
            f"(untested); calibrate this cylinder with `{command}`"]


ENTRY = FluidEntry(
    name="wake-oscillator",
    description="wake-oscillator coefficients",
    parameters=WakeOscillatorParameters,
    section="wake",
    build=build,
    time_step=time_step,
    cost=cost,
    coarse=COARSE,
    resolve=resolve,
    warnings=warnings,
)
