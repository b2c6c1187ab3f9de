"""Radial-basis-function network of the paper ('Hidden Layer and Activation Function').

Inputs X = [y, y', u, f_L]; n Gaussian neurons mu_i = exp(-|X - x0_i|^2 / (2 sigma_i^2)) and the
output Delta_hat = W_hat^T mu (paper eq. 'Deltahat eq').

The paper says only that centres x0_i and widths sigma_i are 'initialized randomly'. The four
inputs have different units and magnitudes, so one scalar width per neuron would be set by the
largest of them. Our choice: each input is divided by a scale (its expected free-vibration
magnitude, `DEFAULT_INPUT_SCALES`) before the distance is taken, which is the paper's formula in
scaled coordinates; centres are uniform in [-1, 1] per scaled input and widths uniform in
[sigma_min, sigma_max] (scaled units), all drawn from numpy.random.default_rng(seed).
Centres first (n x 4, row by row), then widths (n), so a given seed always gives the same net.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: expected magnitudes at Ur = 5, Re = 150: y ~ 0.6 D, y' ~ 0.8 m/s, lift f_L ~ 1 N/m. For u we
#: take 5 N/m, between the holding force (~2 N/m: lift plus disturbance) and the switch-on
#: transient (~15 N/m). A smaller u scale makes Delta_hat steep in u, and the one-step-delayed
#: loop u_prev -> Delta_hat -> u then has a gain above 1 and chatters: on the synthetic plant of
#: tests/test_control_learning.py a scale of 2 N/m gave Delta_hat jumps of 1.4 m/s^2 per step
#: with composite learning, against 0.015 with 5 N/m.
DEFAULT_INPUT_SCALES: dict[str, float] = {
    "y": 0.6,
    "vy": 0.8,
    "u": 5.0,
    "lift": 1.0,
    "sigma_min": 0.5,
    "sigma_max": 1.5,
}
INPUT_NAMES = ("y", "vy", "u", "lift")


def resolve_input_scales(input_scales: dict | None) -> dict[str, float]:
    scales = dict(input_scales or {})
    unknown = sorted(set(scales) - set(DEFAULT_INPUT_SCALES))
    if unknown:
        raise ValueError(
            f"unknown network input scale(s) {unknown}; allowed: {sorted(DEFAULT_INPUT_SCALES)}"
        )
    out = {**DEFAULT_INPUT_SCALES, **{k: float(v) for k, v in scales.items()}}
    bad = {k: v for k, v in out.items() if not v > 0}
    if bad or out["sigma_min"] > out["sigma_max"]:
        raise ValueError(f"network input scales must be positive, sigma_min <= sigma_max: {out}")
    return out


@dataclass(frozen=True)
class RBFNetwork:
    """Gaussian hidden layer; the output weights W_hat are the controller's state, not here."""

    centres: np.ndarray  #: (n, 4) centres x0_i in scaled input units
    widths: np.ndarray  #: (n,) widths sigma_i in scaled input units
    scales: np.ndarray  #: (4,) divisors of X = [y, y', u, f_L]

    @classmethod
    def random(cls, neurons: int, seed: int, input_scales: dict | None = None) -> RBFNetwork:
        if neurons < 1:
            raise ValueError(f"neurons must be >= 1, got {neurons}")
        sc = resolve_input_scales(input_scales)
        rng = np.random.default_rng(seed)
        centres = rng.uniform(-1.0, 1.0, size=(neurons, len(INPUT_NAMES)))
        widths = rng.uniform(sc["sigma_min"], sc["sigma_max"], size=neurons)
        scales = np.array([sc[k] for k in INPUT_NAMES])
        return cls(centres=centres, widths=widths, scales=scales)

    @property
    def neurons(self) -> int:
        return self.widths.size

    def activations(self, y: float, vy: float, u: float, lift: float) -> np.ndarray:
        """mu(X), shape (n,)."""
        x = np.array([y, vy, u, lift]) / self.scales
        d2 = np.sum((x - self.centres) ** 2, axis=1)
        return np.exp(-d2 / (2.0 * self.widths**2))
