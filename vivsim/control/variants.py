"""Controller variants: the paper's literal set-up and the robust default (one table).

`controller.variant` picks a row of `VARIANTS`; any of its fields can be overridden one by
one in the scenario (`controller.soft_start`, `controller.adaptation.*`,
`controller.network.scaling` and `.input_filter`). Every field is defined here once; the
scenario schema only refers to it.

- `paper`: Ilbeigi et al. (2025) as printed: a step switch-on, the learning laws
  W' = Gamma mu s (simple) and Gamma mu (s - k_D s_D) (composite) without modification,
  the network's inputs u and f_L sampled at the start of each fluid step (the algebraic
  loop u -> Delta_hat -> u broken by a one-step delay), fixed input scales of the paper's
  case (`rbf.PAPER_INPUT_SCALES`) and centres drawn uniformly at random.
- `robust` (default): the same control law and gains, plus
  * a soft switch-on: the reference decays from the state measured at switch-on to rest
    along a critically damped trajectory of rate `soft_start` * omega_n, so the sliding
    surface starts at zero instead of at ~8 m/s (a -30 N/m command at the paper's case);
  * e-modification of the learning law (Narendra & Annaswamy 1987), which bounds W_hat
    without persistent excitation: no parameter drift, no bursting;
  * anti-windup by the augmented error of Karason & Annaswamy (1994): the network learns
    from s - chi, chi the part of s caused by saturation, so a saturated actuator does not
    wind the weights up;
  * the network's u and f_L inputs through a first-order low-pass filter of time constant
    `input_filter` (controller states, integrated with the structure), which removes the
    algebraic loop in continuous time, so the closed loop converges as dt -> 0;
  * input scales and centres from the nominal plant and the flow (`rbf.plant_scales`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace


@dataclass(frozen=True)
class Variant:
    """The robustness features of a controller; see the module docstring."""

    #: rate of the soft switch-on reference, in units of omega_n = sqrt(K/m); 0 = step
    soft_start: float
    #: e-modification coefficient nu in W' = Gamma (mu eps - nu |eps| W); 0 = none
    leakage: float
    #: learn from the augmented error s - chi (saturation-induced part removed)
    anti_windup: bool
    #: time constant (s) of the low-pass filter on the network's u and f_L inputs; 0 =
    #: sampled at the start of the fluid step and held (the paper's one-step delay)
    input_filter: float
    #: network input scales and centres: 'plant' (from the scenario) or 'paper'
    scaling: str
    #: composite learning's state-estimation gain k_SE in units of k_C, used when the
    #: scenario gives no k_SE; 0 = the paper's table value (0.01 1/s)
    estimator_rate: float = 0.0


VARIANTS: dict[str, Variant] = {
    "robust": Variant(
        soft_start=1.0,
        leakage=0.02,
        anti_windup=True,
        input_filter=0.1,
        scaling="plant",
        estimator_rate=1.0,
    ),
    "paper": Variant(
        soft_start=0.0, leakage=0.0, anti_windup=False, input_filter=0.0, scaling="paper"
    ),
}
DEFAULT_VARIANT = "robust"
SCALINGS = ("plant", "paper")


def resolve_variant(name: str = DEFAULT_VARIANT, **overrides) -> Variant:
    """The row `name` with the non-None `overrides` applied; unknown names raise ValueError."""
    if name not in VARIANTS:
        raise ValueError(f"unknown controller variant {name!r}; allowed: {list(VARIANTS)}")
    allowed = {f.name for f in fields(Variant)}
    unknown = sorted(set(overrides) - allowed)
    if unknown:
        raise ValueError(f"unknown variant setting(s) {unknown}; allowed: {sorted(allowed)}")
    v = replace(VARIANTS[name], **{k: x for k, x in overrides.items() if x is not None})
    if v.scaling not in SCALINGS:
        raise ValueError(f"network scaling {v.scaling!r}; allowed: {list(SCALINGS)}")
    if min(v.soft_start, v.leakage, v.input_filter, v.estimator_rate) < 0:
        raise ValueError(f"variant settings must be >= 0: {v}")
    return v
