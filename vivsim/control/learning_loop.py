"""How well damped the learning loops of the network controllers are (`nn-simple`,
`nn-composite`): closed-loop eigenvalues of the linearised laws, from the gains and the
network on the nominal plant. `vivsim validate` and `vivsim run` warn below
`physics_checks.min_damping_ratio` (vivsim/data/reference.yaml; vivsim.scenario.physics).

Derivation (vivsim.control.smc, vivsim.control.nn). On the plant y'' = f + b u + Delta,
with Delta = W^T mu for ideal weights W, the command cancels f and b exactly, so the plant
drops out. Let W~ = W_hat - W, so Delta_hat - Delta = W~^T mu =: phi. Then

- sliding surface s = e' + lambda e:         s' = (Delta - Delta_hat) - k_C s = -k_C s - phi,
  and e' = s - lambda e (a first-order filter of s: a real pole at -lambda);
- estimator (composite only), e_D = y_hat - y, s_D = e_D' + lambda_D e_D: from
  y_hat'' = f + b u + Delta_hat - k_SE s_D - lambda_D e_D' less the plant,
  e_D'' = phi - k_SE s_D - lambda_D e_D', so  s_D' = e_D'' + lambda_D e_D' = phi - k_SE s_D,
  and e_D' = s_D - lambda_D e_D (a real pole at -lambda_D);
- learning W_hat' = Gamma mu eps, eps = s - k_D s_D (k_D = 0: simple learning). With the
  activations treated as constant over the loop's period, phi' = mu^T W~' =
  Gamma |mu|^2 (s - k_D s_D): of the n weights only the direction of mu is in the loop,
  with the learning bandwidth Gamma |mu|^2.

So (s, s_D, phi) obey x' = A x with

    A = [[-k_C,            0,     -1],
         [   0,        -k_SE,      1],
         [G M,    -G M k_D,        0]],   G M = Gamma |mu|^2,

(simple learning: the 2 x 2 block of s and phi), whose Lyapunov function
V = (s^2 + k_D s_D^2 + phi^2 / (Gamma |mu|^2)) / 2 has V' = -k_C s^2 - k_D k_SE s_D^2, the
paper's. Its eigenvalues are computed with numpy; the damping ratio of a complex pair is
-Re(p) / |p|, and the loop's is the smallest (1 when every pole is real). With k_SE = k_C = k
the polynomial factors: (p + k)(p^2 + k p + G M (1 + k_D)), so zeta = k / (2 sqrt(G M
(1 + k_D))); with the paper's k_SE = 0.01 the estimator pair keeps almost none of k_C's
damping: the composite update's loop through the estimator.

|mu|^2 is taken at the controlled operating point, the body at rest with zero command and
lift (X = 0), of the scenario's own network (its scaling, neurons and seed). Neglected: the
robust variant's e-modification (its leak nu |eps| W_hat adds damping, so the figure is
conservative), its anti-windup state (chi' = -k_C chi unsaturated: a real pole) and input
filter (the activations are held constant), and saturation. Checked against the
integrated controller (tests/control/test_learning_loop.py): the ringing of s_D after a
step in Delta has the predicted frequency and decay rate to a few per cent.

At the paper's plant and gains: the paper variant (|mu|^2 = 4.6, k_SE = 0.01) has
zeta = 0.016; the robust default (|mu|^2 = 8.45, k_SE = k_C = 1.5) 0.080; simple learning
(robust) 0.21.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: rest: the controlled operating point (y, y', u, f_L) where |mu|^2 is taken
OPERATING_POINT = (0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class LoopDamping:
    """The learning loop's smallest damping ratio and the pole that has it."""

    damping_ratio: float
    #: that pole's frequency |p| (rad/s); 0 when every pole is real
    frequency: float
    #: Gamma |mu|^2 of the linearisation (1/s^2)
    bandwidth: float


def loop_matrix(gains: dict[str, float], mu_squared: float, composite: bool) -> np.ndarray:
    """A of x' = A x, x = (s, s_D, phi) (composite) or (s, phi) (simple): module docstring."""
    k_c, gm = gains["k_C"], gains["Gamma"] * mu_squared
    if not composite:
        return np.array([[-k_c, -1.0], [gm, 0.0]])
    return np.array([[-k_c, 0.0, -1.0],
                     [0.0, -gains["k_SE"], 1.0],
                     [gm, -gm * gains["k_D"], 0.0]])  # fmt: skip


def loop_damping(gains: dict[str, float], mu_squared: float, composite: bool) -> LoopDamping:
    """The smallest damping ratio of the loop's poles (1 if all are real)."""
    poles = np.linalg.eigvals(loop_matrix(gains, mu_squared, composite))
    pairs = [p for p in poles if abs(p.imag) > 1e-12 * max(1.0, abs(p))]
    bandwidth = gains["Gamma"] * mu_squared
    if not pairs:
        return LoopDamping(1.0, 0.0, bandwidth)
    worst = min(pairs, key=lambda p: -p.real / abs(p))
    return LoopDamping(float(-worst.real / abs(worst)), float(abs(worst)), bandwidth)


def activation_energy(network) -> float:
    """|mu|^2 of an RBF network (vivsim.control.rbf) at the operating point."""
    mu = network.activations(*OPERATING_POINT)
    return float(mu @ mu)


def smallest_k_se(gains: dict[str, float], mu_squared: float, target: float) -> float | None:
    """The smallest k_SE (1/s, up to 100 k_C) that brings the composite loop to `target`
    (None if none does: then the sliding loop, k_C against Gamma |mu|^2, limits it)."""
    for k_se in np.geomspace(max(gains["k_SE"], 1e-3), 100.0 * gains["k_C"], 400):
        if loop_damping({**gains, "k_SE": float(k_se)}, mu_squared, True).damping_ratio >= target:
            return float(k_se)
    return None


def damping_warnings(controller, minimum: float) -> list[str]:
    """One line if a built network controller's learning loop is damped below `minimum`."""
    composite = "estimator" in controller.layout
    mu2 = activation_energy(controller.network)
    d = loop_damping(controller.gains, mu2, composite)
    if not d.damping_ratio < minimum:
        return []
    g = controller.gains
    if composite:
        k_se = smallest_k_se(g, mu2, minimum)
        loop = "the composite update's loop through the estimator"
        remedy = (f"raise controller.gains.k_SE to {_up(k_se)} 1/s or more"
                  if k_se is not None else "raise controller.gains.k_C or lower Gamma")
    else:
        loop = "the learning loop of the sliding surface"
        need = 2 * minimum * math.sqrt(g["Gamma"] * mu2)  # zeta = k_C / (2 sqrt(Gamma |mu|^2))
        remedy = f"raise controller.gains.k_C to {_up(need)} 1/s or more, or lower Gamma"
    return [f"controller ({controller.kind}): {loop} is poorly damped, damping ratio "
            f"{d.damping_ratio:.2g} < {minimum:g} (linearised, Gamma |mu|^2 = "
            f"{d.bandwidth:.3g} 1/s^2 at rest; vivsim.control.learning_loop): it rings at "
            f"{d.frequency:.2g} rad/s after every disturbance; {remedy}"]


def _up(x: float) -> str:
    """x rounded up to two significant digits, as text."""
    digits = 1 - math.floor(math.log10(abs(x)))
    return f"{math.ceil(x * 10**digits) / 10**digits:g}"
