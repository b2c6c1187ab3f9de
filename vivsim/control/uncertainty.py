"""Model uncertainty and disturbance (paper table 'Values of Applied Uncertainties').

The true plant is y'' = f + b u + Delta with Delta = Delta1(y) + Delta2 u + Delta3(t), switched on
at `start`; the controller never sees it. Defaults are the paper's values with its plant
(K = 2.48 N/m^2, b = 1/1.571 m/kg; `base.PAPER_PLANT`). `UncertaintyParameters` is the
scenario's `uncertainty` section and owns the defaults; `Uncertainty` is the runtime term.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pydantic import Field, model_validator

from vivsim.common.parameters import NonNegative, Strict, default_of
from vivsim.control.base import PAPER_PLANT


class DisturbanceParameters(Strict):
    amplitude: float = Field(0.5, description="Delta3 amplitude (m/s^2)")
    angular_frequency: NonNegative = Field(math.pi / 2, description="Delta3 angular freq (rad/s)")


class UncertaintyParameters(Strict):
    """`uncertainty`: the paper's table 'Values of Applied Uncertainties'."""

    start: NonNegative = Field(105.0, description="switch-on time (s)")
    stiffness_fraction: float = Field(-0.2, description="Delta1 = fraction * K * y (-)")
    actuator_fraction: float = Field(
        -0.2, description="Delta2 = fraction * b (-); -1 = no actuator"
    )
    disturbance: DisturbanceParameters = Field(
        default_factory=DisturbanceParameters, description="Delta3(t)"
    )

    @model_validator(mode="after")
    def _controllable(self) -> UncertaintyParameters:
        if self.actuator_fraction <= -1.0:
            raise ValueError(
                f"uncertainty.actuator_fraction: {self.actuator_fraction} leaves no actuator "
                "(det M = -(b + Delta2)^2 = 0 at -1, reversed below); allowed: > -1"
            )
        return self


def _default(name: str, model=UncertaintyParameters):
    return default_of(model, name)


@dataclass(frozen=True)
class Uncertainty:
    """Delta(t, y, u) in m/s^2, zero before `start`.

    - Delta1 = stiffness_fraction * K * y. Taken literally from the paper, which writes
      Delta1 = -0.2 K y as an acceleration term although K y is a force (N/m); a consistent
      '20 % stiffness error' would be -0.2 K y / m. With m = 1.571 the literal term is
      1.571 times larger.
    - Delta2 = actuator_fraction * b (the term added is Delta2 * u): -0.2 b is a 20 % loss of
      actuator effectiveness; actuator_fraction = -1 removes the actuator.
    - Delta3 = amplitude * sin(angular_frequency * t), an external disturbance.
    """

    start: float = _default("start")
    stiffness_fraction: float = _default("stiffness_fraction")
    actuator_fraction: float = _default("actuator_fraction")
    amplitude: float = _default("amplitude", DisturbanceParameters)
    angular_frequency: float = _default("angular_frequency", DisturbanceParameters)
    stiffness: float = PAPER_PLANT.stiffness
    b: float = PAPER_PLANT.b

    @classmethod
    def from_parameters(cls, p: UncertaintyParameters, stiffness: float, b: float) -> Uncertainty:
        """The runtime term of a scenario's `uncertainty` on the plant (K, b)."""
        d = p.disturbance
        return cls(p.start, p.stiffness_fraction, p.actuator_fraction, d.amplitude,
                   d.angular_frequency, stiffness, b)  # fmt: skip

    def components(self, t: float, y: float, u: float) -> tuple[float, float, float]:
        """(Delta1, Delta2 * u, Delta3): the three parts that sum to `delta`."""
        if t < self.start:
            return 0.0, 0.0, 0.0
        return (
            self.stiffness_fraction * self.stiffness * y,
            self.actuator_fraction * self.b * u,
            self.amplitude * math.sin(self.angular_frequency * t),
        )

    def delta(self, t: float, y: float, u: float) -> float:
        d1, d2u, d3 = self.components(t, y, u)
        return d1 + d2u + d3
