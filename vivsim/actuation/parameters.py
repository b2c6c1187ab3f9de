"""`actuator`: the scenario keys of the actuator, declared once here (D = U = rho = 1).

    actuator:
      kind: force | rotation | jets
      limit: null          # bound on |command|, in the command's units
      gain: null           # lift per unit command (N/m per unit), for force-designed laws
      command: {mean, amplitude, frequency}   # open loop, without a controller
      jets: {angles, width, weights}
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from vivsim.common.parameters import NonNegative, Positive, Strict
from vivsim.common.units import UNITS

#: the actuator kinds; the first is the default
KINDS = ("force", "rotation", "jets")
#: the command's unit of each kind
COMMAND_UNITS = {"force": UNITS["force"], "rotation": "1", "jets": "m^2/s"}
#: the kinds that act through the flow (the fluid model must model the wall's velocity)
FLOW_KINDS = ("rotation", "jets")
#: |sum of weights| / sum |weights| below this is zero net mass flux
ZERO_NET_TOLERANCE = 1e-12


class Command(Strict):
    """`actuator.command`: command = mean + amplitude sin(2 pi frequency t)."""

    mean: float = Field(0.0, description="mean of the open-loop command (the command's unit)")
    amplitude: NonNegative = Field(0.0, description="amplitude of the open-loop command "
                                   "(the command's unit)")
    frequency: NonNegative = Field(0.0, description="frequency of the open-loop command (Hz)")

    @property
    def is_zero(self) -> bool:
        return self.mean == 0.0 and self.amplitude == 0.0

    @property
    def peak(self) -> float:
        return abs(self.mean) + self.amplitude


class Jets(Strict):
    """`actuator.jets`: slots on the wall, each with a cosine profile of wall-normal
    velocity (zero at its edges) and flow rate Q_i = weight_i Q."""

    angles: list[float] = Field([90.0, 270.0], min_length=1, description="slot centres, "
                                "degrees from the downstream axis, counter-clockwise")
    width: Positive = Field(10.0, description="angular width of each slot (degrees)")
    weights: list[float] = Field([1.0, -1.0], min_length=1, description="Q_i / Q of each slot; "
                                 "they sum to zero (zero net mass flux) (-)")

    @model_validator(mode="after")
    def _layout(self) -> Jets:
        if len(self.weights) != len(self.angles):
            raise ValueError(f"actuator.jets.weights: {len(self.weights)} weights for "
                             f"{len(self.angles)} angles; give one weight per slot")
        if self.width >= 360.0 / len(self.angles):
            raise ValueError(f"actuator.jets.width: {self.width:g} degrees is too wide for "
                             f"{len(self.angles)} slots; allowed: < {360.0 / len(self.angles):g}")
        total, scale = sum(self.weights), sum(abs(w) for w in self.weights)
        if not scale > 0 or abs(total) > ZERO_NET_TOLERANCE * scale:
            raise ValueError(f"actuator.jets.weights: {self.weights} sum to {total:g}; they must "
                             "sum to 0 (zero net mass flux) and not all be 0")
        centres = sorted(a % 360.0 for a in self.angles)
        for a, b in zip(centres, [*centres[1:], centres[0] + 360.0]):
            if b - a < self.width:
                raise ValueError(f"actuator.jets.angles: the slots at {a:g} and {b % 360:g} "
                                 f"degrees overlap (width {self.width:g}); centres must be at "
                                 "least one width apart")
        return self


class ActuatorParameters(Strict):
    """`actuator`: what the command is and how it acts."""

    kind: Literal[KINDS] = Field(
        KINDS[0], description="force: a force on the body (N/m, the paper's); rotation: "
        "the cylinder spins, command alpha = Omega R / U, counter-clockwise positive (-); "
        "jets: slots on the wall, command the first jet's flow rate Q (m^2/s)")
    limit: Positive | None = Field(
        None, description="bound on abs(command), in the command's unit (force: as "
        "controller.max_force)")
    gain: float | None = Field(
        None, description="lift per unit command of a flow actuator (N/m per unit command): "
        "a controller designed in force units (pid, lqr) commands f / gain (refused with "
        "any other controller, whose output is the command); null: the controller's "
        "output is the command")
    command: Command = Field(default_factory=Command, description="open-loop command "
                             "mean + amplitude sin(2 pi frequency t), without a controller")
    jets: Jets = Field(default_factory=Jets, description="the slots (kind jets)")

    @model_validator(mode="after")
    def _gain(self) -> ActuatorParameters:
        if self.gain is not None and (self.gain == 0.0 or self.kind == "force"):
            what = "0 is not allowed" if self.gain == 0.0 else "only for rotation and jets"
            raise ValueError(f"actuator.gain: {self.gain:g}: {what} (the force actuator's "
                             "gain is 1)")
        return self

    @property
    def acts_on_flow(self) -> bool:
        return self.kind in FLOW_KINDS
