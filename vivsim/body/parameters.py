"""`structure`: the spring-mounted cylinder's keys, or the prescribed motion that replaces
its springs (vivsim.body.motion), declared once here (per metre of span; vivsim.common.units)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from vivsim.body.motion import MotionParameters
from vivsim.common.parameters import Positive, Strict
from vivsim.common.units import UNITS


class Initial(Strict):
    x: float = Field(0.0, description="initial in-line displacement (m)")
    y: float = Field(0.0, description="initial cross-flow displacement (m)")
    vx: float = Field(0.0, description="initial in-line velocity (m/s)")
    vy: float = Field(0.0, description="initial cross-flow velocity (m/s)")


#: the keys of the spring-mass system, which a prescribed motion leaves without meaning
SPRING_KEYS = ("mass", "mass_ratio", "stiffness", "reduced_velocity", "damping_ratio",
               "frequency_ratio", "initial", "substeps")  # fmt: skip


class StructureParameters(Strict):
    """`structure`: the spring-mounted cylinder (per metre of span; vivsim.common.units), or its
    prescribed motion (`motion`, vivsim.body.motion): then dof is [] or absent."""

    dof: list[Literal["x", "y"]] = Field(
        description="free degrees of freedom: [x, y], [y] or []; [] or absent with motion"
    )
    mass: Positive | None = Field(None, description=f"mass m, per metre of span ({UNITS['mass']})")
    mass_ratio: Positive | None = Field(None, description="m* = m / (rho pi D^2 / 4) (-)")
    stiffness: Positive | None = Field(
        None,
        description=f"spring stiffness K of the y axis, per metre of span ({UNITS['stiffness']})",
    )
    reduced_velocity: Positive | None = Field(None, description="Ur = U / (f_n D) (-)")
    damping_ratio: Annotated[float, Field(ge=0, lt=1)] = Field(
        0.0, description="structural damping ratio zeta, both axes (-)"
    )
    frequency_ratio: Positive = Field(1.0, description="f_n,x / f_n,y (-)")
    initial: Initial = Field(default_factory=Initial, description="initial state")
    substeps: Annotated[int, Field(ge=1, le=1000)] = Field(
        4, description="RK4 sub-steps of the structure per fluid step (-)"
    )
    motion: MotionParameters | None = Field(
        None, description="prescribed motion in place of the springs (absent: none)"
    )

    @model_validator(mode="before")
    @classmethod
    def _motion_without_dof(cls, data):
        """With a motion, an absent dof means []: nothing is integrated."""
        if isinstance(data, dict) and data.get("motion") is not None and "dof" not in data:
            data = {**data, "dof": []}
        return data

    @model_validator(mode="after")
    def _mass_and_stiffness(self) -> StructureParameters:
        if self.motion is not None:
            if self.dof:
                raise ValueError(f"structure.motion: prescribes the motion, so dof must be [] "
                                 f"or absent, not {self.dof}")  # fmt: skip
            spring = [k for k in SPRING_KEYS if k in self.model_fields_set]
            if spring:
                raise ValueError(f"structure.motion: prescribes the motion; remove "
                                 f"'{spring[0]}' (a spring-mass key, it would be ignored)")
        if len(set(self.dof)) != len(self.dof):
            raise ValueError(f"structure.dof: {self.dof} repeats an axis; allowed: [x, y], [y], []")
        for a, b in (("mass", "mass_ratio"), ("stiffness", "reduced_velocity")):
            if getattr(self, a) is not None and getattr(self, b) is not None:
                raise ValueError(f"structure: both '{a}' and '{b}' given; give one of them")
            if self.dof and getattr(self, a) is None and getattr(self, b) is None:
                raise ValueError(f"structure: '{a}' or '{b}' is required when dof is {self.dof}")
        return self
