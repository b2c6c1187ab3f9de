"""The fluid-model interface that the time loop (vivsim.simulation) drives.

A fluid model advances the flow around the cylinder by one time step given the body's
motion and returns the fluid force on the body in the inertial frame. Implementations:
`vivsim.fluid.wake_oscillator.WakeOscillator` (reduced-order) and
`vivsim.fluid.navier_stokes.NavierStokes` (CFD).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from vivsim.body.base import BodyMotion


@dataclass(frozen=True)
class FluidForces:
    """Fluid force on the cylinder per unit span (N/m), inertial frame.

    `added_mass` (kg/m) is the linearised sensitivity -dF/da of the returned force to the
    body's acceleration about the acceleration the step assumed (`BodyMotion.ax/ay` of the
    step). The structure integrator treats that part implicitly,
    (m + m_a) a = F + m_a a_assumed + ..., which keeps the staggered coupling stable at
    low mass ratio. A model whose force does not depend on acceleration returns 0.
    """

    fx: float
    fy: float
    added_mass: float = 0.0
    #: largest CFL number of the step (0 for models without a grid)
    cfl: float = 0.0
    #: where in the step the force applies, as a fraction of dt: 1 = at t + dt; 0.5 = at the
    #: midpoint, e.g. a projection method whose pressure is p^(n+1/2)
    time: float = 1.0
    #: the acceleration the force was computed for, when the model used another one than
    #: `BodyMotion.ax/ay` of the step (e.g. extrapolated to the midpoint); None = that one
    assumed_ax: float | None = None
    assumed_ay: float | None = None


@runtime_checkable
class FluidModel(Protocol):
    """What the time loop needs from a fluid model: every phase it calls, in the order of
    a step (vivsim.simulation.Simulation.step). `FluidModelBase` gives the optional
    phases (set_time_step, initial_force, correct, fields, grid) no-op defaults."""

    #: short name written to the output file ("wake-oscillator", "navier-stokes")
    name: str

    def stable_dt(self) -> float:
        """Time step the model wants (s): the CFL target for CFD, a resolution rule otherwise."""

    def advance(self, t: float, dt: float, body: BodyMotion) -> FluidForces:
        """Advance the flow from t to t + dt.

        `body` is the cylinder's motion at time t (the start of the step); a model may
        extrapolate it to t + dt. Returns the force at t + dt.
        """

    def state(self) -> dict[str, np.ndarray]:
        """All prognostic state (fields, multistep history) as named arrays, for checkpoints."""

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Inverse of `state()`: continue bit-for-bit from a checkpoint."""

    def fields(self) -> dict[str, np.ndarray] | None:
        """Snapshot fields for output ({"vorticity", "pressure"} on the grid), or None."""

    def grid(self) -> dict[str, np.ndarray] | None:
        """Grid coordinates for output ({"r", "theta"} cell centres), or None."""

    def settings(self) -> dict[str, float | int | str]:
        """Resolved model settings written to the output file's root attributes."""

    def set_time_step(self, dt: float) -> None:
        """Fix the run's dt before the first step (factor operators that depend on it)."""

    def initial_force(self, body: BodyMotion) -> FluidForces | None:
        """The force at t = 0 for the initial body state, where the model knows it (a
        reduced model does; a CFD impulsive start does not: None)."""

    def correct(self, body: BodyMotion) -> None:
        """Take the body's true end-of-step motion in place of the one `advance` assumed."""


class FluidModelBase:
    """No-op defaults of the optional phases of `FluidModel`; models inherit them."""

    name = "fluid"

    def set_time_step(self, dt: float) -> None:
        return None

    def initial_force(self, body: BodyMotion) -> FluidForces | None:
        return None

    def correct(self, body: BodyMotion) -> None:
        return None

    def fields(self) -> dict[str, np.ndarray] | None:
        return None

    def grid(self) -> dict[str, np.ndarray] | None:
        return None
