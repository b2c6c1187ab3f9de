"""Active control of the cross-flow axis: a registry of controllers behind `base.Controller`.

kinds: "none" (free vibration), "smc", "nn-simple", "nn-composite" (each in a variant of
`variants.VARIANTS`: "robust", the default, or "paper"), the classical baselines "pid" and
"lqr" (`classical`), "external" (the command set from outside: vivsim.env), all in
`CONTROLLERS`, whose keys are `parameters.CONTROLLER_KINDS`; and any plug-in installed in
the entry-point group "vivsim.controllers" (`plugins`). Their scenario keys are `parameters`'.
"""

from __future__ import annotations

from vivsim.control.base import PAPER_PLANT, Controller, ControlOutput, NominalPlant
from vivsim.control.classical import (
    DEFAULT_PID_BANDWIDTH,
    LQRController,
    PIDController,
    lqr_gain,
    pid_design,
)
from vivsim.control.external import ExternalController
from vivsim.control.nn import NNCompositeController, NNSimpleController
from vivsim.control.parameters import (
    CONTROLLER_KINDS,
    DEFAULT_GAINS,
    ControllerParameters,
    allowed_kinds,
)
from vivsim.control.plugins import load_plugin, plugin_options
from vivsim.control.policy import PolicyController
from vivsim.control.smc import SlidingModeController, sliding_surface
from vivsim.control.variants import DEFAULT_VARIANT, VARIANTS, Variant, resolve_variant

#: kind -> controller class; "none" builds nothing
CONTROLLERS: dict[str, type] = {
    "smc": SlidingModeController,
    "nn-simple": NNSimpleController,
    "nn-composite": NNCompositeController,
    "pid": PIDController,
    "lqr": LQRController,
    "external": ExternalController,
    "policy": PolicyController,
}
assert set(CONTROLLERS) | {"none"} == set(CONTROLLER_KINDS), "registry and schema disagree"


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
    pid: dict | None = None,
    lqr: dict | None = None,
    options: dict | None = None,
    policy: dict | None = None,
) -> Controller | None:
    """The controller of `kind` (None for "none"); gains default to the paper's table.

    Unknown kinds, gain names, variants or input-scale names raise ValueError naming what is
    allowed. `seed` draws the network's centres and widths and seeds the sensor-noise stream.
    `variant` is a name of `VARIANTS` or a resolved `Variant` (with per-key overrides).
    `pid` and `lqr` are those kinds' keys (vivsim.control.parameters.PID, LQR; null PID
    gains from `classical.pid_design`); `options` a plug-in's (vivsim.control.plugins).
    """
    if kind not in CONTROLLER_KINDS:
        if kind not in allowed_kinds():
            raise ValueError(f"unknown controller kind {kind!r}; allowed: {allowed_kinds()}")
        factory = load_plugin(kind)
        return factory(plant, start=start, max_force=max_force, sensor_noise=sensor_noise,
                       seed=seed, options=plugin_options(factory, options or {}))  # fmt: skip
    if kind == "none":
        return None
    basic = dict(start=start, max_force=max_force, sensor_noise=sensor_noise, seed=seed)
    if kind == "pid":
        pid = dict(pid or {})
        bandwidth = pid.pop("bandwidth", None) or DEFAULT_PID_BANDWIDTH
        design = pid_design(plant, bandwidth)
        return PIDController(plant, **{**design, **{k: v for k, v in pid.items() if v is not None}},
                             **basic)  # fmt: skip
    if kind == "lqr":
        return LQRController(plant, **(lqr or {}), **basic)
    if kind == "external":
        return ExternalController(plant, start=start, max_force=max_force)
    if kind == "policy":
        return PolicyController(plant, start=start, max_force=max_force, **(policy or {}))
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
    return CONTROLLERS[kind](plant, neurons=neurons, input_scales=input_scales, variant=v, **common)


def controller_from_parameters(c: ControllerParameters, plant: NominalPlant) -> Controller | None:
    """The controller a scenario's `controller` section describes, on the nominal plant."""
    return make_controller(
        c.kind, plant=plant, start=c.start, gains=c.gains.as_dict(), neurons=c.network.neurons,
        seed=c.network.seed, max_force=c.max_force, sensor_noise=c.sensor_noise,
        variant=c.resolved_variant(), pid=c.pid.model_dump(), lqr=c.lqr.model_dump(),
        options=c.options, policy=c.policy.model_dump(),
    )  # fmt: skip


__all__ = [
    "CONTROLLERS",
    "CONTROLLER_KINDS",
    "PAPER_PLANT",
    "ControllerParameters",
    "controller_from_parameters",
    "DEFAULT_GAINS",
    "DEFAULT_VARIANT",
    "VARIANTS",
    "ControlOutput",
    "Controller",
    "ExternalController",
    "LQRController",
    "PIDController",
    "lqr_gain",
    "pid_design",
    "NNCompositeController",
    "NNSimpleController",
    "NominalPlant",
    "SlidingModeController",
    "Variant",
    "make_controller",
    "resolve_variant",
    "sliding_surface",
]
