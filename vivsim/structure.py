"""The spring-mounted cylinder: two uncoupled spring-mass-damper axes (paper eq. 'structural eq').

    m x'' = f_D - c_x x' - K_x x
    m y'' = f_L - c_y y' - K_y y + u + m Delta(t, y, u)

integrated over one fluid step by classical RK4 with `substeps` sub-steps, the fluid force
varying linearly in time between its values at the two ends of the step (`LinearForce`:
second order, where a zero-order hold would be first order). The controller is part of
the right-hand side: it is evaluated at every RK stage and its state z (network weights,
estimator) is integrated together with the body, so its continuous dynamics are not
frozen at the fluid step.

Added mass is treated implicitly: the fluid model reports the force F it computed for an
assumed acceleration a* and its sensitivity m_a = -dF/da, so the force at the true
acceleration is F + m_a (a* - a) = G - m_a a with G = F + m_a a* independent of a, and the
axis equation becomes (m + m_a) a = G - c v - K q + ... . This removes the classic
instability of explicit staggered coupling at low mass ratio.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from .control.base import Controller
from .motion import MotionParameters
from .parameters import Positive, Strict
from .units import UNITS


class Initial(Strict):
    x: float = Field(0.0, description="initial in-line displacement (m)")
    y: float = Field(0.0, description="initial cross-flow displacement (m)")
    vx: float = Field(0.0, description="initial in-line velocity (m/s)")
    vy: float = Field(0.0, description="initial cross-flow velocity (m/s)")


#: the keys of the spring-mass system, which a prescribed motion leaves without meaning
SPRING_KEYS = ("mass", "mass_ratio", "stiffness", "reduced_velocity", "damping_ratio",
               "frequency_ratio", "initial", "substeps")  # fmt: skip


class StructureParameters(Strict):
    """`structure`: the spring-mounted cylinder (per metre of span; vivsim.units), or its
    prescribed motion (`motion`, vivsim.motion): then dof is [] or absent."""

    dof: list[Literal["x", "y"]] = Field(
        description="free degrees of freedom: [x, y], [y] or []; [] or absent with motion"
    )
    mass: Positive | None = Field(None, description=f"mass m, per metre of span ({UNITS['mass']})")
    mass_ratio: Positive | None = Field(None, description="m* = m / (rho pi D^2 / 4) (-)")
    stiffness: Positive | None = Field(
        None,
        description=f"spring stiffness K of the y axis, per metre of span ({UNITS['stiffness']})",
    )
    reduced_velocity: Positive | None = Field(None, description="Ur = U / (f_n D) (-)")
    damping_ratio: Annotated[float, Field(ge=0, lt=1)] = Field(
        0.0, description="structural damping ratio zeta, both axes (-)"
    )
    frequency_ratio: Positive = Field(1.0, description="f_n,x / f_n,y (-)")
    initial: Initial = Field(default_factory=Initial, description="initial state")
    substeps: Annotated[int, Field(ge=1, le=1000)] = Field(
        4, description="RK4 sub-steps of the structure per fluid step (-)"
    )
    motion: MotionParameters | None = Field(
        None, description="prescribed motion in place of the springs (absent: none)"
    )

    @model_validator(mode="before")
    @classmethod
    def _motion_without_dof(cls, data):
        """With a motion, an absent dof means []: nothing is integrated."""
        if isinstance(data, dict) and data.get("motion") is not None and "dof" not in data:
            data = {**data, "dof": []}
        return data

    @model_validator(mode="after")
    def _mass_and_stiffness(self) -> StructureParameters:
        if self.motion is not None:
            if self.dof:
                raise ValueError(f"structure.motion: prescribes the motion, so dof must be [] "
                                 f"or absent, not {self.dof}")  # fmt: skip
            spring = [k for k in SPRING_KEYS if k in self.model_fields_set]
            if spring:
                raise ValueError(f"structure.motion: prescribes the motion; remove "
                                 f"'{spring[0]}' (a spring-mass key, it would be ignored)")
        if len(set(self.dof)) != len(self.dof):
            raise ValueError(f"structure.dof: {self.dof} repeats an axis; allowed: [x, y], [y], []")
        for a, b in (("mass", "mass_ratio"), ("stiffness", "reduced_velocity")):
            if getattr(self, a) is not None and getattr(self, b) is not None:
                raise ValueError(f"structure: both '{a}' and '{b}' given; give one of them")
            if self.dof and getattr(self, a) is None and getattr(self, b) is None:
                raise ValueError(f"structure: '{a}' or '{b}' is required when dof is {self.dof}")
        return self


@dataclass(frozen=True)
class Axis:
    free: bool
    stiffness: float
    damping: float


@dataclass(frozen=True)
class LinearForce:
    """The fluid force over one step: G = F + m_a a* (its acceleration-free part) at the
    step's start (gx0, gy0) and end (gx1, gy1), linear in time in between; m_a is implicit."""

    gx0: float
    gy0: float
    gx1: float
    gy1: float
    added_mass: float = 0.0

    @classmethod
    def constant(cls, gx: float, gy: float, added_mass: float = 0.0) -> LinearForce:
        return cls(gx, gy, gx, gy, added_mass)

    def at(self, s: float) -> tuple[float, float]:
        """G at the fraction s in [0, 1] of the step."""
        return self.gx0 + s * (self.gx1 - self.gx0), self.gy0 + s * (self.gy1 - self.gy0)


