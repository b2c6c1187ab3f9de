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
        if isinstance(self.fluid.dt, float) and self.fluid.dt > self.time.sample_every:
            raise ValueError(
                f"fluid.dt: {self.fluid.dt} must be <= time.sample_every ({self.time.sample_every})"
            )
        return self

    @property
    def controller_kind(self) -> str:
        return "none" if self.controller is None else self.controller.kind


