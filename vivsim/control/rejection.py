"""How much of the uncertainty the sliding-mode family lets through: the closed loop's
linear response to the disturbance and to the lift, predicted from the gains, the network
and the plant (`smc`, `nn-simple`, `nn-composite`). `vivsim validate` and `vivsim run`
warn where the predicted suppression cannot reach `physics_checks.min_suppression`
(vivsim/data/reference.yaml; vivsim.scenario.physics).

Derivation (vivsim.control.smc, vivsim.control.nn, vivsim.control.uncertainty), once the
switch-on reference has decayed (y_d = 0). The true plant is y'' = f + b u + Delta with
the lumped uncertainty Delta = d1 K y + d2 b u + A sin(w t) (stiffness fraction d1,
actuator fraction d2, the paper's literal Delta1), and the controller's nominal part
f = (f_L - c y' - k y) / m uses the measured lift f_L. The command
b u = -f - Delta_hat - k_C s - lambda y', s = y' + lambda y, gives

    y''    = f + (1 + d2) b u + d1 K y + A sin(w t)                      (the body)
    e_D''  = Delta_hat - Delta - k_SE s_D - lambda_D e_D'                 (the estimator,
    Delta_hat' = Gamma |mu|^2 (s - k_D s_D)                                composite)

with e_D = y_hat - y, s_D = e_D' + lambda_D e_D (vivsim.control.learning_loop: the
network's output moves along mu with the learning bandwidth Gamma |mu|^2, |mu|^2 at rest);
simple learning has k_D = 0 and no estimator, `smc` has Delta_hat = 0. That is
x' = A x + B w with x = (y, y', Delta_hat, e_D, e_D') (the kind's subset) and two inputs
w = (the disturbance A sin(w t), m/s^2; the lift f_L, N/m).

- `smc`: all of Delta acts. The lift enters through the actuator error only (with d2 = 0
  the command cancels it), and d1, d2 also change the loop's poles.
- The learning laws: the network's inputs (y, y', the nominal command u_0, f_L) carry
  every state-dependent part of Delta, d1 K y + d2 b (u_0 - Delta_hat / b), so a converged
  network holds those, lift included, and the loop is the nominal one. What it cannot
  hold as a function of its inputs is the disturbance A sin(w t), which the adaptive loop
  must track, with its bandwidth scaled by the actuator's 1 + d2 (the -d2 Delta_hat part of
  Delta; vivsim.control.nn). The network's approximation error is neglected (the law may fall
  short of the prediction), and so is the orbit's change of |mu|^2 (it may do better at
  high frequency).

In the controlled state the body is nearly still, so the lift is the fixed cylinder's: an
amplitude C_L (1/2) rho U^2 D at the shedding frequency 2 pi St U / D. The residual
amplitude is the sum of the two harmonic responses (their frequencies differ, so their
peaks meet over a long window): y_c = |H_d(j w)| A + |H_L(j w_s)| L. The predicted
suppression is 1 - y_c / y_free.

The robust variant's input filter (time constant tau) feeds the network the nominal
command b u_0 = -f - k_C s - lambda y' through a low-pass, so what it can hold is
d2 b u_0f, not d2 b u_0: the difference d2 (b u_0 - b u_0f) acts on the body, with the
state b u_0f' = (b u_0 - b u_0f) / tau. It passes the part of the lift (and of the
loop's own motion) above 1 / tau through the actuator error; with d2 = 0 it is nothing.

Neglected: saturation, the robust variant's e-modification and anti-windup, the change
of |mu|^2 along the orbit, and the lift's own response to the small residual motion.
validation/rejection_check.py sets the prediction beside the wake-oscillator control
map, point by point (results/control_map/REJECTION.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: names of the closed loop's states, in order; a kind uses a prefix-free subset, then
#: the input filter's state where it has one
STATES = ("y", "vy", "delta_hat", "e_D", "de_D")
FILTER_STATE = "bu0_f"


@dataclass(frozen=True)
class Loop:
    """The closed loop x' = A x + B w, w = (disturbance, lift), output y."""

    A: np.ndarray
    B: np.ndarray
    states: tuple[str, ...]

    def response(self, omega: float) -> np.ndarray:
        """|y / w_i| at angular frequency omega: (m per m/s^2, m per N/m)."""
        n = self.A.shape[0]
        h = np.linalg.solve(1j * omega * np.eye(n) - self.A, self.B)[0]
        return np.abs(h)

    @property
    def stable(self) -> bool:
        return bool(np.all(np.linalg.eigvals(self.A).real < 0.0))


