"""The controllers' scenario keys (`controller`), with their defaults, declared once.

The gains default to the paper's table 'Controller Parameters' (Ilbeigi et al. 2025);
k_SE defaults to the variant's rule (vivsim.control.variants). The allowed `kind` values
are the registry's (vivsim.control.CONTROLLER_KINDS).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from ..parameters import NonNegative, Positive, Strict
from ..units import UNITS
from .variants import DEFAULT_VARIANT, SCALINGS, VARIANTS, resolve_variant

#: the registry's kinds; "none" is free vibration (no controller is built)
CONTROLLER_KINDS: tuple[str, ...] = ("none", "smc", "nn-simple", "nn-composite")
#: kinds whose controller has an RBF network (and records its weights)
NETWORK_KINDS: tuple[str, ...] = ("nn-simple", "nn-composite")
#: default switch-on time (s): the paper's t = 100 s
DEFAULT_START = 100.0


def _variant_default(name: str) -> str:
    """'; null = the variant's (robust X, paper Y)' from the one table of variant settings."""
    values = ", ".join(f"{v} {getattr(row, name)}" for v, row in VARIANTS.items())
    return f"; null = the variant's ({values})"


class Gains(Strict):
    """The paper's table 'Controller Parameters'."""

    Gamma: NonNegative = Field(1.5, description="learning rate of the network (-)")
    lambda_: Positive = Field(12.0, alias="lambda", description="sliding-surface slope (1/s)")
    k_C: Positive = Field(1.5, description="controller gain (1/s)")
    lambda_D: NonNegative = Field(0.01, description="estimator sliding-surface slope (1/s)")
    k_SE: NonNegative | None = Field(
        None,
        description="state-estimation gain (1/s); null = the variant's (paper 0.01, robust "
        "k_C)",
    )
    k_D: NonNegative = Field(6.0, description="estimation weight in the composite update (-)")

    def as_dict(self) -> dict[str, float | None]:
        return self.model_dump(by_alias=True)


#: the paper's k_SE (its table), used by the paper variant when the scenario gives none
PAPER_K_SE = 0.01
#: every gain's default, by its scenario name (k_SE: None = the variant's rule)
DEFAULT_GAINS: dict[str, float | None] = Gains().as_dict()


class Network(Strict):
    neurons: Annotated[int, Field(ge=1, le=10000)] = Field(15, description="RBF neurons n (-)")
    seed: Annotated[int, Field(ge=0)] = Field(1, description="seed of centres and widths (-)")
    scaling: Literal[SCALINGS] | None = Field(
        None,
        description="input scales and centres: plant = from this scenario's plant and flow, "
        "paper = the paper case's fixed magnitudes" + _variant_default("scaling"),
    )
    input_filter: NonNegative | None = Field(
        None,
        description="time constant of the low-pass filter on the network's u and f_L inputs "
        "(s); 0 = sampled at each fluid step's start" + _variant_default("input_filter"),
    )


class Adaptation(Strict):
    leakage: NonNegative | None = Field(
        None,
        description="e-modification nu in W' = Gamma (mu eps - nu abs(eps) W) (-); 0 = the "
        "paper's law" + _variant_default("leakage"),
    )
    anti_windup: bool | None = Field(
        None,
        description="learn from the augmented error s - chi (no wind-up under saturation)"
        + _variant_default("anti_windup"),
    )


class ControllerParameters(Strict):
    """`controller`: the feedback controller of the cross-flow axis."""

    kind: Literal[CONTROLLER_KINDS] = Field("none", description="controller")
    variant: Literal[tuple(VARIANTS)] = Field(
        DEFAULT_VARIANT,
        description="robust = soft switch-on, e-modification, anti-windup, filtered network "
        "inputs, scenario-derived scales; paper = the paper's literal set-up",
    )
    start: NonNegative = Field(DEFAULT_START, description="switch-on time (s)")
    soft_start: NonNegative | None = Field(
        None,
        description="rate of the soft switch-on reference in units of omega_n (-); 0 = step "
        "switch-on" + _variant_default("soft_start"),
    )
    gains: Gains = Field(default_factory=Gains, description="controller gains (paper table)")
    network: Network = Field(default_factory=Network, description="RBF network")
    adaptation: Adaptation = Field(
        default_factory=Adaptation, description="robustness of the learning law"
    )
    max_force: Positive | None = Field(
        None, description=f"actuator saturation: abs(u) <= max_force ({UNITS['force']})"
    )
    sensor_noise: NonNegative = Field(0.0, description="std of noise on measured y (m), y' (m/s)")

    @property
    def has_network(self) -> bool:
        return self.kind in NETWORK_KINDS

    def resolved_variant(self):
        """The variant row with this scenario's per-key overrides (vivsim.control.variants)."""
        return resolve_variant(
            self.variant,
            soft_start=self.soft_start,
            leakage=self.adaptation.leakage,
            anti_windup=self.adaptation.anti_windup,
            input_filter=self.network.input_filter,
            scaling=self.network.scaling,
        )


