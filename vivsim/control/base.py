"""The controller interface that the structure integrator drives.

A controller acts on the cross-flow (y) axis. It is part of the structure's right-hand
side: at every Runge-Kutta stage inside a fluid step the integrator calls `evaluate`
with the true y, y' at that stage and the lift held at its value measured at the start
of the fluid step (a sensor sample). The controller's own states z (network weights,
estimator states) are integrated together with the structure.

The algebraic loop through the network input u (the NN's inputs are [y, y', u, f_L])
is broken explicitly: the NN sees `u_prev`, the command of the previous fluid step,
held through the step (see `begin_step`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class NominalPlant:
    """What the controller knows of the y axis: y'' = f + b u, f = (f_L - c y' - K y)/m, b = 1/m."""

    mass: float
    stiffness: float
    damping: float = 0.0

    @property
    def b(self) -> float:
        return 1.0 / self.mass

    def f(self, y: float, vy: float, lift: float) -> float:
        return (lift - self.damping * vy - self.stiffness * y) / self.mass


@dataclass(frozen=True)
class ControlOutput:
    u: float  #: control force f_C (N/m), after saturation
    delta_hat: float  #: the controller's estimate of the uncertainty (m/s^2); 0 for smc
    dz: np.ndarray  #: time derivative of the controller state z


@runtime_checkable
class Controller(Protocol):
    kind: str
    #: time (s) the controller switches on; before it u = 0 and z is frozen
    start: float
    #: length of the state vector z
    n_states: int

    def initial_state(self, y: float = 0.0, vy: float = 0.0) -> np.ndarray:
        """z at switch-on, from the y, y' measured then (W_hat = 0, y_hat = y, y_hat' = y')."""

    def begin_step(self, t: float, y: float, vy: float, lift: float, z: np.ndarray) -> None:
        """Called once per fluid step before the stages: latch the sensor sample (lift,
        sensor noise) and the previous command that the NN sees as its input u."""

    def evaluate(self, t: float, y: float, vy: float, z: np.ndarray) -> ControlOutput:
        """Control command and dz/dt at one integration stage (pure in its arguments
        and the latched sample)."""

    def end_step(self, u: float) -> None:
        """Called once per fluid step after it with the command at the step's end."""

    def state(self) -> dict[str, np.ndarray]:
        """Everything besides z that a checkpoint needs (u_prev, latched noise, RNG state)."""

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Inverse of `state()`."""
