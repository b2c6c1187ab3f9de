"""A synthetic plant for controller tests: y'' = f + b u + Delta, no CFD.

The fluid is replaced by a prescribed lift f_L(t) (e.g. A sin(w_n t)); like the real coupling,
the controller's sensor sample of the lift is taken once per 'fluid step' of length dt and the
structure and controller states are integrated together by classical RK4 within the step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vivsim.control.base import NominalPlant

PAPER_PLANT = NominalPlant(mass=1.571, stiffness=2.48)
OMEGA_N = float(np.sqrt(PAPER_PLANT.stiffness / PAPER_PLANT.mass))  # 1.256 rad/s

#: Delta(t, y, vy, u, u_prev, lift_held): the true uncertainty; u_prev and lift_held are the
#: values the controller latched for this step (the NN's inputs), so a test can build a Delta
#: that the network represents exactly
DeltaFn = Callable[[float, float, float, float, float, float], float]


def no_delta(t, y, vy, u, u_prev, lift_held) -> float:
    return 0.0


@dataclass
class Run:
    t: np.ndarray
    y: np.ndarray
    vy: np.ndarray
    u: np.ndarray
    delta: np.ndarray
    delta_hat: np.ndarray
    z: np.ndarray  #: (steps + 1, n_states)
    final: tuple = ()  #: (step, y, vy, z, u_prev) to continue with simulate(state=...)


def simulate(
    controller,
    *,
    t_end: float,
    dt: float = 0.01,
    y0: float = 0.6,
    vy0: float = 0.0,
    lift: Callable[[float], float] = lambda t: 0.0,
    delta: DeltaFn = no_delta,
    plant: NominalPlant = PAPER_PLANT,
    hold_lift: bool = False,
    steps: int | None = None,
    state: tuple | None = None,
) -> Run:
    """Integrate from t = 0 (or from `state` = (step, y, vy, z, u_prev)) over whole fluid steps
    (t = step * dt, so a continued run lands on the same times as a straight one).

    hold_lift: the plant also feels the held lift sample (then the controller's f is exact).
    The controller switches on at controller.start with z = initial_state(y, vy).
    """
    k0, y, vy, z, u_prev = state if state is not None else (0, y0, vy0, None, 0.0)
    t = k0 * dt
    n_z = 0 if controller is None else controller.n_states
    on = z is not None
    if z is None:
        z = np.zeros(n_z)
    n = steps if steps is not None else int(round(t_end / dt)) - k0
    rec = {k: np.empty(n + 1) for k in ("t", "y", "vy", "u", "delta", "delta_hat")}
    zs = np.empty((n + 1, n_z))

    def rhs(tt, x, f_l, u_in):
        if controller is None:
            u, d_hat, dz = 0.0, 0.0, np.zeros(0)
        else:
            out = controller.evaluate(tt, x[0], x[1], x[2:])
            u, d_hat, dz = out.u, out.delta_hat, out.dz
        lift_true = f_l if hold_lift else lift(tt)
        d = delta(tt, x[0], x[1], u, u_in, f_l)
        ddy = plant.f(x[0], x[1], lift_true) + plant.b * u + d
        return np.concatenate(([x[1], ddy], dz)), u, d, d_hat

    for k in range(n):
        if controller is not None and not on and t >= controller.start:
            z, on = controller.initial_state(y, vy), True
        f_l, u_in = lift(t), u_prev  # the sensor sample and the NN's u, held through the step
        if controller is not None:
            controller.begin_step(t, y, vy, f_l, z)
        x = np.concatenate(([y, vy], z))
        k1, u, d, d_hat = rhs(t, x, f_l, u_in)
        for key, v in zip(rec, (t, y, vy, u, d, d_hat), strict=True):
            rec[key][k] = v
        zs[k] = z
        k2 = rhs(t + dt / 2, x + dt / 2 * k1, f_l, u_in)[0]
        k3 = rhs(t + dt / 2, x + dt / 2 * k2, f_l, u_in)[0]
        k4 = rhs(t + dt, x + dt * k3, f_l, u_in)[0]
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if on:
            z = x[2:]
        y, vy, t = x[0], x[1], (k0 + k + 1) * dt
        # the command at the step's end (still with this step's sample) becomes u_prev
        _, u_prev, d, d_hat = rhs(t, np.concatenate(([y, vy], z)), f_l, u_in)
        if controller is not None:
            controller.end_step(u_prev)
    # the last point: the end of the last step, without a new sample (no extra noise draw)
    for key, v in zip(rec, (t, y, vy, u_prev, d, d_hat), strict=True):
        rec[key][n] = v
    zs[n] = z
    return Run(z=zs, final=(k0 + n, y, vy, z.copy(), u_prev), **rec)


def suppression(y_ref_max: float, y: np.ndarray) -> float:
    """Percent reduction of the largest |y| against the free-vibration amplitude."""
    return 100.0 * (1.0 - np.max(np.abs(y)) / y_ref_max)
