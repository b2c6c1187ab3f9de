"""Where each controller works: suppression of SMC, simple and composite learning (robust
variant, default gains) over the disturbance and the actuator, and over the plant.

    python validation/control_map.py [--jobs 2] [--model wake-oscillator]
        [--spot-checks navier-stokes] [--out results/control_map/CONTROL_MAP.md] [--quick]

Two maps, each point one free run to the switch-on (t_on = 100 s, the paper's) and the
three controllers forked from its state (`Simulation.fork`) to 200 s:

- **disturbance x actuator**: the paper's cylinder (m* 2, Ur 5, Re 150, 2-DOF), the paper's
  uncertainty from 105 s (Delta1 = -0.2 K y, the disturbance's amplitude 0.5 m/s^2) with
  the disturbance's angular frequency over OMEGAS (0.25-8 rad/s, also given in units of
  omega_n = 2 pi f_n) and the actuator fraction Delta2 over ACTUATOR (-0.7 ... +0.5);
- **plant**: m* over MASS_RATIOS (1, 2, 5, 10) and Ur over URS (3-9), the paper's
  uncertainty as it is (Delta1 -0.2, Delta2 default, the disturbance 0.5 m/s^2 at pi/2
  rad/s).

Metrics as validation/robustness.py's: the free y_max over the saturated window before
t_on (vivsim.post.metrics), the controlled y_max and RMS of y over [t_on + 20 s, 200 s],
the suppression 100 (1 - y_max,controlled / y_max,free). The wake model takes its packaged
calibration where `auto` finds one (m* 2-2.56 at Re 150: vivsim/data/calibrations) and the
generic coefficients elsewhere, named per point in the CSV: the other masses' free
amplitudes are then the generic model's (the controllers' task scales with them), which
the Navier-Stokes spot checks test.

Spot checks (--spot-checks MODEL, default navier-stokes on its default grid; 'none' to
skip): SPOT_CHECKS, points fixed before the map was seen, spread over both maps, each run
the same way on that model, beside the map's value at the point.

Writes CONTROL_MAP.md and, beside it, map.csv, spot_checks.csv and control_map.png/.pdf
(default results/control_map/). --quick: two points of each map and one spot check on the
tiny grid, every time scaled down, into --out's folder or a temporary directory.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "validation"))

import harness  # noqa: E402
import robustness  # noqa: E402

from vivsim.report.sections_map import CONTROLLERS, LABELS  # noqa: E402 - one place

T_ON, T_UNCERTAINTY, END, SETTLE = 100.0, 105.0, 200.0, 20.0
REYNOLDS, MASS_RATIO, UR = 150.0, 2.0, 5.0
OMEGAS = tuple(float(w) for w in 0.25 * 2.0 ** np.arange(0.0, 5.01, 0.5))  # 0.25 ... 8
ACTUATOR = (-0.7, -0.5, -0.3, -0.1, 0.1, 0.3, 0.5)
MASS_RATIOS = (1.0, 2.0, 5.0, 10.0)
URS = (3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0)
#: (map, omega or m*, actuator fraction or Ur): fixed before the map was computed
SPOT_CHECKS = (("disturbance", 1.0, -0.5), ("disturbance", 4.0, 0.3),
               ("disturbance", 8.0, -0.7), ("plant", 1.0, 8.0))  # fmt: skip


def quick_mode() -> None:
    global T_ON, T_UNCERTAINTY, END, SETTLE, OMEGAS, ACTUATOR, MASS_RATIOS, URS, SPOT_CHECKS
    T_ON, T_UNCERTAINTY, END, SETTLE = 2.0, 2.1, 4.0, 1.0
    OMEGAS, ACTUATOR, MASS_RATIOS, URS = (1.0, 4.0), (-0.3,), (2.0,), (4.0, 5.0)
    SPOT_CHECKS = (("disturbance", 1.0, -0.3),)
    robustness.GRID = dict(harness.QUICK_GRID)


def _scenario(model: str, mass_ratio: float, ur: float, uncertainty: dict):
    from vivsim.scenario import load, with_overrides

    keys = {"name": "control-map", "flow.reynolds": REYNOLDS, "time.end": END,
            "structure": {"dof": ["x", "y"], "mass_ratio": mass_ratio, "reduced_velocity": ur},
            "uncertainty": {"start": T_UNCERTAINTY, **uncertainty},
            "output.fields_every": 0.0, "output.checkpoint_every": 0.0,
            **robustness._fluid_keys(model)}  # fmt: skip
    loaded = with_overrides(load(ROOT / "scenarios/paper-free.yaml"), **keys)
    if model == "wake-oscillator":  # the packaged fit where it applies, else the generic
        from vivsim.scenario.physics import physics_warnings

        if any(w.startswith("fluid.wake.calibration") for w in physics_warnings(loaded.scenario)):
            loaded = with_overrides(loaded, **{"fluid.wake.calibration": None})
    return loaded


def run_point(model: str, points: list[tuple], scaling: str = "absolute") -> list[dict]:
    """One free run and each controller forked from it, for each (map, a, b, uncertainty,
    m*, Ur) of `points` that share the free run (the uncertainty starts after t_on)."""
    from vivsim.post.metrics import free_vibration_metrics
    from vivsim.scenario import with_overrides
    from vivsim.simulation.loop import Simulation

    _, _, _, unc, mass_ratio, ur = points[0]
    base = _scenario(model, mass_ratio, ur, unc)
    free = Simulation(base)
    free.run(end=T_ON)
    ref = free_vibration_metrics(free.timeseries(), free.derived.natural_frequency, T_ON)
    calibration = getattr(getattr(base.scenario.fluid, "wake", None), "calibration", None)
    rows = []
    for name, a, b, unc, mass_ratio, ur in points:
        loaded = _scenario(model, mass_ratio, ur, unc)
        row = {"map": name, "a": a, "b": b, "model": model, "mass_ratio": mass_ratio, "ur": ur,
               "omega_n": 2 * math.pi * free.derived.natural_frequency,
               "omega": unc["disturbance"]["angular_frequency"],
               "actuator_fraction": unc.get("actuator_fraction", math.nan),
               "calibration": str(calibration) if model == "wake-oscillator" else "",
               "y_free": ref["y_max"]}  # fmt: skip
        for kind in CONTROLLERS:
            section = {"kind": kind, "start": T_ON}
            if scaling != "absolute":
                section["gains"] = {"scaling": scaling}
            c = with_overrides(loaded, name=f"control-map-{kind}", controller=section)
            m = robustness._controlled(free, c, T_ON, ref["y_max"])
            row.update({f"{kind}_{k}": v for k, v in m.items()})
        rows.append(row)
    return rows


def _disturbance(omega: float, actuator: float | None = None) -> dict:
    unc = {
        "stiffness_fraction": -0.2,
        "disturbance": {"amplitude": 0.5, "angular_frequency": omega},
    }
    if actuator is not None:
        unc["actuator_fraction"] = actuator
    return unc


def tasks() -> list[list[tuple]]:
    """The maps' points, grouped by the free run they share."""
    out = []
    for act in ACTUATOR:  # one free run serves every omega of an actuator fraction
        out.append([("disturbance", w, act, _disturbance(w, act), MASS_RATIO, UR)
                    for w in OMEGAS])  # fmt: skip
    for m in MASS_RATIOS:
        for ur in URS:
            out.append([("plant", m, ur, _disturbance(math.pi / 2), m, ur)])
    return out


