"""Classical baselines on the nominal plant: PID with a filtered derivative, and LQR.

Both act on y like the other controllers (u = f_C in N/m; vivsim.control.base) and see
the nominal plant y'' = (f_L - c y' - K y)/m + b u, b = 1/m, with the regulation error
e = y (rest is the reference).

PID (`kind: pid`):

    u = -(K_p e + K_i I + K_d d),   I' = e,   d' = (e' - d) / T_f

d is e' through a first-order filter of time constant T_f (the measured y' with its sensor
noise; d starts at the y' measured at switch-on, so there is no derivative kick). z = [I, d].
Anti-windup by back-calculation: while the actuator saturates (|u| = max_force),
I' = e - (u - u_cmd) / (K_i T_t) with the tracking time T_t = sqrt(T_i T_d)
(T_i = K_p/K_i, T_d = K_d/K_p; T_i without a derivative), Astrom & Hagglund (2006) sec. 3.5.
The closed loop (no lift, no saturation) has the characteristic polynomial

    m T_f s^4 + (m + c T_f) s^3 + (c + (K + K_p) T_f + K_d) s^2 + (K + K_p + K_i T_f) s + K_i

whose four coefficients the four gains place exactly (`pid_design`): by default the poles
are a pair at bandwidth w = bandwidth * omega_n with damping ratio 1/sqrt(2), a real pole at
-w (the integrator) and the filter's at -5 w (omega_n = sqrt(K/m)).

LQR (`kind: lqr`): u = -K_lqr [y, y'] (- f_L with `cancel_lift`), K_lqr = R^-1 B^T P with P
the stabilising solution of A^T P + P A - P B R^-1 B^T P + Q = 0 on
A = [[0, 1], [-K/m, -c/m]], B = [0, b]. The weights are scaled by the plant so that the
design is the same in units of omega_n for any mass and stiffness: the cost is
integral(q_y K y^2 + q_v m y'^2 + r u^2 / K) dt (each term an energy per length).
The lift is a measured disturbance: with `cancel_lift` the command adds -f_L (feed-forward
cancellation, as the sliding-mode law does; du_dlift = -1, the structure resolves the
added-mass loop); without it (the default) LQR is the pure state-feedback baseline.

A flow actuator (rotation, jets) makes its lift through the wake, with a lag: `vivsim
identify` fits f_a = G c / (tau s + 1) from command c to lift (G the actuator's `gain`,
tau `lqr.lag`). With lag tau > 0 the design is on the plant augmented by that lag, state
[y, y', f_a], f_a' = (u - f_a) / tau (u = G c, in N/m), with no weight on f_a:
u = -K_lqr [y, y', f_a_hat]. The controller carries its model of the actuator's lift,
f_a_hat' = (u - f_a_hat) / tau from the u it sent (saturated), z = [f_a_hat].
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from vivsim.common.parameters import NonNegative, Positive, Strict, default_of
from vivsim.control import kernels
from vivsim.control.base import CommonKeys, ControllerEntry, ControlOutput, NominalPlant
from vivsim.control.sliding_parameters import Network
from vivsim.control.smc import _pack_rng, _unpack_rng

#: the PID design's default bandwidth, in units of omega_n
DEFAULT_PID_BANDWIDTH = 3.0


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
    lag: NonNegative = Field(
        0.0, description="the actuator's first-order lag tau from command to lift (s; "
        "`vivsim identify`): the design includes it; 0 = an instantaneous actuator",
    )  # fmt: skip


def _lqr_default(name: str) -> float:
    return default_of(LQR, name)

#: the PID design's closed-loop damping ratio, and its filter pole over the bandwidth
PID_DAMPING = 1.0 / math.sqrt(2.0)
PID_FILTER_RATIO = 5.0


class _Feedback:
    """What the classical controllers share: sensor noise, saturation, checkpoint state."""

    kind = ""
    n_states = 0

    def __init__(self, plant, *, start, max_force=None,
                 sensor_noise=default_of(CommonKeys, "sensor_noise"),
                 seed=default_of(Network, "seed")):  # fmt: skip
        if max_force is not None and max_force <= 0:
            raise ValueError(f"max_force must be positive or None, got {max_force}")
        if sensor_noise < 0:
            raise ValueError(f"sensor_noise must be >= 0, got {sensor_noise}")
        self.plant = plant
        self.start = float(start)
        self.max_force = None if max_force is None else float(max_force)
        self.sensor_noise = float(sensor_noise)
        self._noise_rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x5E]))
        self._noise = np.zeros(2)
        self._u_prev = 0.0

    def initial_state(self, y: float = 0.0, vy: float = 0.0, lift: float = 0.0) -> np.ndarray:
        return np.zeros(self.n_states)

    def begin_step(self, t, y, vy, lift, z) -> None:
        if self.sensor_noise > 0.0:
            self._noise = self.sensor_noise * self._noise_rng.standard_normal(2)

    def end_step(self, u: float) -> None:
        self._u_prev = float(u)

    def latched(self) -> np.ndarray:
        """What begin_step latched, for the compiled step (vivsim.control.kernels)."""
        return np.array([self._noise[0], self._noise[1], 0.0, 0.0, 0.0])

    def _limit(self) -> float:
        return math.inf if self.max_force is None else self.max_force

    def _kernel_of(self, code: int, floats: tuple) -> tuple:
        return (code, np.array(floats, dtype=float),
                np.array([int(self.max_force is not None)], dtype=np.int64),
                kernels.NO_CENTRES, kernels.EMPTY, kernels.EMPTY)  # fmt: skip

    def saturate(self, u: float) -> float:
        if self.max_force is None:
            return u
        return min(max(u, -self.max_force), self.max_force)

    def weights(self, z):
        return None

    def recorded_sizes(self) -> dict[str, int]:
        return {}

    def recorded(self, z) -> dict[str, np.ndarray]:
        return {}

    def state(self) -> dict[str, np.ndarray]:
        return {"u_prev": np.array([self._u_prev]), "noise": self._noise.copy(),
                "rng": _pack_rng(self._noise_rng)}  # fmt: skip

    def restore(self, state: dict[str, np.ndarray]) -> None:
        self._u_prev = float(state["u_prev"][0])
        self._noise = np.array(state["noise"], dtype=float)
        _unpack_rng(self._noise_rng, state["rng"])


# -- PID -----------------------------------------------------------------------------------
def pid_design(plant: NominalPlant, bandwidth: float = DEFAULT_PID_BANDWIDTH) -> dict[str, float]:
    """K_p, K_i, K_d (N/m per m, per m s, per m/s) and T_f (s) placing the closed-loop poles
    at w (-1/sqrt(2) +- j/sqrt(2)), -w and -5 w, w = bandwidth * omega_n."""
    return pid_gains_for_poles(plant, pid_design_poles(plant, bandwidth))


def pid_design_poles(plant: NominalPlant, bandwidth: float = DEFAULT_PID_BANDWIDTH) -> np.ndarray:
    w = bandwidth * plant.omega_n
    z = PID_DAMPING
    pair = w * (-z + 1j * math.sqrt(1 - z * z))
    return np.array([pair, pair.conjugate(), -w, -PID_FILTER_RATIO * w])


def pid_gains_for_poles(plant: NominalPlant, poles) -> dict[str, float]:
    """The gains whose characteristic polynomial (module docstring) has these four roots."""
    m, c, k = plant.mass, plant.damping, plant.stiffness
    _, a3, a2, a1, a0 = np.real(np.poly(poles))
    if a3 <= c / m:
        raise ValueError("the poles are too slow for the derivative filter: need sum > c/m")
    tf = 1.0 / (a3 - c / m)
    ki = a0 * m * tf
    kp = a1 * m * tf - k - ki * tf
    kd = a2 * m * tf - c - (k + kp) * tf
    return {"kp": float(kp), "ki": float(ki), "kd": float(kd), "derivative_filter": float(tf)}


def pid_characteristic(plant: NominalPlant, kp, ki, kd, tf) -> np.ndarray:
    """The closed loop's characteristic polynomial, highest power first."""
    m, c, k = plant.mass, plant.damping, plant.stiffness
    return np.array([m * tf, m + c * tf, c + (k + kp) * tf + kd, k + kp + ki * tf, ki])


