"""The base of every component's parameter model (pydantic), and shared field types.

Each component declares its scenario keys once, in its own module, as a `Strict` model:
the fluid models (vivsim.fluid.navier_stokes.parameters, vivsim.fluid.wake_oscillator), the
structure (vivsim.body.spring), the controllers (vivsim.control.parameters) and the
uncertainty (vivsim.control.uncertainty). vivsim.scenario composes them into the scenario
file's schema, and vivsim.scenario.key_table generates the README's key table from it.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field


class Strict(BaseModel):
    """Unknown keys rejected, no str -> number coercion, no NaN/inf, immutable."""

    model_config = ConfigDict(
        extra="forbid", strict=True, allow_inf_nan=False, populate_by_name=True, frozen=True
    )


Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


def default_of(model: type[BaseModel], name: str):
    """The declared default of one field (for runtime classes that share the model's)."""
    return model.model_fields[name].get_default(call_default_factory=True)
