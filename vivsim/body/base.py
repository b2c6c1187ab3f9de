"""The body's shared value types: its motion as the fluid sees it, the fluid force over a
step as the structure integrates it, and the algebraic values at one instant."""

from __future__ import annotations

from dataclasses import dataclass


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