class PIDController(_Feedback):
    """PID on e = y with a filtered derivative and back-calculation anti-windup. z = [I, d]."""

    kind = "pid"
    compiled_law = True
    n_states = 2

    def __init__(self, plant, *, start, kp, ki, kd, derivative_filter, **common):
        super().__init__(plant, start=start, **common)
        if derivative_filter <= 0:
            raise ValueError(f"derivative_filter must be > 0, got {derivative_filter}")
        self.kp, self.ki, self.kd = float(kp), float(ki), float(kd)
        self.derivative_filter = float(derivative_filter)
        ti = self.kp / self.ki if self.ki > 0 else math.inf
        td = self.kd / self.kp if self.kp > 0 else 0.0
        self.tracking_time = math.sqrt(ti * td) if td > 0 else ti

    def initial_state(self, y: float = 0.0, vy: float = 0.0, lift: float = 0.0) -> np.ndarray:
        return np.array([0.0, vy])  # d starts on the measured rate: no derivative kick

    def kernel(self) -> tuple:
        """The law's constants for the compiled step (vivsim.control.kernels.PID)."""
        return self._kernel_of(kernels.PID, (self.kp, self.ki, self.kd, self.derivative_filter,
                                             self.tracking_time, self._limit()))

    def evaluate(self, t, y, vy, lift, z, rates: bool = True) -> ControlOutput:
        e, de = y + self._noise[0], vy + self._noise[1]
        integral, d = z
        u_cmd = -(self.kp * e + self.ki * integral + self.kd * d)
        u = self.saturate(u_cmd)
        dz = None
        if rates:
            di = e
            if u != u_cmd and self.ki > 0 and math.isfinite(self.tracking_time):
                di -= (u - u_cmd) / (self.ki * self.tracking_time)
            dz = np.array([di, (de - d) / self.derivative_filter])
        return ControlOutput(u=u, delta_hat=0.0, dz=dz, du_dlift=0.0)


