"""`fluid.wake`: the wake oscillator's coefficients, declared once here (Facchinetti, de
Langre & Biolley 2004, section 4; vivsim.fluid.wake_oscillator.model), and its time step."""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field, PrivateAttr, model_validator

from vivsim.common.parameters import NonNegative, Positive, Strict, file_digest
from vivsim.common.units import DIAMETER, FREESTREAM_VELOCITY
from vivsim.fluid.wake_oscillator.calibration_files import AUTO

#: fluid steps per shedding period for dt: auto
STEPS_PER_PERIOD = 250


class CouplingTable(Strict):
    """`fluid.wake.coupling_by_ur`: the coupling A at given reduced velocities."""

    ur: list[Positive] = Field(min_length=2, description="reduced velocities, increasing (-)")
    A: list[Positive] = Field(min_length=2, description="the coupling A at each of them (-)")

    @model_validator(mode="after")
    def _same_length_increasing(self):
        if len(self.A) != len(self.ur):
            raise ValueError(f"fluid.wake.coupling_by_ur: A has {len(self.A)} values, ur "
                             f"{len(self.ur)}: give one A per Ur")  # fmt: skip
        if any(b <= a for a, b in zip(self.ur, self.ur[1:])):
            raise ValueError(f"fluid.wake.coupling_by_ur: ur must increase strictly, got "
                             f"{self.ur}")  # fmt: skip
        return self

    def at(self, reduced_velocity: float) -> float:
        """A at this Ur: linear in log A between the points, constant beyond the ends."""
        return float(np.exp(np.interp(reduced_velocity, self.ur, np.log(self.A))))


#: scenario keys that set the coupling themselves: a calibration's table then stays out
_OWN_COUPLING = ("A", "A_exponent", "coupling_by_ur")


class WakeOscillatorParameters(Strict):
    """`fluid.wake`: Facchinetti, de Langre & Biolley (2004) coefficients (section 4)."""

    epsilon: Positive = Field(0.3, description="van der Pol parameter (-)")
    A: Positive = Field(12.0, description="acceleration-coupling coefficient (-)")
    cl0: Positive = Field(0.3, description="lift amplitude of the fixed cylinder (-)")
    strouhal: Positive = Field(0.2, description="Strouhal number f_s D / U (-)")
    cd0: Positive = Field(1.32, description="mean drag coefficient of the fixed cylinder (-)")
    added_mass_coefficient: NonNegative = Field(1.0, description="potential-flow C_M (-)")
    stall: NonNegative = Field(0.8, description="fluid-damping stall parameter gamma (-)")
    A_exponent: float = Field(
        0.0, ge=-10, le=10, description="A scales as (Ur / reference_reduced_velocity)^this (-)"
    )
    epsilon_exponent: float = Field(
        0.0, ge=-10, le=10,
        description="epsilon scales as (Ur / reference_reduced_velocity)^this (-)",
    )  # fmt: skip
    reference_reduced_velocity: Positive = Field(
        5.0, description="Ur at which A and epsilon take their given values (-)"
    )
    coupling_by_ur: CouplingTable | None = Field(
        None,
        description="A at given Ur, {ur: [...], A: [...]}, instead of the power law (moving "
        "body); written by `vivsim calibrate`",
    )
    calibration: str | None = Field(
        AUTO,
        description="coefficient file of `vivsim calibrate` (a path, or a packaged name: "
        "paper-re150) whose values fill the coefficients not set here; auto = the packaged "
        "one whose validity covers the scenario's Re, m* and dof (else the generic "
        "coefficients, with a warning); null = the generic coefficients",
    )
    #: whether the coefficients are `auto`'s choice for a scenario (`resolved`): then
    #: `calibration` holds what it picked, a packaged name or None (none covers it)
    _auto: bool = PrivateAttr(False)

    @model_validator(mode="before")
    @classmethod
    def _fill_from_calibration(cls, data):
        """A calibration's coefficients, under the ones the scenario sets itself (`auto` is
        resolved by the scenario: `resolved`)."""
        if isinstance(data, dict) and data.get("calibration") not in (None, AUTO):
            from vivsim.fluid.wake_oscillator.calibration_files import calibration_coefficients

            try:
                filled = calibration_coefficients(data["calibration"])
            except ValueError as exc:  # the scenario key, for the one-line error
                raise ValueError(f"fluid.wake.calibration: {exc}") from None
            if any(k in data for k in _OWN_COUPLING):  # the scenario's coupling wins
                filled.pop("coupling_by_ur", None)
            return {**filled, **data}
        return data

    @property
    def picked_by_auto(self) -> bool:
        """`auto` chose these coefficients for the scenario (`calibration` names its pick)."""
        return self._auto and self.calibration is not None

    @property
    def auto_found_none(self) -> bool:
        """`auto` found no packaged calibration that covers the scenario: generic coefficients."""
        return self._auto and self.calibration is None

    def resolved(self, flow, active: bool) -> WakeOscillatorParameters:
        """`auto` resolved for the scenario's flow (Re, m* and dof, vivsim.fluid.base.Flow):
        `calibration` becomes the packaged calibration that covers it (which fills the
        coefficients not set here) or None, as if named. The keys set stay the scenario's
        own, without `calibration`, so that an override (of Re, say) picks again. For
        another fluid model (`active` False) nothing is picked: None, as before `auto`."""
        if self.calibration != AUTO:
            return self
        from vivsim.fluid.wake_oscillator.calibration_files import pick_packaged

        own_keys = set(self.model_fields_set) - {"calibration"}
        picked = pick_packaged(flow.reynolds, flow.mass_ratio, flow.dof) if active else None
        out = type(self).model_validate(
            {**self.model_dump(include=own_keys, by_alias=True), "calibration": picked}
        )
        out._auto = active
        object.__setattr__(out, "__pydantic_fields_set__", own_keys)  # frozen: set once here
        return out

    def inputs(self) -> dict[str, str]:
        """The calibration file's content digest (scenario.files.scenario_inputs)."""
        if self.calibration in (None, AUTO):
            return {}
        from vivsim.fluid.wake_oscillator.calibration_files import calibration_path

        return {"calibration": file_digest(calibration_path(self.calibration))}

    def at_reduced_velocity(self, reduced_velocity: float) -> tuple[float, float]:
        """(A, epsilon) at the structure's Ur: A from coupling_by_ur where given, else both
        from their power laws (a fixed cylinder, Ur = inf: the given values)."""
        if not math.isfinite(reduced_velocity):
            return self.A, self.epsilon
        ratio = reduced_velocity / self.reference_reduced_velocity
        epsilon = self.epsilon * ratio**self.epsilon_exponent
        if self.coupling_by_ur is not None:
            return self.coupling_by_ur.at(reduced_velocity), epsilon
        return self.A * ratio**self.A_exponent, epsilon


def shedding_angular_frequency(strouhal: float) -> float:
    """Omega_f = 2 pi St U / D (rad/s)."""
    return 2 * math.pi * strouhal * FREESTREAM_VELOCITY / DIAMETER


def resolution_time_step(strouhal: float) -> float:
    """dt: auto, a shedding period over STEPS_PER_PERIOD (s)."""
    return 2 * math.pi / shedding_angular_frequency(strouhal) / STEPS_PER_PERIOD
