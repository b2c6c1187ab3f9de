"""The controllers' scenario keys (`controller`), with their defaults, declared once.

The gains default to the paper's table 'Controller Parameters' (Ilbeigi et al. 2025);
k_SE defaults to the variant's rule (vivsim.control.variants). The classical baselines own
the `pid` and `lqr` sections (vivsim.control.classical), plug-ins `options`
(vivsim.control.plugins). The allowed `kind` values are the registry's
(vivsim.control.CONTROLLER_KINDS) and the installed plug-ins' names.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError, field_validator, model_validator

from vivsim.common.parameters import NonNegative, Positive, Strict
from vivsim.common.units import UNITS
from vivsim.control.variants import DEFAULT_VARIANT, SCALINGS, VARIANTS, resolve_variant

#: the registry's kinds; "none" is free vibration (no controller is built)
CONTROLLER_KINDS: tuple[str, ...] = (
    "none", "smc", "nn-simple", "nn-composite", "pid", "lqr", "external", "policy",
)  # fmt: skip
#: kinds whose controller has an RBF network (and records its weights)
NETWORK_KINDS: tuple[str, ...] = ("nn-simple", "nn-composite")
#: the PID design's default bandwidth, in units of omega_n (vivsim.control.classical)
DEFAULT_PID_BANDWIDTH = 3.0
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


class PID(Strict):
    """`controller.pid`: null gains come from the pole-placement design
    (vivsim.control.classical.pid_design)."""

    bandwidth: Positive = Field(
        DEFAULT_PID_BANDWIDTH,
        description="design bandwidth w in units of omega_n = sqrt(K/m): poles at w (-1 +- j)"
        "/sqrt(2), -w and -5 w (-)",
    )
    kp: NonNegative | None = Field(None, description="proportional gain K_p (N/m^2); null = design")
    ki: NonNegative | None = Field(None, description="integral gain K_i (N/(m^2 s)); null = design")
    kd: NonNegative | None = Field(None, description="derivative gain K_d (N s/m^2); null = design")
    derivative_filter: Positive | None = Field(
        None, description="time constant T_f of the derivative's first-order filter (s); "
        "null = design",
    )  # fmt: skip


class LQR(Strict):
    """`controller.lqr`: cost integral(q_y K y^2 + q_v m y'^2 + r u^2 / K) dt."""

    q_y: NonNegative = Field(1.0, description="weight of y, in units of K (-)")
    q_v: NonNegative = Field(0.1, description="weight of y', in units of m (-)")
    r: Positive = Field(0.01, description="weight of u, in units of 1/K (-)")
    cancel_lift: bool = Field(
        False, description="add the feed-forward -f_L of the measured lift (false = pure "
        "state feedback)",
    )  # fmt: skip


class Policy(Strict):
    """`controller.policy`: a learned policy evaluated with numpy (vivsim.control.policy)."""

    file: str | None = Field(
        None, description="the policy .npz (examples/train_ppo.py writes one; kind policy)"
    )


def allowed_kinds() -> list[str]:
    """The built-in kinds and the installed plug-ins' (vivsim.control.plugins)."""
    from vivsim.control.plugins import plugin_entry_points

    return list(CONTROLLER_KINDS) + sorted(set(plugin_entry_points()) - set(CONTROLLER_KINDS))


class ControllerParameters(Strict):
    """`controller`: the feedback controller of the cross-flow axis."""

    kind: str = Field(
        "none",
        description="controller: " + ", ".join(CONTROLLER_KINDS) + " or an installed plug-in's "
        "name (entry-point group vivsim.controllers); external = the command is set from "
        "outside (vivsim.env)",
    )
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
    pid: PID = Field(default_factory=PID, description="PID gains (kind pid)")
    lqr: LQR = Field(default_factory=LQR, description="LQR weights (kind lqr)")
    policy: Policy = Field(default_factory=Policy, description="learned policy (kind policy)")
    options: dict[str, Any] = Field(
        default_factory=dict,
        description="a plug-in's parameters, validated by its own model (plug-in kinds only)",
    )

    @field_validator("kind")
    @classmethod
    def _known_kind(cls, kind: str) -> str:
        if kind in CONTROLLER_KINDS:  # no entry-point scan for a built-in kind
            return kind
        allowed = allowed_kinds()
        if kind not in allowed:
            raise ValueError(
                f"controller.kind: {kind!r} is not allowed; allowed: {', '.join(allowed)}"
            )
        return kind

    @model_validator(mode="after")
    def _plugin_options(self) -> ControllerParameters:
        if self.kind == "policy":
            from vivsim.control.policy import load_policy

            if self.policy.file is None:
                raise ValueError("controller.policy.file: required for kind 'policy'")
            load_policy(self.policy.file)  # a bad file is a one-line error before the run
        if self.kind in CONTROLLER_KINDS:
            if self.options:
                raise ValueError(
                    f"controller.options: only for plug-in kinds; '{self.kind}' is built in "
                    "(its keys are controller.gains, .pid, .lqr, ...)"
                )
            return self
        from vivsim.common.yaml_input import validation_message
        from vivsim.control.plugins import load_plugin, plugin_options

        factory = load_plugin(self.kind)
        model = getattr(factory, "Parameters", None)
        try:
            plugin_options(factory, self.options)
        except ValidationError as exc:
            raise ValueError(
                f"controller.options ({self.kind}): {validation_message(exc, model)}"
            ) from None
        return self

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