@dataclass(frozen=True)
class AxisValues:
    """Algebraic values at one instant of a step (its end, in the loop): command,
    uncertainty, its estimate, accelerations, the lift the body feels."""

    u: float
    delta: float
    delta_hat: float
    ax: float
    ay: float
    #: the cross-flow fluid force the body feels, G - m_a a_y (what the controller senses)
    lift: float = 0.0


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
        self._active = False

    @property
    def controller_active(self) -> bool:
        """Whether the controller acts (after `switch_on`); before, u = 0 and z is frozen."""
        return self._active

    def switch_on(self, y: float, vy: float, lift: float) -> np.ndarray:
        """Switch the controller on from the state measured now; returns its initial z.
        The one place a controller starts acting."""
        self._active = True
        return self.controller.initial_state(y, vy, lift)

    def restore_active(self, active: bool) -> None:
        """Set the switch-on state of a restored run (checkpoint, continued test run)."""
        self._active = bool(active) and self.controller is not None

    # -- the right-hand side -------------------------------------------------------------

    def values(self, t, q, z, force: LinearForce, s: float = 0.0) -> AxisValues:
        """Command, uncertainty, accelerations and felt lift at the state (q, z), at the
        fraction s of the step (e.g. the consistent initial acceleration at t = 0)."""
        return self._rhs(t, q, z, force, s)[2]

    def _rhs(self, t, q, z, force: LinearForce, s: float):
        x, y, vx, vy = q
        m_a = force.added_mass
        gx, gy = force.at(s)
        ax = ay = 0.0
        if self.x_axis.free:
            ax = (gx - self.x_axis.damping * vx - self.x_axis.stiffness * x) / (self.mass + m_a)
        u = delta = delta_hat = 0.0
        dz = np.zeros_like(z)
        if self.y_axis.free:
            if self.controller_active:
                out, ay, delta = self.resolve_lift(t, y, vy, z, gy, m_a)
                u, delta_hat, dz = out.u, out.delta_hat, out.dz
            else:
                ay, delta = self._y_acceleration(t, y, vy, gy, m_a, 0.0)
        dq = np.array([vx if self.x_axis.free else 0.0, vy if self.y_axis.free else 0.0, ax, ay])
        return dq, dz, AxisValues(u, delta, delta_hat, ax, ay, gy - m_a * ay)

    def _y_acceleration(self, t, y, vy, gy, m_a, u) -> tuple[float, float]:
        """(y'', Delta) for the command u: (m + m_a) y'' = G - c y' - K y + u + m Delta."""
        delta = self.uncertainty.delta(t, y, u) if self.uncertainty is not None else 0.0
        fy = gy + u + self.mass * delta - self.y_axis.damping * vy - self.y_axis.stiffness * y
        return fy / (self.mass + m_a), delta

    def resolve_lift(self, t, y, vy, z, gy, m_a):
        """The controller's output at the lift the body feels, f_L = G - m_a y''.

        The command depends on f_L and y'' on the command: u(f_L) is affine with slope
        du_dlift, y''(u) is affine (the uncertainty is affine in u), so one evaluation at
        f_L = G gives both slopes and the consistent f_L in closed form; a second evaluation
        there returns the command and dz/dt. Exact unless the saturation switches between
        the two evaluations. Returns (ControlOutput, y'', Delta)."""
        c = self.controller
        out = c.evaluate(t, y, vy, gy, z, rates=m_a == 0.0)
        if m_a == 0.0:
            ay, delta = self._y_acceleration(t, y, vy, gy, m_a, out.u)
            return out, ay, delta
        a0, _ = self._y_acceleration(t, y, vy, gy, m_a, out.u)
        a1, _ = self._y_acceleration(t, y, vy, gy, m_a, out.u + 1.0)
        k = m_a * (a1 - a0) * out.du_dlift  # d(m_a y'')/d f_L through the command
        # f_L = G - m_a (a0 + (a1 - a0) du_dlift (f_L - G)); 1 + k = 0 only when the
        # actuator's extra gain exactly offsets the added mass (an ill-posed loop): keep G
        lift = (gy - m_a * a0 + k * gy) / (1.0 + k) if abs(1.0 + k) > 1e-9 else gy - m_a * a0
        out = c.evaluate(t, y, vy, lift, z)
        ay, delta = self._y_acceleration(t, y, vy, gy, m_a, out.u)
        return out, ay, delta

    # -- one fluid step --------------------------------------------------------------------

    def advance(
        self,
        t: float,
        dt: float,
        q: np.ndarray,
        z: np.ndarray,
        force: LinearForce,
        lift: float,
    ) -> tuple[np.ndarray, np.ndarray, AxisValues]:
        """Advance state q = [x, y, vx, vy] and controller state z from t to t + dt.

        `lift` is the lift the body felt at t (the controller's sample for the step).
        Returns the new q, z and the algebraic values at t + dt.
        """
        if self.controller_active:
            self.controller.begin_step(t, q[1], q[3], lift, z)
        n = self.substeps
        h = dt / n
        if not (self.x_axis.free or self.y_axis.free):  # held: RK4's slopes are all zero
            q, z = q + 0.0, z + 0.0  # what its substeps do (they turn -0.0 into 0.0)
        elif self.controller_active or self.uncertainty is not None:
            for k in range(n):
                q, z = _rk4(self._rhs, t + k * h, h, k / n, 1.0 / n, q, z, force)
        else:  # free vibration: the same RK4, compiled (a few us a step, numpy's 340 us)
            q = self._free_rk4(h, n, q, force)
            z = z + 0.0  # what the RK4 of a frozen z does (it turns -0.0 into 0.0)
        _, _, values = self._rhs(t + dt, q, z, force, 1.0)
        if self.controller_active:
            self.controller.end_step(values.u)
        return q, z, values

    def _free_rk4(self, h: float, n: int, q: np.ndarray, force: LinearForce) -> np.ndarray:
        """The n RK4 substeps of `advance` without a controller or an uncertainty, compiled
        (free_vibration_rk4): the arithmetic of `_rhs` and `_rk4` operation for operation
        (u = 0, Delta = 0 included), so the result is theirs bit for bit
        (tests/test_structure.py)."""
        xa, ya = self.x_axis, self.y_axis
        return free_vibration_rk4(
            np.asarray(q, dtype=float), h, n, self.mass, force.added_mass,
            (xa.free, xa.stiffness, xa.damping), (ya.free, ya.stiffness, ya.damping),
            (force.gx0, force.gy0, force.gx1, force.gy1))  # fmt: skip


