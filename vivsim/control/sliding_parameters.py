"""The keys of the sliding-mode family (`smc`, `nn-simple`, `nn-composite`), declared once:
the gains of the paper's table 'Controller Parameters' (Ilbeigi et al. 2025), the RBF
network, the learning law's robustness, and the variant (vivsim.control.variants) with
its per-key overrides. k_SE defaults to the variant's rule.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from vivsim.common.parameters import NonNegative, Positive, Strict
from vivsim.control.variants import DEFAULT_VARIANT, SCALINGS, VARIANTS, Variant, resolve_variant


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


#: the `controller` keys of the family (name -> (type, field)), shared by its entries
KEYS = {
    "variant": (Literal[tuple(VARIANTS)], Field(
        DEFAULT_VARIANT,
        description="robust = soft switch-on, e-modification, anti-windup, filtered network "
        "inputs, scenario-derived scales; paper = the paper's literal set-up",
    )),
    "soft_start": (NonNegative | None, Field(
        None,
        description="rate of the soft switch-on reference in units of omega_n (-); 0 = step "
        "switch-on" + _variant_default("soft_start"),
    )),
    "gains": (Gains, Field(default_factory=Gains, description="controller gains (paper table)")),
    "network": (Network, Field(default_factory=Network, description="RBF network")),
    "adaptation": (Adaptation, Field(
        default_factory=Adaptation, description="robustness of the learning law"
    )),
}  # fmt: skip


def variant_of(c) -> Variant:
    """The variant row of a `controller` section with its per-key overrides."""
    return resolve_variant(
        c.variant,
        soft_start=c.soft_start,
        leakage=c.adaptation.leakage,
        anti_windup=c.adaptation.anti_windup,
        input_filter=c.network.input_filter,
        scaling=c.network.scaling,
    )


def gains_of(c, v: Variant) -> dict[str, float]:
    """The section's gains, k_SE by the variant's rule (k_SE = rate * k_C) where unset, and
    the unset ones left to the law's defaults."""
    gains = dict(c.gains.as_dict())
    if v.estimator_rate > 0 and gains.get("k_SE") is None:
        gains["k_SE"] = v.estimator_rate * gains.get("k_C", DEFAULT_GAINS["k_C"])
    return {k: x for k, x in gains.items() if x is not None}
