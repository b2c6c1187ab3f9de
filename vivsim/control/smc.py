"""Sliding-mode control of the y axis (paper, 'Simple Learning Method', eq. 'control command').

The plant seen by the controller is y'' = f + b u + Delta (paper eq. 'affine form'). With the
tracking error e = y - y_d and the sliding surface s = e' + lambda e, the command

    u = b^-1 ( -f - Delta_hat + y_d'' - k_C s - lambda e' )

gives s' = (Delta - Delta_hat) - k_C s. The paper's reference is the rest position,
y_d = 0, from the switch-on instant. With a soft switch-on (`soft_start` > 0, the robust
variant) the reference instead starts on the state measured at switch-on and decays to
rest along the critically damped trajectory

    y_d(tau) = (y_0 + (v_0 + w y_0) tau) exp(-w tau),   w = soft_start * omega_n,

so s(start) = 0 and the command starts at the holding force instead of a step of
-m (k_C + lambda) s ~ -30 N/m (the paper's case); y_d is below 1e-4 y_0 after 12 / w.
`SlidingModeController` is the paper's `smc` (Delta_hat = 0); the network controllers in
`nn.py` subclass it and supply Delta_hat and the state derivative.

Sensor model (vivsim.control.base): y, y' and f_L at every stage; optional Gaussian sensor
noise on y and y' is drawn once per fluid step from a seeded generator whose state is part
of `state()`, so a checkpoint resumes bit-for-bit. Optional saturation |u| <= max_force acts
on the command the plant receives.
"""

from __future__ import annotations

import math

import numpy as np

from vivsim.common.parameters import default_of
from vivsim.control import kernels
from vivsim.control.base import CommonKeys, ControllerEntry, ControlOutput, NominalPlant
from vivsim.control.sliding_parameters import (
    DEFAULT_GAINS,
    KEYS,
    PAPER_K_SE,
    Network,
    check_gains,
    gains_of,
    variant_of,
)

_RNG_WORDS = 6  # PCG64 state and increment (128 bit each, two uint64 words) + uint32 cache


def sliding_surface(e: float, de: float, lam: float) -> float:
    """s = e' + lambda e: the tracking error and its rate folded into one first-order signal."""
    return de + lam * e


def soft_reference(tau: float, y0: float, v0: float, w: float) -> tuple[float, float, float]:
    """(y_d, y_d', y_d'') of the critically damped decay from (y0, v0) at rate w, tau >= 0."""
    a = v0 + w * y0
    g = math.exp(-w * tau)
    return (y0 + a * tau) * g, (v0 - w * a * tau) * g, (w * w * a * tau - w * (a + v0)) * g


def resolve_gains(gains: dict[str, float] | None) -> dict[str, float]:
    """The paper's gains overridden by `gains`; an unknown name is an error, not ignored.
    k_SE left at None (the variant's rule, sliding_parameters.gains_of) is the paper's."""
    gains = dict(gains or {})
    unknown = sorted(set(gains) - set(DEFAULT_GAINS))
    if unknown:
        raise ValueError(f"unknown controller gain(s) {unknown}; allowed: {sorted(DEFAULT_GAINS)}")
    merged = {**DEFAULT_GAINS, **{k: v for k, v in gains.items() if v is not None}}
    if merged["k_SE"] is None:
        merged["k_SE"] = PAPER_K_SE
    return {k: float(v) for k, v in merged.items()}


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


class StateLayout(dict):
    """Named slices of the controller state z, appended in order (name -> slice)."""

    size = 0

    def add(self, name: str, n: int) -> None:
        self[name] = slice(self.size, self.size + n)
        self.size += n