def spot_tasks() -> list[list[tuple]]:
    out = []
    for name, a, b in SPOT_CHECKS:
        if name == "disturbance":
            out.append([(name, a, b, _disturbance(a, b), MASS_RATIO, UR)])
        else:
            out.append([(name, a, b, _disturbance(math.pi / 2), a, b)])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    ap.add_argument(
        "--model", default="wake-oscillator", choices=["wake-oscillator", "navier-stokes"]
    )
    ap.add_argument(
        "--spot-checks",
        default="navier-stokes",
        choices=["navier-stokes", "wake-oscillator", "none"],
    )
    ap.add_argument(
        "--out",
        type=Path,
        default=None,
        help="CONTROL_MAP.md (default results/control_map/CONTROL_MAP.md)",
    )
    ap.add_argument("--gain-scaling", default="absolute", choices=["absolute", "plant"],
                    help="controller.gains.scaling of every controlled run (default absolute)")
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    args = ap.parse_args(argv)
    q = args.quick
    jobs = args.jobs if args.jobs is not None else (1 if q else os.cpu_count() or 1)
    out = harness.output_file(args.out, harness.RESULTS / "control_map" / "CONTROL_MAP.md", q)
    if q:
        quick_mode()
    from vivsim.batch.sweep import threads_per_worker
    from vivsim.common.cores import available_cores

    work = [("map", args.model, t) for t in tasks()]
    if args.spot_checks != "none":
        work += [("spot", args.spot_checks, t) for t in spot_tasks()]
    work.sort(key=lambda w: w[1] != "navier-stokes")  # the long tasks first
    start = time.perf_counter()
    found: dict[str, list] = {"map": [], "spot": []}
    with robustness.pool(jobs, threads_per_worker(jobs, available_cores()), q) as workers:
        futures = {workers.submit(run_point, model, t, args.gain_scaling): (kind, model, t)
                   for kind, model, t in work}  # fmt: skip
        for n, fut in enumerate(robustness.finished(futures), start=1):
            kind, model, t = futures[fut]
            found[kind].extend(fut.result())
            wall = time.perf_counter() - start
            print(
                f"[{n}/{len(futures)}] {kind} {model} {t[0][0]} {t[0][1]:g} {t[0][2]:g} "
                f"done; {wall:.0f} s, ETA {wall / n * (len(futures) - n):.0f} s",
                flush=True,
            )
    wall = time.perf_counter() - start
    key = lambda r: (r["map"], r["a"], r["b"])  # noqa: E731
    write_outputs(out, sorted(found["map"], key=key), sorted(found["spot"], key=key), args,
                  jobs, wall)  # fmt: skip
    return 0


