"""Physics warnings: where a scenario leaves what vivsim was validated on, one line each
naming the cause and the remedy. `vivsim validate` prints them (and its --json holds
them), `vivsim run` prints them once per run and stores them in the result's summary
`warnings` (vivsim.simulation.loop.Simulation.summary). They never change a result.
Thresholds and their sources: vivsim/data/reference.yaml, `physics_checks`.

1. Re outside the 2-D laminar shedding range: below the onset of shedding (~47) the wake
   is steady; above ~190 it is three-dimensional in reality (Williamson 1996).
2. The fluid model's own (`FluidEntry.warnings`): a Navier-Stokes grid coarser than the
   grid-convergence study supports; the wake oscillator's `calibration: auto` that found
   no calibration, or a calibration used outside its validity (Re, m*, dof, fitted Ur).
3. The controller's own (`ControllerEntry.warnings`): a network controller's learning loop
   damped below `min_damping_ratio` (vivsim.control.learning_loop). `smc` has no learning
   loop (s' = -k_C s is first order), the classical designs place their poles.
4. An actuator limit (controller.max_force) below the fixed cylinder's lift amplitude at
   the flow's Re, C_L x (1/2) rho U^2 D: no controller can hold the body still.
5. A learning law (`nn-simple`, `nn-composite`) under an `uncertainty` whose disturbance
   or actuator loss the loop's predicted rejection (vivsim.control.rejection) cannot
   suppress to `min_suppression` (98 %) of the free amplitude, which the wake oscillator
   estimates (its packaged calibration where one covers the cylinder). `smc`, the paper's
   baseline, is predicted as well but not warned about: it reaches 98 % on few cases, the
   paper's own included.
"""

from __future__ import annotations

import math

import numpy as np

from vivsim.common.reference import load_reference
from vivsim.common.units import DIAMETER, FORCE_SCALE, FREESTREAM_VELOCITY, UNITS
from vivsim.control import registry as controllers
from vivsim.control.base import NominalPlant
from vivsim.fluid import registry as fluids
from vivsim.scenario.derived import derive, flow_of
from vivsim.scenario.model import Scenario


def physics_warnings(s: Scenario, controller=None) -> list[str]:
    """Every physics warning of `s`, in the module docstring's order; `controller`: the
    run's built controller (else it is built here, for the built-in kinds that check it)."""
    checks = load_reference()["physics_checks"]
    d = derive(s)
    flow = flow_of(s, d)
    found = reynolds_warnings(s.flow.reynolds, checks["reynolds"])
    entry = fluids.entry(s.fluid.model)
    if entry.warnings is not None:
        found += entry.warnings(entry.parameters_of(s.fluid), flow)
    c = s.controller
    if c is not None and c.kind != "none":
        kind = controllers.entries().get(c.kind)
        if kind is not None and kind.warnings is not None:
            if controller is None:
                plant = NominalPlant(mass=d.mass, stiffness=d.stiffness_y, damping=d.damping_y)
                controller = kind.build(c, plant)
            found += kind.warnings(controller, checks["min_damping_ratio"])
        found += actuator_warnings(c.max_force, s.flow.reynolds, checks)
        if s.uncertainty is not None and c.kind in LEARNING_LAWS:
            if controller is None:
                plant = NominalPlant(mass=d.mass, stiffness=d.stiffness_y, damping=d.damping_y)
                controller = controllers.entries()[c.kind].build(c, plant)
            found += rejection_warnings(s, d, flow, controller, checks)
    return found


def reynolds_warnings(reynolds: float, limits: dict) -> list[str]:
    """Re below the onset of shedding or above the wake's three-dimensional transition."""
    onset, three_d = limits["shedding_onset"], limits["three_dimensional"]
    if reynolds < onset:
        return [f"flow.reynolds {reynolds:g} is below the onset of vortex shedding (Re ~ "
                f"{onset:g}, Provansal et al. 1987): the real cylinder's wake is steady, so "
                f"there is no vortex-induced vibration of this kind (vivsim's models still "
                f"oscillate); use Re >= {onset:g}"]
    if reynolds > three_d:
        return [f"flow.reynolds {reynolds:g} is above {three_d:g}, where the wake becomes "
                f"three-dimensional in reality (Williamson 1996) while vivsim's flow is "
                f"two-dimensional: its forces and amplitudes are not the real ones; use "
                f"Re <= {three_d:g} for a 2-D laminar comparison"]
    return []


#: the controllers whose predicted rejection is checked (module docstring, item 5)
LEARNING_LAWS = ("nn-simple", "nn-composite")


