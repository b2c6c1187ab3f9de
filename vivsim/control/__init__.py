"""Active control of the cross-flow axis: a registry of controllers behind `base.Controller`.

kinds: "none" (free vibration), "smc", "nn-simple", "nn-composite"; each in a variant of
`variants.VARIANTS` ("robust", the default, or "paper").
"""

from __future__ import annotations

from .base import Controller, ControlOutput, NominalPlant
from .nn import NNCompositeController, NNSimpleController
from .smc import DEFAULT_GAINS, SlidingModeController, sliding_surface
from .variants import DEFAULT_VARIANT, VARIANTS, Variant, resolve_variant

CONTROLLER_KINDS: tuple[str, ...] = ("none", "smc", "nn-simple", "nn-composite")

_NETWORK_CONTROLLERS = {"nn-simple": NNSimpleController, "nn-composite": NNCompositeController}


def make_controller(
    kind: str,
    *,
    plant: NominalPlant,
    start: float,
    gains: dict[str, float],
    neurons: int = 15,
    seed: int = 1,
    max_force: float | None = None,
    sensor_noise: float = 0.0,
    input_scales: dict | None = None,
    variant: str | Variant = DEFAULT_VARIANT,
) -> Controller | None:
    """The controller of `kind` (None for "none"); gains default to the paper's table.

    Unknown kinds, gain names, variants or input-scale names raise ValueError naming what is
    allowed. `seed` draws the network's centres and widths and seeds the sensor-noise stream.
    `variant` is a name of `VARIANTS` or a resolved `Variant` (with per-key overrides).
    """
    if kind not in CONTROLLER_KINDS:
        raise ValueError(f"unknown controller kind {kind!r}; allowed: {list(CONTROLLER_KINDS)}")
    if kind == "none":
        return None
    v = resolve_variant(variant) if isinstance(variant, str) else variant
    gains = dict(gains or {})
    if v.estimator_rate > 0 and gains.get("k_SE") is None:  # the variant's k_SE = rate * k_C
        gains["k_SE"] = v.estimator_rate * gains.get("k_C", DEFAULT_GAINS["k_C"])
    gains = {k: x for k, x in gains.items() if x is not None}
    common = dict(
        start=start, gains=gains, max_force=max_force, sensor_noise=sensor_noise, seed=seed
    )
    if kind == "smc":
        return SlidingModeController(plant, soft_start=v.soft_start, **common)
    return _NETWORK_CONTROLLERS[kind](
        plant, neurons=neurons, input_scales=input_scales, variant=v, **common
    )


__all__ = [
    "CONTROLLER_KINDS",
    "DEFAULT_GAINS",
    "DEFAULT_VARIANT",
    "VARIANTS",
    "ControlOutput",
    "Controller",
    "NNCompositeController",
    "NNSimpleController",
    "NominalPlant",
    "SlidingModeController",
    "Variant",
    "make_controller",
    "resolve_variant",
    "sliding_surface",
]
