"""Model uncertainty and disturbance (paper table 'Values of Applied Uncertainties').

The true plant is y'' = f + b u + Delta with Delta = Delta1(y) + Delta2 u + Delta3(t), switched on
at `start`; the controller never sees it. Defaults are the paper's values with its plant
(K = 2.48 N/m, b = 1/1.571 kg^-1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Uncertainty:
    """Delta(t, y, u) in m/s^2, zero before `start`.

    - Delta1 = stiffness_fraction * K * y. Taken literally from SPEC: the paper writes
      Delta1 = -0.2 K y as an acceleration term although K y is a force (N/m); a consistent
      '20 % stiffness error' would be -0.2 K y / m. With m = 1.571 the literal term is
      1.571 times larger.
    - Delta2 = actuator_fraction * b (the term added is Delta2 * u): -0.2 b is a 20 % loss of
      actuator effectiveness; actuator_fraction = -1 removes the actuator.
    - Delta3 = amplitude * sin(angular_frequency * t), an external disturbance.
    """

    start: float = 105.0
    stiffness_fraction: float = -0.2
    actuator_fraction: float = -0.2
    amplitude: float = 0.5
    angular_frequency: float = math.pi / 2
    stiffness: float = 2.48
    b: float = 1.0 / 1.571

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
