"""Neural-network sliding-mode controllers: simple and composite learning.

Both add Delta_hat = W_hat^T mu(X) to the `smc` command (paper 'Formulation of Controller
Design'). The network inputs are X = [y, y', u, f_L] with u = u_prev, the applied command of the
previous fluid step, latched at `begin_step`: the command depends on Delta_hat, which depends on
u, and we break that algebraic loop explicitly with a one-step delay instead of iterating.

- `nn-simple` (paper eq. 'updating rule'): z = W_hat, W_hat' = Gamma mu s.
- `nn-composite` (paper 'Composite Learning Method'): z = [W_hat, y_hat, y_hat'],
  y_hat'' = f + b u + Delta_hat - k_SE s_D - lambda_D e_D', e_D = y_hat - y,
  s_D = e_D' + lambda_D e_D, W_hat' = Gamma mu (s - k_D s_D). The estimator uses the applied
  (saturated) u, so it predicts what the plant really received.

With Delta = W^T mu exactly, the Lyapunov functions V = (s^2 + W~^T W~ / Gamma)/2 and
V = (s^2 + k_D s_D^2 + W~^T W~ / Gamma)/2 have V' = -k_C s^2 and -k_C s^2 - k_D k_SE s_D^2.
"""

from __future__ import annotations

import numpy as np

from vivsim.control.base import NominalPlant
from vivsim.control.rbf import RBFNetwork
from vivsim.control.smc import SlidingModeController, sliding_surface


class NNSimpleController(SlidingModeController):
    """`nn-simple`: z = W_hat (n neurons), W_hat' = Gamma mu s."""

    kind = "nn-simple"

    def __init__(
        self,
        plant: NominalPlant,
        *,
        start: float,
        gains: dict[str, float] | None = None,
        neurons: int = 15,
        seed: int = 1,
        max_force: float | None = None,
        sensor_noise: float = 0.0,
        input_scales: dict | None = None,
    ):
        super().__init__(
            plant,
            start=start,
            gains=gains,
            max_force=max_force,
            sensor_noise=sensor_noise,
            seed=seed,
        )
        self.network = RBFNetwork.random(neurons, seed, input_scales)
        self.n_states = self.network.neurons

    def weights(self, z: np.ndarray) -> np.ndarray:
        """W_hat, a view of the first n entries of z."""
        return z[: self.network.neurons]

    def _estimate(self, y, vy, z):
        mu = self.network.activations(y, vy, self._u_in, self._lift)
        return float(self.weights(z) @ mu), mu

    def _dz(self, y, vy, s, f, u, mu, z):
        return self.gains["Gamma"] * mu * s


class NNCompositeController(NNSimpleController):
    """`nn-composite`: z = [W_hat, y_hat, y_hat'], a state estimator drives the learning."""

    kind = "nn-composite"

    def __init__(self, plant: NominalPlant, **kwargs):
        super().__init__(plant, **kwargs)
        self.n_states = self.network.neurons + 2

    def initial_state(self, y: float = 0.0, vy: float = 0.0) -> np.ndarray:
        """W_hat = 0; the estimator starts on the measured state, so e_D(start) = 0."""
        z = np.zeros(self.n_states)
        z[-2:] = y, vy
        return z

    def estimator_surface(self, y: float, vy: float, z: np.ndarray) -> tuple[float, float]:
        """(s_D, e_D') for the measured (y, y') and estimator state in z."""
        e_d, de_d = z[-2] - y, z[-1] - vy
        return sliding_surface(e_d, de_d, self.gains["lambda_D"]), de_d

    def _dz(self, y, vy, s, f, u, mu, z):
        g = self.gains
        s_d, de_d = self.estimator_surface(y, vy, z)
        delta_hat = float(self.weights(z) @ mu)
        ddy_hat = f + self.plant.b * u + delta_hat - g["k_SE"] * s_d - g["lambda_D"] * de_d
        dz = np.empty(self.n_states)
        dz[:-2] = g["Gamma"] * mu * (s - g["k_D"] * s_d)
        dz[-2] = z[-1]
        dz[-1] = ddy_hat
        return dz