@njit(cache=True, inline="always")
def _free_rhs(x, y, vx, vy, s, m, m_a, x_axis, y_axis, g):
    """Structure._rhs without a controller or an uncertainty (u = 0, Delta = 0 kept in its
    sums, so the operations are the same): (x', y', x'', y'') at the fraction s."""
    x_free, kx, cx = x_axis
    y_free, ky, cy = y_axis
    gx0, gy0, gx1, gy1 = g
    gx, gy = gx0 + s * (gx1 - gx0), gy0 + s * (gy1 - gy0)
    ax = ay = 0.0
    if x_free:
        ax = (gx - cx * vx - kx * x) / (m + m_a)
    if y_free:
        ay = (gy + 0.0 + m * 0.0 - cy * vy - ky * y) / (m + m_a)
    return (vx if x_free else 0.0), (vy if y_free else 0.0), ax, ay


@njit(cache=True)
def free_vibration_rk4(q, h, n, m, m_a, x_axis, y_axis, g):
    """n classical RK4 substeps of length h of the free spring-mass system (no controller,
    no uncertainty) under the linear force g = (gx0, gy0, gx1, gy1) over the fluid step;
    x_axis, y_axis = (free, stiffness, damping). The operations of `_rk4` over
    Structure._rhs in their order (no fast-math: none is merged or reordered)."""
    x, y, vx, vy = q[0], q[1], q[2], q[3]
    for k in range(n):
        s, ds = k / n, 1.0 / n
        a1, b1, c1, d1 = _free_rhs(x, y, vx, vy, s, m, m_a, x_axis, y_axis, g)
        a2, b2, c2, d2 = _free_rhs(x + h / 2 * a1, y + h / 2 * b1, vx + h / 2 * c1,
                                   vy + h / 2 * d1, s + ds / 2, m, m_a, x_axis, y_axis, g)
        a3, b3, c3, d3 = _free_rhs(x + h / 2 * a2, y + h / 2 * b2, vx + h / 2 * c2,
                                   vy + h / 2 * d2, s + ds / 2, m, m_a, x_axis, y_axis, g)
        a4, b4, c4, d4 = _free_rhs(x + h * a3, y + h * b3, vx + h * c3, vy + h * d3, s + ds,
                                   m, m_a, x_axis, y_axis, g)
        x = x + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        y = y + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
        vx = vx + h / 6 * (c1 + 2 * c2 + 2 * c3 + c4)
        vy = vy + h / 6 * (d1 + 2 * d2 + 2 * d3 + d4)
    return np.array([x, y, vx, vy])


def _rk4(rhs, t, h, s, ds, q, z, force):
    """One classical RK4 step of length h; s, ds locate it as a fraction of the fluid step."""
    k1q, k1z, _ = rhs(t, q, z, force, s)
    k2q, k2z, _ = rhs(t + h / 2, q + h / 2 * k1q, z + h / 2 * k1z, force, s + ds / 2)
    k3q, k3z, _ = rhs(t + h / 2, q + h / 2 * k2q, z + h / 2 * k2z, force, s + ds / 2)
    k4q, k4z, _ = rhs(t + h, q + h * k3q, z + h * k3z, force, s + ds)
    q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
    z = z + h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
    return q, z


_RENAMED = {"HeldForce": LinearForce, "StageValues": AxisValues}


def __getattr__(name: str):
    if name in _RENAMED:  # deprecated names of 0.1 (they misled: not held, not per stage)
        new = _RENAMED[name]
        warnings.warn(f"vivsim.structure.{name} is deprecated; use {new.__name__}",
                      DeprecationWarning, stacklevel=2)  # fmt: skip
        return new
    raise AttributeError(f"module 'vivsim.structure' has no attribute {name!r}")
