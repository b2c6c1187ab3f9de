"""A synthetic plant for controller tests: vivsim's own `SpringMountedCylinder`, no CFD.

The fluid is replaced by a prescribed force history G(t) (e.g. A sin(w_n t)), linear over
each 'fluid step' of length dt exactly as the real coupling hands it to the structure
(`LinearForce`), with an optional added mass m_a (the body then feels G - m_a y'' and the
controller senses that, through the loop that `SpringMountedCylinder.resolve_lift` resolves). The
controller and the structure are integrated together by the structure's RK4.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vivsim.body.base import AxisValues, LinearForce
from vivsim.body.spring import Axis, SpringMountedCylinder
from vivsim.control.base import NominalPlant
from vivsim.control.nn import NNCompositeController, NNSimpleController
from vivsim.control.parameters import ControllerParameters, make_controller
from vivsim.control.sliding_parameters import gains_of, variant_of
from vivsim.control.smc import SlidingModeController
from vivsim.control.variants import Variant

PAPER_PLANT = NominalPlant(mass=1.571, stiffness=2.48)
OMEGA_N = PAPER_PLANT.omega_n  # 1.256 rad/s


def make(kind: str, plant: NominalPlant = PAPER_PLANT, *, neurons: int | None = None,
         seed: int | None = None, input_scales: dict | None = None, **keys):
    """The controller of `kind` from scenario keys (start defaults to 0 here), with the
    network's `neurons` and `seed` given directly, and its `input_scales` (no scenario
    key: the network's constructor takes them)."""
    network = dict(keys.pop("network", {}))
    if neurons is not None:
        network["neurons"] = neurons
    if seed is not None:
        network["seed"] = seed
    keys.setdefault("start", 0.0)
    variant = keys.get("variant")
    if input_scales is None and not isinstance(variant, Variant):
        return make_controller(kind, plant, network=network, **keys)
    if isinstance(variant, Variant):  # a resolved row: its settings, not a name
        keys.pop("variant")
    c = ControllerParameters.model_validate({"kind": kind, "network": network, **keys})
    v = variant if isinstance(variant, Variant) else variant_of(c)
    if kind == "smc":
        return SlidingModeController(plant, start=c.start, gains=gains_of(c, v),
                                     max_force=c.max_force, sensor_noise=c.sensor_noise,
                                     seed=c.network.seed, soft_start=v.soft_start)  # fmt: skip
    cls = {"nn-simple": NNSimpleController, "nn-composite": NNCompositeController}[kind]
    return cls(plant, start=c.start, gains=gains_of(c, v), neurons=c.network.neurons,
               seed=c.network.seed, max_force=c.max_force, sensor_noise=c.sensor_noise,
               input_scales=input_scales, variant=v)


@dataclass
class Run:
    t: np.ndarray
    y: np.ndarray
    vy: np.ndarray
    u: np.ndarray
    delta: np.ndarray
    delta_hat: np.ndarray
    lift: np.ndarray
    z: np.ndarray  #: (steps + 1, n_states)
    final: tuple = ()  #: (step, q, z, values, active) to continue with simulate(state=...)


def simulate(
    controller,
    *,
    t_end: float,
    dt: float = 0.01,
    y0: float = 0.6,
    vy0: float = 0.0,
    lift: Callable[[float], float] = lambda t: 0.0,
    uncertainty=None,
    plant: NominalPlant = PAPER_PLANT,
    added_mass: float = 0.0,
    substeps: int = 1,
    steps: int | None = None,
    state: tuple | None = None,
) -> Run:
    """Integrate from t = 0 (or from `state`) over whole fluid steps (t = step * dt, so a
    continued run lands on the same times as a straight one). The controller switches on
    at controller.start with z = initial_state(y, vy, f_L)."""
    st = SpringMountedCylinder(
        mass=plant.mass,
        x=Axis(False, 0.0, 0.0),
        y=Axis(True, plant.stiffness, plant.damping),
        substeps=substeps,
        controller=controller,
        uncertainty=uncertainty,
    )
    n_z = 0 if controller is None else controller.n_states
    if state is None:
        k0, q, z, active = 0, np.array([0.0, y0, 0.0, vy0]), np.zeros(n_z), False
        values = st.values(0.0, q, z, LinearForce.constant(0.0, lift(0.0), added_mass))
    else:
        k0, q, z, values, active = state
    st.restore_active(active)
    n = steps if steps is not None else int(round(t_end / dt)) - k0
    rec = {k: np.empty(n + 1) for k in ("t", "y", "vy", "u", "delta", "delta_hat", "lift")}
    zs = np.empty((n + 1, n_z))

    def record(i, t):
        for key, v in (("t", t), ("y", q[1]), ("vy", q[3]), ("u", values.u),
                       ("delta", values.delta), ("delta_hat", values.delta_hat),
                       ("lift", values.lift)):  # fmt: skip
            rec[key][i] = v
        zs[i] = z

    for k in range(n):
        t = (k0 + k) * dt
        if controller is not None and not st.controller_active and t >= controller.start:
            z = st.switch_on(q[1], q[3], values.lift)
        record(k, t)
        force = LinearForce(0.0, lift(t), 0.0, lift(t + dt), added_mass)
        q, z, values = st.advance(t, dt, q, z, force, values.lift)
    record(n, (k0 + n) * dt)
    return Run(z=zs, final=(k0 + n, q.copy(), z.copy(), values, st.controller_active), **rec)


def suppression(y_ref_max: float, y: np.ndarray) -> float:
    """Percent reduction of the largest |y| against the free-vibration amplitude."""
    return 100.0 * (1.0 - np.max(np.abs(y)) / y_ref_max)


__all__ = ["OMEGA_N", "PAPER_PLANT", "AxisValues", "Run", "simulate", "suppression"]
