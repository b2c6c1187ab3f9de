"""The spring-mounted cylinder: two uncoupled spring-mass-damper axes (paper eq. 'structural eq').

    m x'' = f_D - c_x x' - K_x x
    m y'' = f_L - c_y y' - K_y y + u + m Delta(t, y, u)

integrated over one fluid step with the fluid force held (zero-order hold) by classical
RK4 with `substeps` sub-steps. The controller is part of the right-hand side: it is
evaluated at every RK stage and its state z (network weights, estimator) is integrated
together with the body, so its continuous dynamics are not frozen at the fluid step.

Added mass is treated implicitly: the fluid model reports the force F it computed for an
assumed acceleration a* and its sensitivity m_a = -dF/da, so the force at the true
acceleration is F + m_a (a* - a), and the axis equation becomes
(m + m_a) a = F + m_a a* - c v - K q + ... . This removes the classic instability of
explicit staggered coupling at low mass ratio.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .control.base import Controller
from .fluid.base import BodyMotion, FluidForces


@dataclass(frozen=True)
class Axis:
    free: bool
    stiffness: float
    damping: float


@dataclass(frozen=True)
class StageValues:
    """Algebraic values at the end of a step: command, uncertainty and accelerations."""

    u: float
    delta: float
    delta_hat: float
    ax: float
    ay: float


class Structure:
    """Two-axis spring-mass-damper with the controller and the uncertainty in its RHS."""

    def __init__(
        self,
        mass: float,
        x: Axis,
        y: Axis,
        substeps: int = 4,
        controller: Controller | None = None,
        uncertainty=None,
    ):
        self.mass = mass
        self.x_axis = x
        self.y_axis = y
        self.substeps = substeps
        self.controller = controller
        self.uncertainty = uncertainty
        self.controller_active = False

    # -- the right-hand side -------------------------------------------------------------

    def _rhs(self, t, q, z, forces: FluidForces, assumed: BodyMotion):
        x, y, vx, vy = q
        m_a = forces.added_mass
        u = delta_hat = 0.0
        dz = np.zeros_like(z)
        if self.controller_active:
            out = self.controller.evaluate(t, y, vy, z)
            u, delta_hat, dz = out.u, out.delta_hat, out.dz
        delta = self.uncertainty.delta(t, y, u) if self.uncertainty is not None else 0.0
        ax = ay = 0.0
        if self.x_axis.free:
            fx = forces.fx + m_a * assumed.ax
            ax = (fx - self.x_axis.damping * vx - self.x_axis.stiffness * x) / (self.mass + m_a)
        if self.y_axis.free:
            fy = forces.fy + m_a * assumed.ay + u + self.mass * delta
            ay = (fy - self.y_axis.damping * vy - self.y_axis.stiffness * y) / (self.mass + m_a)
        dq = np.array([vx if self.x_axis.free else 0.0, vy if self.y_axis.free else 0.0, ax, ay])
        return dq, dz, StageValues(u, delta, delta_hat, ax, ay)

    # -- one fluid step --------------------------------------------------------------------

    def advance(
        self,
        t: float,
        dt: float,
        q: np.ndarray,
        z: np.ndarray,
        forces: FluidForces,
        assumed: BodyMotion,
        lift: float,
    ) -> tuple[np.ndarray, np.ndarray, StageValues]:
        """Advance state q = [x, y, vx, vy] and controller state z from t to t + dt.

        `lift` is the measured lift at t (held by the controller's sensor through the step).
        Returns the new q, z and the algebraic values at t + dt.
        """
        if self.controller_active:
            self.controller.begin_step(t, q[1], q[3], lift, z)
        h = dt / self.substeps
        for k in range(self.substeps):
            tk = t + k * h
            q, z = _rk4(self._rhs, tk, h, q, z, forces, assumed)
        _, _, values = self._rhs(t + dt, q, z, forces, assumed)
        if self.controller_active:
            self.controller.end_step(values.u)
        return q, z, values


def _rk4(rhs, t, h, q, z, forces, assumed):
    k1q, k1z, _ = rhs(t, q, z, forces, assumed)
    k2q, k2z, _ = rhs(t + h / 2, q + h / 2 * k1q, z + h / 2 * k1z, forces, assumed)
    k3q, k3z, _ = rhs(t + h / 2, q + h / 2 * k2q, z + h / 2 * k2z, forces, assumed)
    k4q, k4z, _ = rhs(t + h, q + h * k3q, z + h * k3z, forces, assumed)
    q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
    z = z + h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
    return q, z
