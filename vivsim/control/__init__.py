"""Active control of the cross-flow axis: a registry of controllers behind `base.Controller`.

kinds: "none" (free vibration), "smc", "nn-simple", "nn-composite" (SPEC section 1).
"""

from __future__ import annotations

from vivsim.control.base import Controller, ControlOutput, NominalPlant
from vivsim.control.nn import NNCompositeController, NNSimpleController
from vivsim.control.smc import DEFAULT_GAINS, SlidingModeController, sliding_surface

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
) -> Controller | None:
    """The controller of `kind` (None for "none"); gains default to the paper's table.

    Unknown kinds, gain names or input-scale names raise ValueError naming what is allowed.
    `seed` draws the network's centres and widths and seeds the sensor-noise stream.
    """
    if kind not in CONTROLLER_KINDS:
        raise ValueError(f"unknown controller kind {kind!r}; allowed: {list(CONTROLLER_KINDS)}")
    if kind == "none":
        return None
    common = dict(
        start=start, gains=gains, max_force=max_force, sensor_noise=sensor_noise, seed=seed
    )
    if kind == "smc":
        return SlidingModeController(plant, **common)
    return _NETWORK_CONTROLLERS[kind](plant, neurons=neurons, input_scales=input_scales, **common)


__all__ = [
    "CONTROLLER_KINDS",
    "DEFAULT_GAINS",
    "ControlOutput",
    "Controller",
    "NNCompositeController",
    "NNSimpleController",
    "NominalPlant",
    "SlidingModeController",
    "make_controller",
    "sliding_surface",
]
