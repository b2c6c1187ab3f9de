"""Radial-basis-function network of the paper ('Hidden Layer and Activation Function').

Inputs X = [y, y', u, f_L]; n Gaussian neurons mu_i = exp(-|X/S - c_i|^2 / (2 sigma_i^2)) and
the output Delta_hat = W_hat^T mu (paper eq. 'Deltahat eq'). The four inputs have different
units, so each is divided by a scale S_k before the distance is taken (the paper's formula
in scaled coordinates); the paper says only that centres and widths are 'initialized
randomly'.

Two set-ups (`controller.network.scaling`):

- `plant` (default): the scales are the envelope of free VIV of *this* scenario, from its
  nominal plant and the flow, so the network covers the operating range at any Re, Ur or
  mass: y ~ D (lock-in amplitudes are of order one diameter), y' ~ omega_n D, f_L ~ the
  dynamic-pressure force rho U^2 D / 2 (lift coefficients of order one), and u ~ K D, the
  spring force at one diameter: the command that holds the body (lift plus disturbance,
  ~0.3-2 N/m at the paper's case) and the soft switch-on transient (~2 m omega_n y'_max,
  3 N/m) both lie inside +-1.3 scaled units. Centres fill [-1, 1]^4 by a scrambled Halton
  sequence (even coverage where uniform draws of 15 points leave holes), widths uniform in
  [h, 2 h] with h = 2 n^(-1/4) the centres' spacing (1.0 for 15 neurons): neighbours
  overlap, so the activations at the controlled operating point do not collapse (their
  energy |mu|^2 sets the learning bandwidth Gamma |mu|^2) and the output is smooth.
- `paper`: the fixed magnitudes of the paper's case (`PAPER_INPUT_SCALES`) and centres drawn
  uniformly, as in vivsim's first milestone; kept so the reproduction tables can be
  regenerated exactly.

Both draw from numpy.random.default_rng(seed) (and the Halton scramble from the same seed),
so a seed always gives the same network.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vivsim.common.units import DIAMETER, FORCE_SCALE
from vivsim.control.base import NominalPlant

#: paper set-up: magnitudes at Ur = 5, Re = 150 (y ~ 0.6 D, y' ~ 0.8 m/s, lift ~ 1 N/m, u
#: ~ 5 N/m, between the holding force and the switch-on transient)
PAPER_INPUT_SCALES: dict[str, float] = {
    "y": 0.6,
    "vy": 0.8,
    "u": 5.0,
    "lift": 1.0,
    "sigma_min": 0.5,
    "sigma_max": 1.5,
}
INPUT_NAMES = ("y", "vy", "u", "lift")


def fill_distance(neurons: int, dims: int = len(INPUT_NAMES)) -> float:
    """Spacing of n evenly spread centres in [-1, 1]^d: 2 n^(-1/d)."""
    return 2.0 * neurons ** (-1.0 / dims)


def plant_scales(plant: NominalPlant, neurons: int = 15) -> dict[str, float]:
    """Input scales from the nominal plant and the flow, widths from the centres' spacing
    h: sigma in [h, 2 h], so neighbours overlap and the network interpolates over the
    envelope instead of memorising points (module docstring)."""
    omega_n = math.sqrt(plant.stiffness / plant.mass)
    h = fill_distance(neurons)
    return {
        "y": DIAMETER,
        "vy": omega_n * DIAMETER,
        "u": plant.stiffness * DIAMETER,
        "lift": FORCE_SCALE,
        "sigma_min": h,
        "sigma_max": 2.0 * h,
    }


def resolve_input_scales(input_scales: dict | None, base: dict | None = None) -> dict[str, float]:
    """`base` (default: the paper's scales) overridden by `input_scales`, checked."""
    base = PAPER_INPUT_SCALES if base is None else base
    scales = dict(input_scales or {})
    unknown = sorted(set(scales) - set(base))
    if unknown:
        raise ValueError(
            f"unknown network input scale(s) {unknown}; allowed: {sorted(base)}"
        )
    out = {**base, **{k: float(v) for k, v in scales.items()}}
    bad = {k: v for k, v in out.items() if not v > 0}
    if bad or out["sigma_min"] > out["sigma_max"]:
        raise ValueError(f"network input scales must be positive, sigma_min <= sigma_max: {out}")
    return out


@dataclass(frozen=True)
class RBFNetwork:
    """Gaussian hidden layer; the output weights W_hat are the controller's state, not here."""

    centres: np.ndarray  #: (n, 4) centres c_i in scaled input units
    widths: np.ndarray  #: (n,) widths sigma_i in scaled input units
    scales: np.ndarray  #: (4,) divisors S of X = [y, y', u, f_L]

    @classmethod
    def random(cls, neurons: int, seed: int, input_scales: dict | None = None) -> RBFNetwork:
        """The paper set-up: centres uniform in [-1, 1]^4, then widths, from one generator."""
        if neurons < 1:
            raise ValueError(f"neurons must be >= 1, got {neurons}")
        sc = resolve_input_scales(input_scales)
        rng = np.random.default_rng(seed)
        centres = rng.uniform(-1.0, 1.0, size=(neurons, len(INPUT_NAMES)))
        widths = rng.uniform(sc["sigma_min"], sc["sigma_max"], size=neurons)
        return cls(centres=centres, widths=widths, scales=np.array([sc[k] for k in INPUT_NAMES]))

    @classmethod
    def for_plant(
        cls, neurons: int, seed: int, plant: NominalPlant, input_scales: dict | None = None
    ) -> RBFNetwork:
        """The plant set-up: scales from `plant_scales`, Halton centres, uniform widths."""
        if neurons < 1:
            raise ValueError(f"neurons must be >= 1, got {neurons}")
        sc = resolve_input_scales(input_scales, plant_scales(plant, neurons))
        from scipy.stats import qmc  # ~50 MB and ~1 s to import: only when centres are drawn

        halton = qmc.Halton(d=len(INPUT_NAMES), scramble=True, seed=seed)
        centres = 2.0 * halton.random(neurons) - 1.0
        rng = np.random.default_rng(seed)
        widths = rng.uniform(sc["sigma_min"], sc["sigma_max"], size=neurons)
        return cls(centres=centres, widths=widths, scales=np.array([sc[k] for k in INPUT_NAMES]))

    @property
    def neurons(self) -> int:
        return self.widths.size

    def activations(self, y: float, vy: float, u: float, lift: float) -> np.ndarray:
        """mu(X), shape (n,)."""
        x = np.array([y, vy, u, lift]) / self.scales
        d = x - self.centres
        # the compiled kernel's order of sums and libm's exp: numpy's reductions and its
        # SIMD exp (AVX-512) differ in the last bit, and the two steps agree bit for bit
        d2 = ((d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) + d[:, 2] * d[:, 2]) + d[:, 3] * d[:, 3]
        return np.array(list(map(math.exp, -d2 / (2.0 * self.widths**2))))