def _fmt(v):
    return f"{v:.6g}" if isinstance(v, float) else v


def _write_csv(path: Path, rows: list[dict]) -> None:
    if not rows:
        return
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows({k: _fmt(v) for k, v in r.items()} for r in rows)


GAINS = {"absolute": "default gains (the paper's)",
         "plant": "the paper's gains scaled to each plant (controller.gains.scaling: plant)"}


def _line(r: dict, *first: str) -> str:
    """A table row: the point's own cells, the free y_max and each controller's suppression."""
    cells = [*first, f"{r['y_free']:.3f}", *(f"{r[f'{k}_suppression']:.2f}" for k in CONTROLLERS)]
    return "| " + " | ".join(cells) + " |"


def write_outputs(out: Path, rows, spots, args, jobs: int, wall: float) -> None:
    from vivsim.report.sections_map import attach_map, map_figure, summary_sentences, where

    out.parent.mkdir(parents=True, exist_ok=True)
    _write_csv(out.with_name("map.csv"), rows)
    _write_csv(out.with_name("spot_checks.csv"), spots)
    spots = attach_map(rows, spots)  # the map's value at each spot check
    map_figure(rows, spots, out.with_name("control_map.png"))
    cmd = (
        f"python validation/control_map.py --jobs {jobs} --model {args.model} "
        f"--spot-checks {args.spot_checks} --gain-scaling {args.gain_scaling}"
        f"{' --quick' if args.quick else ''}"
    )
    lines = [
        f"# Where each controller works: suppression maps on the {args.model} model\n",
        f"`{cmd}`: {len(rows)} map points and {len(spots)} spot checks, {wall:.0f} s wall on "
        f"{jobs} worker processes ({time.strftime('%Y-%m-%d')}, {harness.cpu_model()}). "
        f"Robust variant, {GAINS[args.gain_scaling]}, network seed 1. Definitions in the "
        "script's docstring; suppression in %.\n",
        "## Summary\n",
        *(f"- {line}" for line in summary_sentences(rows, spots)),
        "",
        "![suppression maps](control_map.png)\n",
        "## Disturbance and actuator (m* 2, Ur 5, Re 150)\n",
        "| omega (rad/s) | omega/omega_n | actuator | free y_max (D) | SMC | simple | composite |",
        "| --- | --- | --- | --- | --- | --- | --- |",
        *(_line(r, f"{r['omega']:.3g}", f"{r['omega'] / r['omega_n']:.2f}",
                f"{r['actuator_fraction']:+.1f}") for r in rows if r["map"] == "disturbance"),
        "\n## Plant (the paper's uncertainty, Re 150)\n",
        "| m* | Ur | wake calibration | free y_max (D) | SMC | simple | composite |",
        "| --- | --- | --- | --- | --- | --- | --- |",
        *(_line(r, f"{r['mass_ratio']:g}", f"{r['ur']:g}", r["calibration"] or "-")
          for r in rows if r["map"] == "plant"),
    ]
    if spots:
        lines += [
            f"\n## Spot checks on {spots[0]['model']}\n",
            "| point | free y_max (D) | "
            + " | ".join(f"{LABELS[k]} (map)" for k in CONTROLLERS)
            + " |",
            "| --- | --- | --- | --- | --- |",
        ]
        for s in spots:
            cells = " | ".join(
                f"{s[f'{k}_suppression']:.2f} ({s[f'map_{k}']:.2f})"
                if s[f"map_{k}"] is not None
                else f"{s[f'{k}_suppression']:.2f} (-)"
                for k in CONTROLLERS
            )
            lines.append(f"| {where(s)} | {s['y_free']:.3f} | {cells} |")
    text = "\n".join(lines) + "\n"
    harness.write_atomic(out, text)
    print(text)
    print(f"wrote {out}, map.csv, spot_checks.csv and control_map.png beside it")


if __name__ == "__main__":
    os.chdir(ROOT)
    sys.exit(main())
