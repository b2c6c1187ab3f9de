"""The body: its protocol, its registry entry, and the shared value types (its motion as
the fluid sees it, the fluid force over a step as the body integrates it, the algebraic
values at one instant)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class BodyMotion:
    """Rigid-body translation of the cylinder centre (inertial frame), SI units."""

    x: float = 0.0
    y: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    ax: float = 0.0
    ay: float = 0.0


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


@runtime_checkable
class Body(Protocol):
    """What the time loop needs from the body: the spring-mounted cylinder
    (vivsim.body.spring) or a prescribed motion (vivsim.body.motion).

    The state vector q is [x, y, vx, vy] (m, m/s); z is the controller's state (empty
    without one). `advance` takes the fluid force over the step (LinearForce: G = F + m_a
    a*, its added-mass part implicit) and the lift the body felt at the step's start."""

    #: the controller acting on the cross-flow axis, or None
    controller: Any

    @property
    def controller_active(self) -> bool:
        """Whether the controller acts (after `switch_on`)."""

    def initial(self) -> tuple[np.ndarray, AxisValues]:
        """q and the algebraic values at t = 0, before the first step."""

    def switch_on(self, y: float, vy: float, lift: float) -> np.ndarray:
        """Switch the controller on from the state measured now; returns its initial z."""

    def restore_active(self, active: bool) -> None:
        """Set the switch-on state of a restored run."""

    def values(self, t: float, q: np.ndarray, z: np.ndarray, force: LinearForce,
               s: float = 0.0) -> AxisValues:  # fmt: skip
        """The algebraic values at (q, z), at the fraction s of the step."""

    def advance(self, t: float, dt: float, q: np.ndarray, z: np.ndarray, force: LinearForce,
                lift: float) -> tuple[np.ndarray, np.ndarray, AxisValues]:  # fmt: skip
        """q, z and the values at t + dt."""

    def exact(self, t: float) -> tuple[np.ndarray, float, float] | None:
        """(q, ax, ay) at any t where the motion is known in closed form (a prescribed
        motion: samples take it instead of interpolating); None for a free body."""

    @property
    def steady_from(self) -> float | None:
        """The time from which a prescribed motion is a pure sinusoid (its metrics' window
        starts there); None for a free body."""


@dataclass(frozen=True)
class BodyEntry:
    """A body in the registry (vivsim.body.registry): which `structure` it is, and how it
    is built from that section, the derived plant values, the flow's Re and the control."""

    name: str
    #: whether this entry is the body a `structure` section describes
    selects: Callable[[Any], bool]
    #: build(structure, derived, reynolds, controller, uncertainty) -> Body
    build: Callable[..., Body]