def input_filter(controller) -> float:
    """The network inputs' time constant of a built controller (s; 0 for `smc` and for
    variants without the filter)."""
    variant = getattr(controller, "variant", None)
    return float(variant.input_filter) if variant is not None else 0.0


def closed_loop(kind: str, gains: dict[str, float], mass: float, stiffness: float,
                damping: float, b: float, uncertainty_stiffness: float,
                stiffness_fraction: float, actuator_fraction: float,
                learning_bandwidth: float = 0.0, input_filter: float = 0.0) -> Loop:  # fmt: skip
    """The linear closed loop of `kind` (module docstring). `uncertainty_stiffness` is the
    K of Delta1 = d1 K y; `learning_bandwidth` Gamma |mu|^2 (1/s^2), `input_filter` the
    network inputs' time constant (s; 0: none), learning laws only."""
    states = {"smc": STATES[:2], "nn-simple": STATES[:3], "nn-composite": STATES}[kind]
    filtered = kind != "smc" and input_filter > 0
    states += (FILTER_STATE,) if filtered else ()
    n = len(states)
    e = np.eye(n + 2)  # a linear expression: its coefficients on (x, w)
    y, vy = e[0], e[1]
    d_hat = e[2] if n > 2 else np.zeros(n + 2)
    dist, lift = e[n], e[n + 1]
    lam, k_c = gains["lambda"], gains["k_C"]
    f = (lift - damping * vy - stiffness * y) / mass
    s = vy + lam * y
    bu = -f - d_hat - k_c * s - lam * vy
    if kind == "smc":
        delta = stiffness_fraction * uncertainty_stiffness * y + actuator_fraction * bu + dist
    else:  # the converged network holds Delta's state-dependent part (module docstring)
        delta = -actuator_fraction * d_hat + dist
    if filtered:  # ... of its filtered inputs: the unfiltered rest acts
        bu0, bu0_f = bu + d_hat, e[n - 1]
        delta = delta + actuator_fraction * (bu0 - bu0_f)
    rows = [vy, f + bu + delta]
    if kind == "nn-simple":
        rows.append(learning_bandwidth * s)
    if kind == "nn-composite":
        e_d, de_d = e[3], e[4]
        s_d = de_d + gains["lambda_D"] * e_d
        rows.append(learning_bandwidth * (s - gains["k_D"] * s_d))
        rows += [de_d, d_hat - delta - gains["k_SE"] * s_d - gains["lambda_D"] * de_d]
    if filtered:
        rows.append((bu0 - bu0_f) / input_filter)
    m = np.array(rows)
    return Loop(A=m[:, :n], B=m[:, n:], states=states)


@dataclass(frozen=True)
class Residual:
    """The predicted controlled amplitude and its two parts (m)."""

    disturbance: float
    lift: float
    stable: bool

    @property
    def total(self) -> float:
        return self.disturbance + self.lift if self.stable else float("inf")

    def suppression(self, y_free: float) -> float:
        """Percent: 100 (1 - y_c / y_free); -inf for an unstable loop."""
        return 100.0 * (1.0 - self.total / y_free) if self.stable else float("-inf")


def residual(loop: Loop, amplitude: float, omega: float, lift_amplitude: float,
             shedding_omega: float) -> Residual:  # fmt: skip
    """y_c's parts: the disturbance A sin(omega t) and the fixed cylinder's lift."""
    return Residual(disturbance=float(loop.response(omega)[0] * abs(amplitude)),
                    lift=float(loop.response(shedding_omega)[1] * abs(lift_amplitude)),
                    stable=loop.stable)  # fmt: skip
