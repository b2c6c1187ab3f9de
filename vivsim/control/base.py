"""The controller interface that the structure integrator drives.

A controller acts on the cross-flow (y) axis. It is part of the structure's right-hand
side: at every Runge-Kutta stage inside a fluid step the integrator calls `evaluate` with
the measured y, y' and lift f_L at that stage. Its own states z (network weights,
estimator, filters) are integrated together with the structure.

What the controller senses (time-consistent, so the closed loop converges as dt -> 0):
- y, y' at the stage (plus optional sensor noise, drawn once per fluid step);
- f_L at the stage: the fluid force the body feels at that instant, G(t) - m_a y'', with
  G the step's force history (vivsim.body.spring). The command depends on f_L (it cancels
  it) and f_L on the command through the added mass, an algebraic loop that the
  structure resolves exactly: the command is affine in f_L with slope
  `ControlOutput.du_dlift` (vivsim.body.spring.SpringMountedCylinder.resolve_lift);
- the network's own inputs u and f_L either through a low-pass filter (controller states:
  no algebraic loop) or, in the paper variant, sampled at the start of the fluid step.

What any controller, built in or a plug-in (vivsim.control.plugins), implements: the
attributes `kind`, `start`, `n_states` and every method of `Controller` below. The
structure calls, per fluid step once switched on: `begin_step`, then `evaluate` at each RK
stage (pure: the same arguments give the same output; `dz` of length n_states, or None
when rates=False), then `end_step`. `initial_state` gives z at switch-on; `state`/`restore`
hold everything else a checkpoint needs (a resumed run must equal a straight one bit for
bit); `recorded_sizes`/`recorded` may be empty, `weights` None. A command that uses the
sensed lift must report du/df_L in `ControlOutput.du_dlift` (e.g. -1 for -f_L), else 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from pydantic import Field

from vivsim.common.parameters import NonNegative, Positive, Strict
from vivsim.common.units import UNITS


@dataclass(frozen=True)
class NominalPlant:
    """What the controller knows of the y axis: y'' = f + b u, f = (f_L - c y' - K y)/m, b = 1/m."""

    mass: float
    stiffness: float
    damping: float = 0.0

    @property
    def b(self) -> float:
        return 1.0 / self.mass

    @property
    def omega_n(self) -> float:
        """Natural angular frequency in vacuum sqrt(K/m) (rad/s)."""
        return math.sqrt(self.stiffness / self.mass)

    def f(self, y: float, vy: float, lift: float) -> float:
        return (lift - self.damping * vy - self.stiffness * y) / self.mass


#: the paper's cylinder: m = 1.571 kg/m, K = 2.48 N/m^2 (Ur = 5 at U = 1 m/s, D = 1 m)
PAPER_PLANT = NominalPlant(mass=1.571, stiffness=2.48)


def controllability_determinant(b: float, actuator_fraction: float = 0.0) -> float:
    """det M = -(b (1 + actuator_fraction))^2, the closed form of the Lie-bracket matrix
    M = [g, [f, g]] of the y axis (vivsim.control.controllability derives it with sympy;
    a test checks the two agree): zero only when the actuator is lost."""
    return -((b * (1.0 + actuator_fraction)) ** 2)


@dataclass(frozen=True)
class ControlOutput:
    u: float  #: control force f_C (N/m), after saturation
    delta_hat: float  #: the controller's estimate of the uncertainty (m/s^2); 0 for smc
    dz: np.ndarray  #: time derivative of the controller state z
    #: du/df_L at fixed z: -1 for the cancelling law (0 while saturated); the structure
    #: uses it to resolve the added-mass loop through the sensed lift
    du_dlift: float = 0.0


@runtime_checkable
class Controller(Protocol):
    kind: str
    #: time (s) the controller switches on (the body's `switch_on`); before it u = 0 and z
    #: is frozen, and `evaluate` is not called
    start: float
    #: length of the state vector z
    n_states: int

    def initial_state(self, y: float = 0.0, vy: float = 0.0, lift: float = 0.0) -> np.ndarray:
        """z at switch-on, from the y, y' and f_L measured then."""

    def begin_step(self, t: float, y: float, vy: float, lift: float, z: np.ndarray) -> None:
        """Called once per fluid step before the stages with the state and lift at its
        start: draws the step's sensor noise and latches sampled inputs."""

    def evaluate(
        self, t: float, y: float, vy: float, lift: float, z: np.ndarray, rates: bool = True
    ) -> ControlOutput:
        """Control command and dz/dt at one integration stage (pure in its arguments and
        what `begin_step` latched); rates=False may leave dz None (a trial command)."""

    def end_step(self, u: float) -> None:
        """Called once per fluid step after it with the command at the step's end."""

    def weights(self, z: np.ndarray) -> np.ndarray | None:
        """The network weights W_hat inside z (None for a controller without a network)."""

    def recorded_sizes(self) -> dict[str, int]:
        """The states a run records at each sample, name -> width; the names are
        vivsim.output.schema.CONTROLLER_STATES' (e.g. {"w_hat": n})."""

    def recorded(self, z: np.ndarray) -> dict[str, np.ndarray]:
        """The values of `recorded_sizes()`' states in z."""

    def state(self) -> dict[str, np.ndarray]:
        """Everything besides z that a checkpoint needs (u_prev, latched noise, RNG state)."""

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Inverse of `state()`."""


#: default switch-on time (s): the paper's t = 100 s
DEFAULT_START = 100.0


class CommonKeys(Strict):
    """The `controller` keys every kind reads (vivsim.control.parameters adds `kind`, the
    kinds' own keys and `options`)."""

    start: NonNegative = Field(DEFAULT_START, description="switch-on time (s)")
    max_force: Positive | None = Field(
        None, description=f"actuator saturation: abs(u) <= max_force ({UNITS['force']})"
    )
    sensor_noise: NonNegative = Field(0.0, description="std of noise on measured y (m), y' (m/s)")


@dataclass(frozen=True)
class ControllerEntry:
    """A controller kind as the registry (vivsim.control.registry) knows it: how it is
    built from the scenario's `controller` section on the nominal plant, the keys it adds
    to that section, and what it records."""

    kind: str
    #: build(controller section, NominalPlant) -> Controller
    build: Callable[[Any, NominalPlant], Controller]
    #: the `controller` keys it reads beyond the common ones: name -> (type, pydantic Field);
    #: kinds that share keys (the sliding-mode family) give the same objects
    keys: dict = field(default_factory=dict)
    #: check(section): a ValueError (one line) for a section this kind cannot run
    check: Callable[[Any], None] | None = None
    #: floats the kind records per sample (its network weights), for the cost estimate
    recorded_floats: Callable[[Any], int] = lambda c: 0
    #: warnings(controller, minimum damping ratio) -> one-line warnings about the built
    #: controller's loops (vivsim.scenario.physics); they never change a result
    warnings: Callable[[Any, float], list[str]] | None = None
    #: inputs(section): the files the section names, key -> content digest (the scenario's
    #: hash covers them: vivsim.scenario.files.scenario_inputs)
    inputs: Callable[[Any], dict] | None = None
    #: the actuator kinds (vivsim.actuation) the law can drive: a law built on the force
    #: input of the paper's plant (sliding mode, the networks) drives the force alone
    actuators: tuple[str, ...] = ("force",)
    #: designed_in_force(section): whether the law's output is a force designed on the
    #: nominal plant (a flow actuator then needs actuator.gain to turn it into a command)
    designed_in_force: Callable[[Any], bool] = lambda c: False
    #: whether the law's output may be a force that actuator.gain turns into a flow
    #: actuator's command (pid, lqr); any other law's output is the command itself
    takes_gain: bool = False