# -- LQR -----------------------------------------------------------------------------------
def lqr_matrices(plant: NominalPlant, q_y=_lqr_default("q_y"), q_v=_lqr_default("q_v"),
                 r=_lqr_default("r"), lag=_lqr_default("lag")):  # fmt: skip
    """(A, B, Q, R) of the nominal plant with the plant-scaled weights; with lag > 0, of
    the plant behind the actuator's lag (state [y, y', f_a], module docstring)."""
    m, c, k = plant.mass, plant.damping, plant.stiffness
    if lag > 0:
        a = np.array([[0.0, 1.0, 0.0], [-k / m, -c / m, plant.b], [0.0, 0.0, -1.0 / lag]])
        b = np.array([[0.0], [0.0], [1.0 / lag]])
        return a, b, np.diag([q_y * k, q_v * m, 0.0]), np.array([[r / k]])
    a = np.array([[0.0, 1.0], [-k / m, -c / m]])
    b = np.array([[0.0], [plant.b]])
    return a, b, np.diag([q_y * k, q_v * m]), np.array([[r / k]])


def lqr_gain(plant: NominalPlant, q_y=_lqr_default("q_y"), q_v=_lqr_default("q_v"),
             r=_lqr_default("r"), lag=_lqr_default("lag")) -> np.ndarray:  # fmt: skip
    """K_lqr (1 x 2, or 1 x 3 with a lag): u = -K_lqr [y, y'(, f_a)] minimises the
    plant-scaled quadratic cost."""
    a, b, q, rr = lqr_matrices(plant, q_y, q_v, r, lag)
    import scipy.linalg  # only for an LQR design (import cost kept off every run)

    p = scipy.linalg.solve_continuous_are(a, b, q, rr)
    return np.linalg.solve(rr, b.T @ p)


