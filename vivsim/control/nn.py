"""Neural-network sliding-mode controllers: simple and composite learning.

Both add Delta_hat = W_hat^T mu(X) to the `smc` command (paper 'Formulation of Controller
Design'), with the network inputs X = [y, y', u, f_L].

- `nn-simple` (paper eq. 'updating rule'): W_hat' = Gamma mu eps, eps = s.
- `nn-composite` (paper 'Composite Learning Method'): an estimator
  y_hat'' = f + b u + Delta_hat - k_SE s_D - lambda_D e_D', e_D = y_hat - y,
  s_D = e_D' + lambda_D e_D, and W_hat' = Gamma mu eps with eps = s - k_D s_D. The
  estimator uses the applied (saturated) u, so it predicts what the plant really received.

With Delta = W^T mu exactly, the Lyapunov functions V = (s^2 + W~^T W~ / Gamma)/2 and
V = (s^2 + k_D s_D^2 + W~^T W~ / Gamma)/2 have V' = -k_C s^2 and -k_C s^2 - k_D k_SE s_D^2.

The robust variant (vivsim.control.variants) changes three things, each a controller state
or a term of the law:
- e-modification (Narendra & Annaswamy, IEEE TAC 32(2):134-145, 1987):
  W_hat' = Gamma (mu eps - nu |eps| W_hat). The leak is proportional to the error, so it
  vanishes when tracking is good, and W_hat stays in a ball of radius ~ |mu| / nu whatever
  the excitation, which rules out the drift and bursting of the unmodified law over long
  horizons (Ioannou & Sun, Robust Adaptive Control, 1996, section 8.5);
- anti-windup by the augmented error (Karason & Annaswamy, IEEE TAC 39(11):2325-2330,
  1994): with the applied u = u_cmd + du, s' = -k_C s + Delta - Delta_hat + b du; the state
  chi' = -k_C chi + b du carries the part caused by saturation, and the network learns from
  s - chi, whose dynamics are those of the unsaturated loop;
- the network's u input is the command of the nominal law, u_0 = u_cmd + Delta_hat / b
  (what the command would be without the network), and both it and f_L pass through the
  low-pass filter tau x_f' = x - x_f (states), instead of the applied u of the previous
  fluid step and f_L at its start. The applied u depends on Delta_hat, so feeding it back
  into the network closes a loop u -> Delta_hat -> u whose gain m dDelta_hat/du exceeds 1
  for steep weights: it oscillates, and a filter's lag makes it worse. u_0 does not depend
  on Delta_hat, so that loop is absent by construction; Delta2 u = a b (u_0 - Delta_hat/b)
  stays representable as a function of u_0 (the -a Delta_hat part only rescales the
  learning gain by 1 + a).
"""

from __future__ import annotations

import numpy as np

from vivsim.common.parameters import default_of
from vivsim.control.base import CommonKeys, ControllerEntry, NominalPlant
from vivsim.control.rbf import RBFNetwork
from vivsim.control.sliding_parameters import KEYS, Network, check_gains, gains_of, variant_of
from vivsim.control.smc import SlidingModeController, sliding_surface
from vivsim.control.variants import VARIANTS, Variant


