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


def file_digest(path) -> str:
    """sha256 of a file's bytes (an input a scenario names: its content, not its name,
    decides whether a stored result still holds); ScenarioError if it cannot be read."""
    import hashlib
    from pathlib import Path

    from vivsim.common.errors import ScenarioError, one_line

    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
    except OSError as exc:
        raise ScenarioError(f"input file '{one_line(path)}' cannot be read: "
                            f"{exc.strerror or exc}") from None