class SlidingModeController:
    """The paper's `smc`: the control command with Delta_hat = 0.

    z holds the soft switch-on's initial state (y_0, v_0) when `soft_start` > 0 (constant).
    """

    kind = "smc"
    #: its law is vivsim.control.kernels' (the compiled step uses it; not inherited)
    compiled_law = True

    def __init__(
        self,
        plant: NominalPlant,
        *,
        start: float,
        gains: dict[str, float] | None = None,
        max_force: float | None = None,
        sensor_noise: float = default_of(CommonKeys, "sensor_noise"),
        seed: int = default_of(Network, "seed"),
        soft_start: float = 0.0,
    ):
        if max_force is not None and max_force <= 0:
            raise ValueError(f"max_force must be positive or None, got {max_force}")
        if sensor_noise < 0:
            raise ValueError(f"sensor_noise must be >= 0, got {sensor_noise}")
        if soft_start < 0:
            raise ValueError(f"soft_start must be >= 0, got {soft_start}")
        self.plant = plant
        self.start = float(start)
        self.gains = resolve_gains(gains)
        self.max_force = None if max_force is None else float(max_force)
        self.sensor_noise = float(sensor_noise)
        self.reference_rate = float(soft_start) * plant.omega_n  # w of the soft switch-on
        # a stream of its own, so noise does not shift with the network's random draws
        self._noise_rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x5E]))
        self._lift = 0.0  # lift at the step's start (the paper variant's network input)
        self._noise = np.zeros(2)  # noise on (y, y') latched at begin_step
        self._u_prev = 0.0  # applied command at the end of the last fluid step
        self._u_in = 0.0  # u_prev latched at begin_step (the paper variant's network input)
        self._kernel = None  # kernel(), made at its first call
        self.layout = StateLayout()
        self._build_layout()
        if self.reference_rate > 0:
            self.layout.add("reference", 2)

    @classmethod
    def from_parameters(cls, c, plant: NominalPlant) -> SlidingModeController:
        """The controller of a scenario's `controller` section, on the nominal plant."""
        v = variant_of(c)
        return cls(plant, start=c.start, gains=gains_of(c, v, plant.omega_n),
                   max_force=c.max_force, sensor_noise=c.sensor_noise, seed=c.network.seed,
                   soft_start=v.soft_start)  # fmt: skip

    def _build_layout(self) -> None:
        """Subclasses add their states first (the network weights lead z)."""

    @property
    def n_states(self) -> int:
        return self.layout.size

    # -- protocol ------------------------------------------------------------------------
    def initial_state(self, y: float = 0.0, vy: float = 0.0, lift: float = 0.0) -> np.ndarray:
        """z at switch-on from the measured state there (the reference starts on it)."""
        z = np.zeros(self.n_states)
        if "reference" in self.layout:
            z[self.layout["reference"]] = y, vy
        return z

    def begin_step(self, t: float, y: float, vy: float, lift: float, z: np.ndarray) -> None:
        self._lift = float(lift)
        if self.sensor_noise > 0.0:
            self._noise = self.sensor_noise * self._noise_rng.standard_normal(2)
        self._u_in = self._u_prev

    def evaluate(
        self, t: float, y: float, vy: float, lift: float, z: np.ndarray, rates: bool = True
    ) -> ControlOutput:
        """`rates=False` skips dz/dt (a trial evaluation of the command alone). Called only
        once the body has switched the controller on (its `switch_on`)."""
        ym, vym = y + self._noise[0], vy + self._noise[1]
        yd, vd, ad = self.reference(t, z)
        e, de = ym - yd, vym - vd
        s = sliding_surface(e, de, self.gains["lambda"])
        f = self.plant.f(ym, vym, lift)
        delta_hat, mu = self._estimate(ym, vym, lift, z)
        u_cmd = self.command(f, delta_hat, s, de, ad)
        u = self.saturate(u_cmd)
        slope = -1.0 / (self.plant.b * self.plant.mass) if u == u_cmd else 0.0
        dz = self._dz(ym, vym, lift, s, f, u, u_cmd, delta_hat, mu, z) if rates else None
        return ControlOutput(u=u, delta_hat=delta_hat, dz=dz, du_dlift=slope)

    def end_step(self, u: float) -> None:
        self._u_prev = float(u)

    def kernel(self) -> tuple:
        """The law's constants for the compiled step (vivsim.control.kernels.SLIDING)."""
        if self._kernel is None:
            g, p, lay = self.gains, self.plant, self.layout
            leakage, tau, network = self._network_parameters()
            floats = (g["lambda"], g["k_C"], g["Gamma"], g["lambda_D"], g["k_SE"], g["k_D"],
                      p.mass, p.stiffness, p.damping, p.b, self.start, self.reference_rate,
                      math.inf if self.max_force is None else self.max_force, leakage, tau)

            def offset(name):
                return lay[name].start if name in lay else -1

            ints = (int(self.max_force is not None), offset("w"),
                    lay["w"].stop - lay["w"].start if "w" in lay else 0, offset("estimator"),
                    offset("filter"), offset("chi"), offset("reference"), self.n_states)
            self._kernel = (kernels.SLIDING, np.array(floats, dtype=float),
                            np.array(ints, dtype=np.int64), *network)  # fmt: skip
        return self._kernel

    def _network_parameters(self) -> tuple:
        """(leakage, input filter, (centres, widths, scales)): none for smc."""
        return 0.0, 1.0, (kernels.NO_CENTRES, kernels.EMPTY, kernels.EMPTY)

    def latched(self) -> np.ndarray:
        """What begin_step latched, for the compiled step (vivsim.control.kernels)."""
        return np.array([self._noise[0], self._noise[1], self._lift, self._u_in, 0.0])

    def weights(self, z: np.ndarray) -> np.ndarray | None:
        return None

    def recorded_sizes(self) -> dict[str, int]:
        """The states a run records per sample (vivsim.output.schema.CONTROLLER_STATES): none."""
        return {}

    def recorded(self, z: np.ndarray) -> dict[str, np.ndarray]:
        return {}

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
    def reference(self, t: float, z: np.ndarray) -> tuple[float, float, float]:
        """(y_d, y_d', y_d''): rest, or the soft switch-on decay."""
        if self.reference_rate <= 0:
            return 0.0, 0.0, 0.0
        y0, v0 = z[self.layout["reference"]]
        return soft_reference(t - self.start, y0, v0, self.reference_rate)

    def command(self, f: float, delta_hat: float, s: float, de: float, ad: float = 0.0) -> float:
        """u = b^-1 (-f - Delta_hat + y_d'' - k_C s - lambda e')."""
        g = self.gains
        return (-f - delta_hat + ad - g["k_C"] * s - g["lambda"] * de) / self.plant.b

    def saturate(self, u: float) -> float:
        if self.max_force is None:
            return u
        return min(max(u, -self.max_force), self.max_force)

    def _estimate(self, y, vy, lift, z) -> tuple[float, np.ndarray | None]:
        """Delta_hat and the network activations; smc has no estimate."""
        return 0.0, None

    def _dz(self, y, vy, lift, s, f, u, u_cmd, delta_hat, mu, z) -> np.ndarray:
        return np.zeros(self.n_states)


ENTRIES = (ControllerEntry(kind="smc", build=SlidingModeController.from_parameters, keys=KEYS,
                           check=check_gains),)
