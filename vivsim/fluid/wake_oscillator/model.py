"""Reduced-order fluid model: a van der Pol wake oscillator (`fluid.model: wake-oscillator`).

Cross-flow: Facchinetti, de Langre & Biolley (2004), 'Coupling of structure and wake
oscillators in vortex-induced vibrations', J. Fluids Struct. 19, 123-140, with their
acceleration coupling (their model 'A'):

    q'' + epsilon Omega_f (q^2 - 1) q' + Omega_f^2 q = (A / D) y''
    f_L = (1/4) rho U^2 D C_L0 q  -  gamma Omega_f rho D^2 y'  -  C_M rho (pi D^2 / 4) y''

q is the reduced vortex lift (C_vortex = q C_L0 / 2), Omega_f = 2 pi St U / D the
shedding angular frequency; the last two terms are the fluid damping (stall parameter
gamma = C_D / (4 pi St), 0.8 in the paper) and the potential added mass (C_M = 1).
Defaults, from their section 4: epsilon = 0.3, A = 12, C_L0 = 0.3, St = 0.2, gamma = 0.8.

In-line: a quasi-steady drag on the relative velocity (the cylinder moving at (x', y')
sees the flow (U - x', -y')), plus added mass:

    f_D = (1/2) rho D C_D0 |U_rel| (U - x')  -  C_M rho (pi D^2 / 4) x''

Its y'^2 content oscillates at twice the cross-flow frequency, which gives the in-line
motion at 2 f_y and the figure-eight orbit of 2-DOF VIV (cf. the drag-amplification
closures of Srinil & Zanganeh 2012, Ocean Eng. 53). C_D0 = 1.32 is the fixed-cylinder
mean drag at Re = 150 (Qu et al. 2013, J. Fluids Struct. 39). The model is for fast
controller development and tests; it does not replace the Navier-Stokes solver.

Calibrated coupling (`vivsim calibrate`, vivsim.calibration): with the fixed
coefficients, the model's response curve has the wrong shape at low mass ratio (y_max/D
0.24 at Ur 5 against the Navier-Stokes 0.61). After Ogink & Metrikine (2010, 'A wake
oscillator with frequency dependent coupling for the modeling of vortex-induced
vibration', J. Sound Vib. 329, 5452-5473), who let the coupling depend on the frequency,
A and epsilon may scale with the structure's reduced velocity (in lock-in the body's
frequency follows f_n, so Ur stands for the oscillation frequency):

    A_eff = A (Ur / Ur_ref)^A_exponent,   epsilon_eff = epsilon (Ur / Ur_ref)^epsilon_exponent

Both exponents default to 0 (Facchinetti's model). The power law cannot follow the steep
edges of lock-in, where y_max doubles within 0.5 Ur; `fluid.wake.coupling_by_ur` gives A
at chosen Ur instead (interpolated linearly in log A between them, held beyond the ends),
which `vivsim calibrate` solves so that the model's y_max is the Navier-Stokes one at each
fitted Ur (epsilon keeps its power law). `fluid.wake.calibration` names a
coefficient file (`vivsim calibrate` writes one; `paper-re150` is packaged) whose values
fill every coefficient the scenario does not set itself; its default, `auto`, picks the
packaged calibration whose validity covers the scenario's Re, m* and dof, and `null`
keeps Facchinetti's defaults (vivsim.fluid.wake_oscillator.calibration_files).

The added-mass part is returned as `FluidForces.added_mass` for the structure's implicit
treatment; the wake state (q, q') is advanced by RK4 over the fluid step with the body
acceleration extrapolated linearly from the last two steps, and the force at the step's
end uses the body velocity extrapolated to it (staggered coupling, second order in dt).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from vivsim.body.base import BodyMotion
from vivsim.common.units import DENSITY, DIAMETER, DISPLACED_MASS, FREESTREAM_VELOCITY
from vivsim.fluid.base import FluidForces, FluidModelBase
from vivsim.fluid.wake_oscillator.parameters import (
    WakeOscillatorParameters,
    resolution_time_step,
    shedding_angular_frequency,
)


@njit(cache=True, inline="always")
def _wake_rhs(q0, q1, ay, w, e, coupling, two):
    """(q', q'') of the van der Pol wake forced by the body's acceleration ay; `two` = 2.0
    comes as an argument so that q0 ** two is libm's pow, as Python's ** is (a constant
    exponent would be folded into q0 * q0, which differs from pow in the last bit)."""
    return q1, -e * w * (q0**two - 1) * q1 - w**two * q0 + coupling * ay


@njit(cache=True)
def wake_rk4(q, a0, slope, dt, w, e, coupling, two):
    """One RK4 step of the wake state q = [q, q'] with the body acceleration linear over
    the step (a0 at its start, a0 + slope at its end), in numpy's order of operations."""
    k1 = np.array(_wake_rhs(q[0], q[1], a0, w, e, coupling, two))
    s = q + dt / 2 * k1
    k2 = np.array(_wake_rhs(s[0], s[1], a0 + 0.5 * slope, w, e, coupling, two))
    s = q + dt / 2 * k2
    k3 = np.array(_wake_rhs(s[0], s[1], a0 + 0.5 * slope, w, e, coupling, two))
    s = q + dt * k3
    k4 = np.array(_wake_rhs(s[0], s[1], a0 + slope, w, e, coupling, two))
    return q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


class WakeOscillator(FluidModelBase):
    """The wake oscillator; keyword arguments override `WakeOscillatorParameters`."""

    name = "wake-oscillator"

    def __init__(self, parameters: WakeOscillatorParameters | None = None, *, q0: float = 2.0,
                 reduced_velocity: float = math.inf, **coefficients: float):  # fmt: skip
        if parameters is None:
            parameters = WakeOscillatorParameters(**coefficients)
        elif coefficients:
            parameters = WakeOscillatorParameters(**{**parameters.model_dump(), **coefficients})
        p = parameters
        self.A, self.epsilon = p.at_reduced_velocity(reduced_velocity)
        self.cl0, self.strouhal = p.cl0, p.strouhal
        self.cd0, self.cm, self.stall = p.cd0, p.added_mass_coefficient, p.stall
        self.omega_f = shedding_angular_frequency(p.strouhal)
        # q0 = 2 is the limit cycle of the uncoupled oscillator: the fixed cylinder's C_L0.
        self.q = np.array([q0, 0.0])
        self.previous_ay = math.nan  # body acceleration at the last step's start (extrapolation)

    def stable_dt(self) -> float:
        return resolution_time_step(self.strouhal)

    def _forces(self, body: BodyMotion, dt: float) -> FluidForces:
        """Force at the end of the step, the body velocity extrapolated to it."""
        vx, vy = body.vx + dt * body.ax, body.vy + dt * body.ay
        u_rel_x = FREESTREAM_VELOCITY - vx
        speed = math.hypot(u_rel_x, vy)
        m_a = self.cm * DISPLACED_MASS
        vortex_lift = 0.25 * DENSITY * FREESTREAM_VELOCITY**2 * DIAMETER * self.cl0 * self.q[0]
        fluid_damping = self.stall * self.omega_f * DENSITY * DIAMETER**2 * vy
        fx = 0.5 * DENSITY * DIAMETER * self.cd0 * speed * u_rel_x - m_a * body.ax
        fy = vortex_lift - fluid_damping - m_a * body.ay
        return FluidForces(fx=fx, fy=fy, added_mass=m_a)

    def initial_force(self, body: BodyMotion) -> FluidForces:
        """The force at t = 0 for the initial body state (known here, unlike a CFD start)."""
        return self._forces(body, 0.0)

    def advance(self, t: float, dt: float, body: BodyMotion) -> FluidForces:
        a0 = body.ay
        slope = 0.0 if math.isnan(self.previous_ay) else a0 - self.previous_ay  # per step
        self.previous_ay = a0
        self.q = wake_rk4(self.q, a0, slope, dt, self.omega_f, self.epsilon,
                          self.A / DIAMETER, 2.0)  # fmt: skip
        if not np.all(np.isfinite(self.q)):
            from vivsim.common.errors import DivergenceError

            # CFL has no meaning here: report dt * Omega_f, the oscillator's stability number
            raise DivergenceError(
                f"wake oscillator state is NaN/Inf (dt * Omega_f = {dt * self.omega_f:.3g}, "
                "RK4 is stable below 2.8)",
                t=t + dt, step=-1, cfl=dt * self.omega_f,
            )
        return self._forces(body, dt)

    def state(self) -> dict[str, np.ndarray]:
        return {"q": self.q.copy(), "previous_ay": np.array(self.previous_ay)}

    def restore(self, state: dict[str, np.ndarray]) -> None:
        self.q = np.array(state["q"], dtype=float)
        self.previous_ay = float(state["previous_ay"])

    def settings(self) -> dict:
        return {
            "epsilon": self.epsilon,
            "A": self.A,
            "cl0": self.cl0,
            "strouhal": self.strouhal,
            "cd0": self.cd0,
            "added_mass_coefficient": self.cm,
            "stall": self.stall,
        }