def lift_amplitude(reynolds: float, checks: dict | None = None) -> float:
    """The fixed cylinder's C_L amplitude that an actuator must beat at this Re
    (reference.yaml physics_checks.lift_amplitude_from: the low ends of the `fixed` bands,
    linear in Re, from 0 at the onset of shedding, held above the last Re)."""
    ref = load_reference()
    checks = ref["physics_checks"] if checks is None else checks
    bands = ref[checks["lift_amplitude_from"]]
    points = sorted((float(k[2:]), v["cl_amplitude"][0]) for k, v in bands.items()
                    if k.startswith("re") and "cl_amplitude" in v)  # fmt: skip
    onset = checks["reynolds"]["shedding_onset"]
    res, cls = zip(*([(onset, 0.0)] + points))
    return float(np.interp(reynolds, res, cls, left=0.0, right=cls[-1]))


def actuator_warnings(max_force: float | None, reynolds: float, checks: dict) -> list[str]:
    """controller.max_force below the fixed cylinder's peak lift at this Re."""
    if max_force is None:
        return []
    cl = lift_amplitude(reynolds, checks)
    lift = cl * FORCE_SCALE
    if not max_force < lift or not math.isfinite(lift):
        return []
    unit = UNITS["force"]
    return [f"controller.max_force {max_force:g} {unit} is below the fixed cylinder's lift "
            f"amplitude at Re {reynolds:g}, {lift:.3g} {unit} (C_L {cl:.3g}, the low ends of "
            f"Qu et al. 2013's bands interpolated in Re, x rho U^2 D / 2): no controller can "
            f"hold the body still against it; raise controller.max_force above {lift:.3g} "
            f"{unit}"]


def shedding_strouhal(reynolds: float) -> float:
    """The fixed cylinder's St (the low ends of the `fixed` bands of reference.yaml, linear
    in Re, held beyond the first and last Re)."""
    bands = load_reference()["fixed"]
    points = sorted((float(k[2:]), v["strouhal"][0]) for k, v in bands.items()
                    if k.startswith("re") and "strouhal" in v)  # fmt: skip
    res, sts = zip(*points)
    return float(np.interp(reynolds, res, sts))


def free_amplitude(s: Scenario, d, flow) -> float:
    """The free vibration's y_max (m), from the wake oscillator: the scenario's own
    coefficients on that model, else `calibration: auto` for this cylinder."""
    from vivsim.fluid.wake_oscillator import free_response_at
    from vivsim.fluid.wake_oscillator.parameters import WakeOscillatorParameters

    own = fluids.entry(s.fluid.model).parameters_of(s.fluid)
    wake = own if isinstance(own, WakeOscillatorParameters) else WakeOscillatorParameters()
    p = wake.resolved(flow, True)
    omega_n = math.sqrt(d.stiffness_y / d.mass)
    zeta = d.damping_y / (2.0 * d.mass * omega_n)
    y, _, _ = free_response_at(p, d.mass_ratio, zeta, s.structure.dof, [d.reduced_velocity])
    return float(y[0]) * DIAMETER


def rejection_warnings(s: Scenario, d, flow, controller, checks: dict) -> list[str]:
    """A learning law whose predicted suppression under the scenario's uncertainty is
    below `min_suppression` (module docstring, item 5)."""
    from vivsim.control.learning_loop import activation_energy
    from vivsim.control.rejection import closed_loop, input_filter, residual

    u, g, target = s.uncertainty, controller.gains, checks["min_suppression"]
    loop = closed_loop(controller.kind, g, d.mass, d.stiffness_y, d.damping_y, d.b,
                       d.stiffness_y, u.stiffness_fraction, u.actuator_fraction,
                       g["Gamma"] * activation_energy(controller.network),
                       input_filter(controller))  # fmt: skip
    shedding = 2.0 * math.pi * shedding_strouhal(s.flow.reynolds) * FREESTREAM_VELOCITY / DIAMETER
    lift = lift_amplitude(s.flow.reynolds, checks) * FORCE_SCALE
    r = residual(loop, u.disturbance.amplitude, u.disturbance.angular_frequency, lift, shedding)
    y_free = free_amplitude(s, d, flow)
    predicted = r.suppression(y_free) if y_free > 0 else float("-inf")
    if not predicted < target:
        return []
    w = u.disturbance.angular_frequency
    why = ("its linearised loop is unstable" if not r.stable else
           f"residual {r.total / DIAMETER:.3g} D against a free amplitude of "
           f"{y_free / DIAMETER:.3g} D (wake-oscillator estimate)")  # fmt: skip
    return [f"controller ({controller.kind}): the predicted suppression of y_max under this "
            f"uncertainty is {predicted:.3g} % < {target:g} % (vivsim.control.rejection: the "
            f"disturbance at {w:.3g} rad/s = {w / (2 * math.pi * d.natural_frequency):.2g} "
            f"omega_n, actuator_fraction {u.actuator_fraction:g}; {why}): the learning loop "
            f"cannot track this disturbance; raise controller.gains.Gamma or k_C (the loop's "
            f"bandwidths), or expect less suppression"]
