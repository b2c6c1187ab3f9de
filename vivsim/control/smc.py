"""Sliding-mode control of the y axis (paper, 'Simple Learning Method', eq. 'control command').

The plant seen by the controller is y'' = f + b u + Delta (paper eq. 'affine form'). With the
sliding surface s = e' + lambda e, e = y - y_d, the command

    u = b^-1 ( -f - Delta_hat + y_d'' - k_C s - lambda e' )

gives s' = (Delta - Delta_hat) - k_C s. Here the reference is the rest position,
y_d = y_d' = y_d'' = 0, so e = y. `SlidingModeController` is the paper's `smc` (Delta_hat = 0);
the network controllers in `nn.py` subclass it and supply Delta_hat and the state derivative.

Sensor model: the lift is sampled once per fluid step (`begin_step`) and held through its
Runge-Kutta stages; optional Gaussian sensor noise on y and y' is drawn once per fluid step
from a seeded generator whose state is part of `state()`, so a checkpoint resumes bit-for-bit.
Optional saturation |u| <= max_force acts on the command the plant receives.
"""

from __future__ import annotations

import numpy as np

from vivsim.control.base import ControlOutput, NominalPlant

#: paper table 'Controller Parameters'
DEFAULT_GAINS: dict[str, float] = {
    "Gamma": 1.5,
    "lambda": 12.0,
    "k_C": 1.5,
    "lambda_D": 0.01,
    "k_SE": 0.01,
    "k_D": 6.0,
}

_RNG_WORDS = 6  # PCG64 state and increment (128 bit each, two uint64 words) + uint32 cache


def sliding_surface(e: float, de: float, lam: float) -> float:
    """s = e' + lambda e: the tracking error and its rate folded into one first-order signal."""
    return de + lam * e


def resolve_gains(gains: dict[str, float] | None) -> dict[str, float]:
    """The paper's gains overridden by `gains`; an unknown name is an error, not ignored."""
    gains = dict(gains or {})
    unknown = sorted(set(gains) - set(DEFAULT_GAINS))
    if unknown:
        raise ValueError(f"unknown controller gain(s) {unknown}; allowed: {sorted(DEFAULT_GAINS)}")
    return {**DEFAULT_GAINS, **{k: float(v) for k, v in gains.items()}}


def _pack_rng(rng: np.random.Generator) -> np.ndarray:
    st = rng.bit_generator.state
    mask = (1 << 64) - 1
    s, inc = st["state"]["state"], st["state"]["inc"]
    words = [s >> 64, s & mask, inc >> 64, inc & mask, st["has_uint32"], st["uinteger"]]
    return np.array(words, dtype=np.uint64)


def _unpack_rng(rng: np.random.Generator, words: np.ndarray) -> None:
    w = [int(v) for v in np.asarray(words, dtype=np.uint64)]
    rng.bit_generator.state = {
        "bit_generator": "PCG64",
        "state": {"state": (w[0] << 64) | w[1], "inc": (w[2] << 64) | w[3]},
        "has_uint32": w[4],
        "uinteger": w[5],
    }


class SlidingModeController:
    """The paper's `smc`: the control command with Delta_hat = 0; no states (n_states = 0)."""

    kind = "smc"

    def __init__(
        self,
        plant: NominalPlant,
        *,
        start: float,
        gains: dict[str, float] | None = None,
        max_force: float | None = None,
        sensor_noise: float = 0.0,
        seed: int = 1,
    ):
        if max_force is not None and max_force <= 0:
            raise ValueError(f"max_force must be positive or None, got {max_force}")
        if sensor_noise < 0:
            raise ValueError(f"sensor_noise must be >= 0, got {sensor_noise}")
        self.plant = plant
        self.start = float(start)
        self.gains = resolve_gains(gains)
        self.max_force = None if max_force is None else float(max_force)
        self.sensor_noise = float(sensor_noise)
        # a stream of its own, so noise does not shift with the network's random draws
        self._noise_rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x5E]))
        self._lift = 0.0  # lift latched at begin_step (sensor sample held through the step)
        self._noise = np.zeros(2)  # noise on (y, y') latched at begin_step
        self._u_prev = 0.0  # applied command at the end of the last fluid step
        self._u_in = 0.0  # u_prev latched at begin_step: the NN's input u
        self.n_states = 0

    # -- protocol ------------------------------------------------------------------------
    def initial_state(self, y: float = 0.0, vy: float = 0.0) -> np.ndarray:
        """z at switch-on; (y, vy) are the measured state there (used by the estimator)."""
        return np.zeros(self.n_states)

    def begin_step(self, t: float, y: float, vy: float, lift: float, z: np.ndarray) -> None:
        self._lift = float(lift)
        if self.sensor_noise > 0.0:
            self._noise = self.sensor_noise * self._noise_rng.standard_normal(2)
        self._u_in = self._u_prev

    def evaluate(self, t: float, y: float, vy: float, z: np.ndarray) -> ControlOutput:
        if t < self.start:
            return ControlOutput(u=0.0, delta_hat=0.0, dz=np.zeros(self.n_states))
        ym, vym = y + self._noise[0], vy + self._noise[1]
        s = sliding_surface(ym, vym, self.gains["lambda"])
        f = self.plant.f(ym, vym, self._lift)
        delta_hat, mu = self._estimate(ym, vym, z)
        u = self.saturate(self.command(f, delta_hat, s, vym))
        return ControlOutput(u=u, delta_hat=delta_hat, dz=self._dz(ym, vym, s, f, u, mu, z))

    def end_step(self, u: float) -> None:
        self._u_prev = float(u)

    def state(self) -> dict[str, np.ndarray]:
        return {
            "u_prev": np.array([self._u_prev]),
            "u_in": np.array([self._u_in]),
            "lift": np.array([self._lift]),
            "noise": self._noise.copy(),
            "rng": _pack_rng(self._noise_rng),
        }

    def restore(self, state: dict[str, np.ndarray]) -> None:
        self._u_prev = float(state["u_prev"][0])
        self._u_in = float(state["u_in"][0])
        self._lift = float(state["lift"][0])
        self._noise = np.array(state["noise"], dtype=float)
        _unpack_rng(self._noise_rng, state["rng"])

    # -- the control law -------------------------------------------------------------------
    def command(self, f: float, delta_hat: float, s: float, de: float) -> float:
        """u = b^-1 (-f - Delta_hat + y_d'' - k_C s - lambda e'), with y_d'' = 0."""
        g = self.gains
        return (-f - delta_hat - g["k_C"] * s - g["lambda"] * de) / self.plant.b

    def saturate(self, u: float) -> float:
        if self.max_force is None:
            return u
        return min(max(u, -self.max_force), self.max_force)

    def _estimate(self, y: float, vy: float, z: np.ndarray) -> tuple[float, np.ndarray | None]:
        """Delta_hat and the network activations; smc has no estimate."""
        return 0.0, None

    def _dz(self, y, vy, s, f, u, mu, z) -> np.ndarray:
        return np.zeros(0)
