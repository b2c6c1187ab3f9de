"""The scenario file's schema: each component's parameter model, composed.

The sections are declared by the components that own them: the fluid models' keys by
their registry entries (vivsim.fluid.registry: `fluid.grid`, `.cfl`, `.convection`,
`.threads` by the Navier-Stokes model, `fluid.wake` by the wake oscillator), `structure`
by vivsim.body.parameters, `controller` by vivsim.control.parameters (composed from the
controllers' registry), `uncertainty` by vivsim.control.uncertainty. This module adds the
run's own sections (flow, time, output) and the checks that span sections.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, create_model, model_validator

from vivsim.actuation.parameters import ActuatorParameters
from vivsim.actuation.profiles import covered_cells
from vivsim.body.parameters import StructureParameters
from vivsim.common.parameters import NonNegative, Positive, Strict
from vivsim.control.parameters import ControllerParameters
from vivsim.control.uncertainty import UncertaintyParameters
from vivsim.fluid import registry as fluid_registry

#: most time-series samples a run may ask for (time.end / time.sample_every)
MAX_SAMPLES = 1e7


class Flow(Strict):
    reynolds: Positive = Field(description="Reynolds number U D / nu (-)")


def _fluid_section() -> type[Strict]:
    """`fluid`: the model's name, dt, and every registered model's keys (the one model
    whose keys sit at this level is the base class, its validators included)."""
    entries = list(fluid_registry.entries().values())
    names = tuple(e.name for e in entries)
    base = next((e.parameters for e in entries if e.section is None), Strict)
    fields = {
        "model": (Literal[names], Field(names[0], description="fluid model")),
        "dt": (Literal["auto"] | Positive, Field(
            "auto", description="time step (s): auto = from the model's CFL/resolution target")),
    }  # fmt: skip
    for e in entries:
        if e.section is not None:
            fields[e.section] = (e.parameters, Field(default_factory=e.parameters,
                                                     description=e.description))  # fmt: skip
    return create_model("Fluid", __base__=base, __doc__="`fluid`: the model and its keys.",
                        **fields)  # fmt: skip


Fluid = _fluid_section()


class Time(Strict):
    end: Positive = Field(description="end time (s)")
    sample_every: Positive = Field(0.05, description="time-series sampling interval (s)")


class Output(Strict):
    fields_every: NonNegative = Field(5.0, description="field-snapshot interval (s); 0 = none")
    checkpoint_every: NonNegative = Field(20.0, description="checkpoint interval (s); 0 = none")


class Scenario(Strict):
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,99}$")] = Field(
        description="run name, used for the output file name"
    )
    description: str = Field("", description="free text")
    flow: Flow = Field(description="the flow")
    fluid: Fluid = Field(default_factory=Fluid, description="fluid model")
    structure: StructureParameters = Field(description="the spring-mounted cylinder")
    controller: ControllerParameters | None = Field(
        None, description="feedback controller (absent: none)"
    )
    uncertainty: UncertaintyParameters | None = Field(
        None, description="plant uncertainty (absent: none)"
    )
    actuator: ActuatorParameters = Field(
        default_factory=ActuatorParameters,
        description="how the command acts: a force on the body, or the flow (rotation, jets)")
    time: Time = Field(description="run length and sampling")
    output: Output = Field(default_factory=Output, description="snapshots and checkpoints")

    @model_validator(mode="after")
    def _times(self) -> Scenario:
        samples = self.time.end / self.time.sample_every
        if samples > MAX_SAMPLES:
            raise ValueError(
                f"time.sample_every: {self.time.sample_every} gives {samples:.3g} samples over "
                f"time.end = {self.time.end}; at most {MAX_SAMPLES:.0e} are allowed"
            )
        if self.time.sample_every >= self.time.end:
            raise ValueError(
                f"time.sample_every: {self.time.sample_every} must be < time.end ({self.time.end})"
            )
        if self.structure.motion is not None:
            for part in ("controller", "uncertainty"):
                c = getattr(self, part)
                if c is not None and getattr(c, "kind", "") != "none":
                    raise ValueError(f"{part}: not allowed with structure.motion (the motion "
                                     f"is prescribed; nothing responds to a force)")
            if self.structure.motion.start >= self.time.end:
                raise ValueError(f"structure.motion.start: {self.structure.motion.start} must be "
                                 f"< time.end ({self.time.end})")
        if self.controller is not None and self.controller.kind != "none":
            if self.controller.start >= self.time.end:
                raise ValueError(
                    f"controller.start: {self.controller.start} must be < time.end "
                    f"({self.time.end})"
                )
            if "y" not in self.structure.dof:
                raise ValueError(
                    f"controller.kind: '{self.controller.kind}' acts on y, but structure.dof "
                    f"is {self.structure.dof}; add y"
                )
        if self.uncertainty is not None and "y" not in self.structure.dof:
            raise ValueError(f"uncertainty: acts on y, but structure.dof is {self.structure.dof}")
        check_actuator(self)
        if isinstance(self.fluid.dt, float) and self.fluid.dt > self.time.sample_every:
            raise ValueError(
                f"fluid.dt: {self.fluid.dt} must be <= time.sample_every ({self.time.sample_every})"
            )
        return self

    @property
    def controller_kind(self) -> str:
        return "none" if self.controller is None else self.controller.kind


def check_actuator(s: Scenario) -> None:
    """The `actuator` section against the rest: the fluid model must model the wall for a
    flow actuator, the controller must be able to drive it, one limit, and an open-loop
    command only without a controller."""
    a, c = s.actuator, s.controller
    kind = a.kind
    entry = fluid_registry.entry(s.fluid.model)
    if kind not in entry.actuators:
        raise ValueError(f"actuator.kind: '{kind}' is not allowed with fluid.model "
                         f"{entry.name} (it has no model of the wall's velocity); allowed: "
                         f"{', '.join(entry.actuators)}")
    controlled = c is not None and c.kind != "none"
    if controlled and not a.command.is_zero:
        raise ValueError("actuator.command: an open-loop command runs only without a "
                         f"controller; controller.kind is '{c.kind}': remove one of them")
    grid = getattr(s.fluid, "grid", None)
    if kind == "jets" and grid is not None:
        check_slots(a.jets, grid.n_theta)
    if not controlled:
        return
    from vivsim.control import registry as controllers

    allowed = controllers.actuators_of(c.kind)
    if kind not in allowed:
        raise ValueError(f"actuator.kind: '{kind}' cannot be driven by controller.kind "
                         f"'{c.kind}' (its law is designed for a force on the body); allowed: "
                         f"{', '.join(allowed)}")
    if kind == "force":
        if a.limit is not None and c.max_force is not None and a.limit != c.max_force:
            raise ValueError(f"actuator.limit: {a.limit:g} and controller.max_force "
                             f"{c.max_force:g} disagree; give one of them")
        return
    if c.max_force is not None:
        raise ValueError(f"controller.max_force: {c.max_force:g} bounds a force, but "
                         f"actuator.kind is '{kind}'; bound the command with actuator.limit")
    if a.gain is not None and not controllers.takes_gain(c.kind):
        raise ValueError(f"actuator.gain: {a.gain:g} turns a force-designed law's output "
                         f"into the command (pid, lqr); controller.kind '{c.kind}' commands "
                         f"the actuator directly: remove actuator.gain")
    if a.gain is None and controllers.designed_in_force(c):
        raise ValueError(f"actuator.gain: null, but controller.kind '{c.kind}' is designed "
                         f"in force units on the nominal plant; give actuator.gain (the "
                         f"lift per unit command, N/m; e.g. from `vivsim identify`)"
                         + (" or the pid gains in the command's units" if c.kind == "pid"
                            else ""))


def check_slots(jets, n_theta: int) -> None:
    """Each slot must cover two wall cells or more: its profile is resolved at all."""
    for angle in jets.angles:
        cells = covered_cells(n_theta, angle, jets.width)
        if cells < 2:
            raise ValueError(f"actuator.jets.width: {jets.width:g} degrees covers {cells} wall "
                             f"cell(s) of the slot at {angle:g} degrees with fluid.grid.n_theta "
                             f"{n_theta}; allowed: at least 2 (any width > "
                             f"{2 * 360.0 / n_theta:.3g} degrees)")
