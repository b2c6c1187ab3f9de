"""Measured against predicted: the control map's suppression beside vivsim.control.rejection's
linear prediction, point by point (no new runs).

    python validation/rejection_check.py [--map results/control_map/map.csv]
        [--out results/control_map/REJECTION.md]

For every point of the map (validation/control_map.py: robust variant, default gains,
network seed 1) and every controller, the prediction takes the point's plant (m*, Ur), its
uncertainty (Delta1 -0.2 K y, the actuator fraction, the disturbance 0.5 m/s^2 at the
point's omega), the controller's gains and network as the run built them (|mu|^2 at rest),
the lift amplitude and St of the point's wake model (its calibration's C_L0 and St, else
the generic coefficients), and the point's measured free y_max. Writes REJECTION.md (the
error of the prediction per controller, and on which side of 98 % each point falls) and
rejection.png/.pdf beside it.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import harness  # noqa: E402

from vivsim.common.parameters import default_of  # noqa: E402
from vivsim.common.reference import load_reference  # noqa: E402
from vivsim.common.units import DISPLACED_MASS, FORCE_SCALE  # noqa: E402
from vivsim.control.base import NominalPlant  # noqa: E402
from vivsim.control.learning_loop import activation_energy  # noqa: E402
from vivsim.control.parameters import make_controller  # noqa: E402
from vivsim.control.rejection import closed_loop, input_filter, residual  # noqa: E402
from vivsim.control.uncertainty import UncertaintyParameters  # noqa: E402
from vivsim.fluid.wake_oscillator.calibration_files import calibration_coefficients  # noqa: E402
from vivsim.fluid.wake_oscillator.parameters import WakeOscillatorParameters  # noqa: E402
from vivsim.report.sections_map import CONTROLLERS, LABELS  # noqa: E402

AMPLITUDE, STIFFNESS_FRACTION = 0.5, -0.2  # the map's disturbance and Delta1
FIGURE_FLOOR = 50.0  # %: the figure's lower limit on both axes
ACTUATOR_FRACTION = default_of(UncertaintyParameters, "actuator_fraction")  # the plant map's


def wake_lift(calibration: str) -> tuple[float, float]:
    """(lift amplitude N/m, shedding angular frequency) of the point's wake model."""
    named = calibration not in ("", "None")
    p = (WakeOscillatorParameters(**calibration_coefficients(calibration)) if named
         else WakeOscillatorParameters())  # fmt: skip
    return p.cl0 * FORCE_SCALE, 2.0 * math.pi * p.strouhal


def predicted(row: dict, kind: str) -> float:
    """The predicted suppression (%) of `kind` at one map point."""
    mass = float(row["mass_ratio"]) * DISPLACED_MASS
    omega_n = float(row["omega_n"])
    plant = NominalPlant(mass=mass, stiffness=mass * omega_n**2)
    c = make_controller(kind, plant, start=0.0, variant="robust")
    mu2 = activation_energy(c.network) if kind != "smc" else 0.0
    actuator = float(row["actuator_fraction"])
    actuator = ACTUATOR_FRACTION if math.isnan(actuator) else actuator
    loop = closed_loop(kind, c.gains, plant.mass, plant.stiffness, plant.damping, plant.b,
                       plant.stiffness, STIFFNESS_FRACTION, actuator, c.gains["Gamma"] * mu2,
                       input_filter(c))
    lift, omega_s = wake_lift(row["calibration"])
    r = residual(loop, AMPLITUDE, float(row["omega"]), lift, omega_s)
    return r.suppression(float(row["y_free"]))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", type=Path, default=harness.RESULTS / "control_map" / "map.csv")
    ap.add_argument("--out", type=Path, default=harness.RESULTS / "control_map" / "REJECTION.md")
    a = ap.parse_args(argv)
    rows = list(csv.DictReader(a.map.open()))
    target = load_reference()["physics_checks"]["min_suppression"]
    pairs = {k: np.array([(predicted(r, k), float(r[f"{k}_suppression"])) for r in rows])
             for k in CONTROLLERS}  # fmt: skip
    lines = ["# The control map against the predicted disturbance rejection", "",
             f"`python validation/rejection_check.py`: the {len(rows)} points of "
             f"`{a.map.name}` (validation/control_map.py) beside vivsim.control.rejection's "
             "linear prediction from the gains, the network (|mu|^2 at rest) and the plant. "
             "Suppression in %; 'same side' counts the points that the prediction and the "
             f"run put on the same side of {target:g} %.", "",
             "| controller | median abs. error (points) | largest abs. error | same side of "
             f"{target:g} % | predicted unreachable, measured reachable |",
             "| --- | --- | --- | --- | --- |"]  # fmt: skip
    for k, pm in pairs.items():
        err = np.abs(pm[:, 0] - pm[:, 1])
        same = int(np.sum((pm[:, 0] >= target) == (pm[:, 1] >= target)))
        missed = int(np.sum((pm[:, 0] < target) & (pm[:, 1] >= target)))
        lines.append(f"| {LABELS[k]} | {np.median(err):.2f} | {err.max():.2f} | "
                     f"{same} of {len(rows)} | {missed} |")  # fmt: skip
    off = sum(int(np.sum(np.minimum(pm[:, 0], pm[:, 1]) < FIGURE_FLOOR)) for pm in pairs.values())
    lines += ["", f"The figure's axes start at {FIGURE_FLOOR:g} %: {off} (point, controller) "
              "pairs lie below them (a prediction below is drawn on the floor).", "",
              f"![measured against predicted]({a.out.with_name('rejection.png').name})", ""]
    figure(pairs, target, a.out.with_name("rejection.png"))
    harness.write_atomic(a.out, "\n".join(lines))
    print("\n".join(lines))


def figure(pairs: dict, target: float, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.2, 4.0), constrained_layout=True)
    lo = FIGURE_FLOOR
    for (k, pm), marker in zip(pairs.items(), "osD"):
        ax.scatter(np.maximum(pm[:, 0], lo), pm[:, 1], s=14, marker=marker,
                   label=LABELS[k], alpha=0.75)  # fmt: skip
    ax.plot([lo, 100], [lo, 100], "k-", lw=0.8)
    ax.axhline(target, color="0.5", ls="--", lw=0.8)
    ax.axvline(target, color="0.5", ls="--", lw=0.8)
    ax.set(xlim=(lo, 100.5), ylim=(lo, 100.5), xlabel="predicted suppression (%)",
           ylabel="measured suppression (%)")  # fmt: skip
    ax.legend(frameon=False, fontsize=8)
    for ext in (".png", ".pdf"):
        fig.savefig(path.with_suffix(ext), dpi=300)
    plt.close(fig)


if __name__ == "__main__":
    main()
