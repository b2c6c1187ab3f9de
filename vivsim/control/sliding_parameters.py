"""The keys of the sliding-mode family (`smc`, `nn-simple`, `nn-composite`), declared once:
the gains of the paper's table 'Controller Parameters' (Ilbeigi et al. 2025), the RBF
network, the learning law's robustness, and the variant (vivsim.control.variants) with
its per-key overrides. k_SE defaults to the variant's rule.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from vivsim.common.parameters import NonNegative, Positive, Strict
from vivsim.control.base import PAPER_PLANT
from vivsim.control.variants import DEFAULT_VARIANT, SCALINGS, VARIANTS, Variant, resolve_variant


def _variant_default(name: str) -> str:
    """'; null = the variant's (robust X, paper Y)' from the one table of variant settings."""
    values = ", ".join(f"{v} {getattr(row, name)}" for v, row in VARIANTS.items())
    return f"; null = the variant's ({values})"


#: how unset gains follow the plant (`controller.gains.scaling`)
GAIN_SCALINGS = ("absolute", "plant")
#: the gains that carry 1/s, and Gamma (1/s^2): what `scaling: plant` scales
RATE_GAINS = ("lambda", "k_C", "lambda_D", "k_SE")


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
    scaling: Literal[GAIN_SCALINGS] = Field(
        "absolute",
        description="absolute = the values as given (the paper's, for its plant); plant = "
        "the gains not given scaled to this plant: lambda, k_C, lambda_D and k_SE by "
        "omega_n / omega_n,paper, Gamma by its square (robust variant only)",
    )

    def as_dict(self) -> dict[str, float | None]:
        """The gains by their scenario names (the scaling rule left out)."""
        return self.model_dump(by_alias=True, exclude={"scaling"})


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


def gains_of(c, v: Variant, omega_n: float | None = None) -> dict[str, float]:
    """The section's gains, k_SE by the variant's rule (k_SE = rate * k_C) where unset, and
    the unset ones left to the law's defaults. With `gains.scaling: plant` the gains the
    section does not set are the paper's scaled to this plant's omega_n = sqrt(K/m)
    (`scaled_defaults`); the ones it sets are kept as given."""
    gains = dict(c.gains.as_dict())
    if c.gains.scaling == "plant":
        if omega_n is None:
            raise ValueError("controller.gains.scaling: plant needs the plant's omega_n")
        given = {Gains.model_fields[f].alias or f for f in c.gains.model_fields_set}
        gains = {**scaled_defaults(omega_n, v), **{k: gains[k] for k in given if k in gains}}
    if v.estimator_rate > 0 and gains.get("k_SE") is None:
        gains["k_SE"] = v.estimator_rate * gains.get("k_C", DEFAULT_GAINS["k_C"])
    return {k: x for k, x in gains.items() if x is not None}


def scaled_defaults(omega_n: float, v: Variant) -> dict[str, float | None]:
    """The default gains for a plant of natural angular frequency omega_n: the rates
    (1/s) in proportion to omega_n / omega_n,paper and Gamma (1/s^2, the learning
    bandwidth Gamma |mu|^2 against omega_n^2) to its square, so that the loops keep their
    place relative to the plant's dynamics; k_D is a ratio and stays. k_SE follows the
    variant's rule from the scaled k_C."""
    r = omega_n / PAPER_PLANT.omega_n
    out = dict(DEFAULT_GAINS)
    for k in RATE_GAINS:
        if out.get(k) is not None:
            out[k] = out[k] * r
    out["Gamma"] = out["Gamma"] * r * r
    return out


def check_gains(c) -> None:
    """`gains.scaling: plant` belongs to the robust variant: the paper variant keeps the
    paper's values (one line, exit 2)."""
    if c.gains.scaling == "plant" and c.variant == "paper":
        raise ValueError("controller.gains.scaling: 'plant' scales the robust variant's gains; "
                         "the paper variant keeps the paper's values (set scaling: absolute "
                         "or variant: robust)")