class LQRController(_Feedback):
    """u = -K_lqr [y, y'] (- f_L with cancel_lift); with an actuator lag, - K_a f_a_hat
    and z = [f_a_hat] (module docstring)."""

    kind = "lqr"
    compiled_law = True

    def __init__(self, plant, *, start, q_y=_lqr_default("q_y"), q_v=_lqr_default("q_v"),
                 r=_lqr_default("r"), cancel_lift=_lqr_default("cancel_lift"),
                 lag=_lqr_default("lag"), **common):  # fmt: skip
        super().__init__(plant, start=start, **common)
        if lag < 0:
            raise ValueError(f"lag must be >= 0, got {lag}")
        self.lag = float(lag)
        self.n_states = 1 if self.lag > 0 else 0
        k = lqr_gain(plant, q_y, q_v, r, self.lag)[0]
        self.gain = k[:2]
        self.lag_gain = float(k[2]) if self.lag > 0 else 0.0
        self.cancel_lift = bool(cancel_lift)

    def kernel(self) -> tuple:
        """The law's constants for the compiled step (vivsim.control.kernels.LQR)."""
        return self._kernel_of(kernels.LQR, (self.gain[0], self.gain[1], self._limit(),
                                             1.0 if self.cancel_lift else 0.0,
                                             self.lag_gain, self.lag))  # fmt: skip

    def evaluate(self, t, y, vy, lift, z, rates: bool = True) -> ControlOutput:
        ym, vym = y + self._noise[0], vy + self._noise[1]
        u_cmd = -(self.gain[0] * ym + self.gain[1] * vym)
        if self.lag > 0:
            u_cmd -= self.lag_gain * z[0]
        if self.cancel_lift:
            u_cmd -= lift
        u = self.saturate(u_cmd)
        slope = -1.0 if self.cancel_lift and u == u_cmd else 0.0
        dz = np.zeros(self.n_states)
        if rates and self.lag > 0:
            dz[0] = (u - z[0]) / self.lag  # the actuator's lift, as the design models it
        return ControlOutput(u=u, delta_hat=0.0, dz=dz, du_dlift=slope)


def _common(c) -> dict:
    return dict(start=c.start, max_force=c.max_force, sensor_noise=c.sensor_noise,
                seed=c.network.seed)  # fmt: skip


def pid_from_parameters(c, plant: NominalPlant) -> PIDController:
    """`kind: pid`: the section's gains, the pole-placement design's where null."""
    keys = c.pid.model_dump()
    design = pid_design(plant, keys.pop("bandwidth"))
    return PIDController(plant, **{**design, **{k: v for k, v in keys.items() if v is not None}},
                         **_common(c))  # fmt: skip


def lqr_from_parameters(c, plant: NominalPlant) -> LQRController:
    """`kind: lqr`: the section's weights."""
    return LQRController(plant, **c.lqr.model_dump(), **_common(c))


#: the classical laws drive any actuator: a flow actuator's command is f / actuator.gain
FLOW_AND_FORCE = ("force", "rotation", "jets")


def _pid_designed(c) -> bool:
    """A pid section with a gain left to the design (in force units)."""
    p = c.pid
    return None in (p.kp, p.ki, p.kd, p.derivative_filter)


ENTRIES = (
    ControllerEntry(kind="pid", build=pid_from_parameters, keys={
        "pid": (PID, Field(default_factory=PID, description="PID gains (kind pid)"))},
        actuators=FLOW_AND_FORCE, designed_in_force=_pid_designed, takes_gain=True),
    ControllerEntry(kind="lqr", build=lqr_from_parameters, keys={
        "lqr": (LQR, Field(default_factory=LQR, description="LQR weights (kind lqr)"))},
        actuators=FLOW_AND_FORCE, designed_in_force=lambda c: True, takes_gain=True),
)  # fmt: skip