class NNSimpleController(SlidingModeController):
    """`nn-simple`: z = [W_hat (n), filtered (u, f_L), chi, reference] (the last three as
    the variant asks), W_hat' = Gamma (mu eps - nu |eps| W_hat), eps = s (- chi)."""

    kind = "nn-simple"
    compiled_law = True

    def __init__(
        self,
        plant: NominalPlant,
        *,
        start: float,
        gains: dict[str, float] | None = None,
        neurons: int = default_of(Network, "neurons"),
        seed: int = default_of(Network, "seed"),
        max_force: float | None = None,
        sensor_noise: float = default_of(CommonKeys, "sensor_noise"),
        input_scales: dict | None = None,
        variant: Variant = VARIANTS["paper"],
    ):
        self.variant = variant
        if variant.scaling == "plant":
            self.network = RBFNetwork.for_plant(neurons, seed, plant, input_scales)
        else:
            self.network = RBFNetwork.random(neurons, seed, input_scales)
        super().__init__(
            plant,
            start=start,
            gains=gains,
            max_force=max_force,
            sensor_noise=sensor_noise,
            seed=seed,
            soft_start=variant.soft_start,
        )

    @classmethod
    def from_parameters(cls, c, plant: NominalPlant) -> NNSimpleController:
        """The controller of a scenario's `controller` section, on the nominal plant."""
        v = variant_of(c)
        return cls(plant, start=c.start, gains=gains_of(c, v, plant.omega_n),
                   neurons=c.network.neurons, seed=c.network.seed, max_force=c.max_force,
                   sensor_noise=c.sensor_noise, variant=v)  # fmt: skip

    def _build_layout(self) -> None:
        self.layout.add("w", self.network.neurons)
        self._estimator_states()
        if self.variant.input_filter > 0:
            self.layout.add("filter", 2)
        if self.variant.anti_windup:
            self.layout.add("chi", 1)

    def _estimator_states(self) -> None:
        """Composite learning adds (y_hat, y_hat')."""

    def initial_state(self, y: float = 0.0, vy: float = 0.0, lift: float = 0.0) -> np.ndarray:
        """W_hat = 0, the filters on the nominal command and the lift at switch-on."""
        z = super().initial_state(y, vy, lift)
        if "filter" in self.layout:
            yd, vd, ad = self.reference(self.start, z)
            s = sliding_surface(y - yd, vy - vd, self.gains["lambda"])
            u_nominal = self.command(self.plant.f(y, vy, lift), 0.0, s, vy - vd, ad)
            z[self.layout["filter"]] = u_nominal, lift
        return z

    def _network_parameters(self) -> tuple:
        net = self.network
        return (self.variant.leakage, self.variant.input_filter or 1.0,
                (np.ascontiguousarray(net.centres, dtype=float),
                 np.ascontiguousarray(net.widths, dtype=float),
                 np.ascontiguousarray(net.scales, dtype=float)))  # fmt: skip

    def weights(self, z: np.ndarray) -> np.ndarray:
        """W_hat, a view of the first n entries of z."""
        return z[self.layout["w"]]

    def recorded_sizes(self) -> dict[str, int]:
        return {"w_hat": self.network.neurons}

    def recorded(self, z: np.ndarray) -> dict[str, np.ndarray]:
        return {"w_hat": self.weights(z)}

    def network_inputs(self, y: float, vy: float, z: np.ndarray) -> tuple[float, float]:
        """The (u, f_L) the network sees: filtered states, or the step's samples."""
        if "filter" in self.layout:
            u_f, lift_f = z[self.layout["filter"]]
            return float(u_f), float(lift_f)
        return self._u_in, self._lift

    def _estimate(self, y, vy, lift, z):
        u_in, lift_in = self.network_inputs(y, vy, z)
        mu = self.network.activations(y, vy, u_in, lift_in)
        return float(self.weights(z) @ mu), mu

    def learning_error(self, y, vy, s, z) -> float:
        """eps of W_hat' = Gamma mu eps: s, less the saturation-induced chi."""
        return s - z[self.layout["chi"]][0] if "chi" in self.layout else s

    def _dz(self, y, vy, lift, s, f, u, u_cmd, delta_hat, mu, z):
        dz = np.zeros(self.n_states)
        eps = self.learning_error(y, vy, s, z)
        leak = self.variant.leakage * abs(eps)  # e-modification
        dz[self.layout["w"]] = self.gains["Gamma"] * (mu * eps - leak * self.weights(z))
        if "filter" in self.layout:
            u_f, lift_f = z[self.layout["filter"]]
            u_nominal = u_cmd + delta_hat / self.plant.b  # the command without the network
            dz[self.layout["filter"]] = (
                (u_nominal - u_f) / self.variant.input_filter,
                (lift - lift_f) / self.variant.input_filter,
            )
        if "chi" in self.layout:
            chi = z[self.layout["chi"]][0]
            dz[self.layout["chi"]] = -self.gains["k_C"] * chi + self.plant.b * (u - u_cmd)
        return dz


class NNCompositeController(NNSimpleController):
    """`nn-composite`: a state estimator (y_hat, y_hat') drives the learning too."""

    kind = "nn-composite"
    compiled_law = True

    def _estimator_states(self) -> None:
        self.layout.add("estimator", 2)

    def initial_state(self, y: float = 0.0, vy: float = 0.0, lift: float = 0.0) -> np.ndarray:
        """W_hat = 0; the estimator starts on the measured state, so e_D(start) = 0."""
        z = super().initial_state(y, vy, lift)
        z[self.layout["estimator"]] = y, vy
        return z

    def estimator_surface(self, y: float, vy: float, z: np.ndarray) -> tuple[float, float]:
        """(s_D, e_D') for the measured (y, y') and estimator state in z."""
        y_hat, vy_hat = z[self.layout["estimator"]]
        e_d, de_d = y_hat - y, vy_hat - vy
        return sliding_surface(e_d, de_d, self.gains["lambda_D"]), de_d

    def learning_error(self, y, vy, s, z) -> float:
        s_d, _ = self.estimator_surface(y, vy, z)
        return super().learning_error(y, vy, s, z) - self.gains["k_D"] * s_d

    def _dz(self, y, vy, lift, s, f, u, u_cmd, delta_hat, mu, z):
        g = self.gains
        dz = super()._dz(y, vy, lift, s, f, u, u_cmd, delta_hat, mu, z)
        s_d, de_d = self.estimator_surface(y, vy, z)
        est = self.layout["estimator"]
        dz[est] = (
            z[est][1],
            f + self.plant.b * u + delta_hat - g["k_SE"] * s_d - g["lambda_D"] * de_d,
        )
        return dz


def _neurons(c) -> int:
    return c.network.neurons


def _loop_warnings(controller, minimum: float) -> list[str]:
    from vivsim.control.learning_loop import damping_warnings

    return damping_warnings(controller, minimum)


ENTRIES = (
    ControllerEntry(kind="nn-simple", build=NNSimpleController.from_parameters, keys=KEYS,
                    recorded_floats=_neurons, warnings=_loop_warnings, check=check_gains),
    ControllerEntry(kind="nn-composite", build=NNCompositeController.from_parameters,
                    keys=KEYS, recorded_floats=_neurons, warnings=_loop_warnings,
                    check=check_gains),
)  # fmt: skip
