"""Every controller on the same cases, on the Navier-Stokes model: one table (issue 16).

    python validation/compare_controllers.py [--policy results/ppo/policy.npz] [--draws 0]
        [--model navier-stokes] [--jobs 2] [--out results/validation/COMPARISON.md] [--quick]

Cases: the paper's uncertain case (Re 150, m = 1.571 kg, Ur 5, 2-DOF, Delta on at 105 s,
controller at 100 s) and the listed draws of results/robustness/draws.csv (Re, Ur,
Delta1-Delta3 and switch-on times drawn by validation/robustness.py). Each case runs its
free vibration once to the controller's switch-on and forks every controller from that
state (vivsim.simulation.loop.Simulation.fork), for CONTROLLED_TIME s of control: none, pid,
lqr, smc, nn-simple, nn-composite (each with its documented defaults, no saturation) and
the learned policy where --policy names one (saturated at its own action scale).
Measures over t >= t_on + 20 s: suppression of y_max against the free vibration before
either switch-on, y r.m.s.; over the control phase: u r.m.s., peak |u|, the control
energy integral u^2 dt and the work done on the body integral u y' dt. Writes
COMPARISON.md and COMPARISON.csv beside it. --jobs 1 runs in this process.

--quick: the paper's case alone (and the --draws given) on the tiny grid, every time
scaled down as robustness.py --quick does (controller at 2 s, 2 s of control, window from
t_on + 1 s), in this process; the files into --out's folder or a temporary directory.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(HERE))

import harness  # noqa: E402
import robustness  # noqa: E402

DRAWS = harness.RESULTS / "robustness" / "draws.csv"
KINDS = ("none", "pid", "lqr", "smc", "nn-simple", "nn-composite")
CONTROLLED_TIME = 50.0
PAPER = {"reynolds": 150.0, "ur": 5.0, "stiffness_fraction": -0.2, "actuator_fraction": -0.2,
         "amplitude": 0.5, "omega": math.pi / 2, "t_on": 100.0, "t_uncertainty": 105.0}  # fmt: skip


def run_case(label: str, d: dict, model: str, policy: str | None, quick: bool = False
             ) -> list[dict]:  # fmt: skip
    from vivsim.post.metrics import free_vibration_metrics
    from vivsim.scenario import with_overrides
    from vivsim.simulation.loop import Simulation

    if quick:  # in this process, or in a spawned worker
        robustness.quick_mode()
        d = robustness.quick_draw(d)
    else:
        robustness.CONTROLLED_TIME = CONTROLLED_TIME
    robustness._set_threads(1)
    unc = {"start": d["t_uncertainty"], "stiffness_fraction": d["stiffness_fraction"],
           "actuator_fraction": d["actuator_fraction"],
           "disturbance": {"amplitude": d["amplitude"], "angular_frequency": d["omega"]}}
    base = with_overrides(robustness._base(model, d), uncertainty=unc)
    free = Simulation(base)
    free.run(end=d["t_on"])
    ref = free_vibration_metrics(free.timeseries(), free.derived.natural_frequency,
                                 min(d["t_on"], d["t_uncertainty"]))  # fmt: skip
    kinds = [*KINDS, *(["policy"] if policy else [])]
    rows = []
    for kind in kinds:
        controller = {"kind": kind, "start": d["t_on"]}
        if kind == "policy":
            controller["policy"] = {"file": policy}
        loaded = with_overrides(base, name=f"compare-{kind}", controller=controller)
        t0 = time.perf_counter()
        sim = free.fork(loaded)
        sim.run()
        ts = sim.timeseries()
        t, y, vy = ts["t"], ts["y"], ts["vy"]
        u = ts["u"] if "u" in ts else np.zeros_like(t)
        late, on = t >= d["t_on"] + robustness.SETTLE - 1e-9, t >= d["t_on"] - 1e-9
        y_max = float(np.max(np.abs(y[late])))
        rows.append({
            "case": label, "controller": kind, "y_free": ref["y_max"], "y_max": y_max,
            "suppression_percent": 100 * (1 - y_max / ref["y_max"]),
            "y_rms": float(np.sqrt(np.mean(y[late] ** 2))),
            "u_rms": float(np.sqrt(np.mean(u[on] ** 2))), "u_peak": float(np.max(np.abs(u[on]))),
            "energy_u2": float(np.trapezoid(u[on] ** 2, t[on])),
            "work_u_vy": float(np.trapezoid(u[on] * vy[on], t[on])),
            "wall_s": time.perf_counter() - t0,
        })  # fmt: skip
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--policy", default=None, help="a policy .npz (controller.kind: policy)")
    ap.add_argument("--draws", default=None,
                    help="robustness draws, comma-separated ('' none; default 0, --quick '')")
    ap.add_argument("--model", default="navier-stokes")
    ap.add_argument("--jobs", type=int, default=None, help="default 2 (--quick 1)")
    ap.add_argument("--out", type=Path, default=None,
                    help="default results/validation/COMPARISON.md (and .csv)")
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    a = ap.parse_args(argv)
    q = a.quick
    a.draws = a.draws if a.draws is not None else ("" if q else "0")
    a.jobs = a.jobs if a.jobs is not None else (1 if q else 2)
    out = harness.output_file(a.out, harness.RESULTS / "validation" / "COMPARISON.md", q)
    with open(DRAWS, newline="") as f:
        draws = list(csv.DictReader(f))
    cases = [("paper uncertain", PAPER)]
    for i in [int(x) for x in a.draws.split(",") if x.strip()]:
        keys = ("reynolds", "ur", "stiffness_fraction", "actuator_fraction", "amplitude",
                "omega", "t_on", "t_uncertainty")  # fmt: skip
        cases.append((f"draw {i}", {k: float(draws[i][k]) for k in keys}))
    start = time.perf_counter()
    if a.jobs <= 1:
        rows = [r for label, d in cases for r in run_case(label, d, a.model, a.policy, q)]
    else:
        with ProcessPoolExecutor(a.jobs, mp_context=get_context("spawn")) as pool:
            futures = [pool.submit(run_case, label, d, a.model, a.policy, q)
                       for label, d in cases]  # fmt: skip
            rows = [r for f in futures for r in f.result()]
    wall = time.perf_counter() - start
    control = robustness.CONTROLLED_TIME if q else CONTROLLED_TIME
    settle = robustness.SETTLE if q else 20.0
    cols = ["case", "controller", "y_free", "y_max", "suppression_percent", "y_rms", "u_rms",
            "u_peak", "energy_u2", "work_u_vy"]  # fmt: skip
    args_text = " ".join(sys.argv[1:] if argv is None else argv)
    lines = [f"# Controller comparison ({a.model})", "",
             f"`python validation/compare_controllers.py {args_text}` — "
             f"{len(cases)} case(s), {control:g} s of control each, wall "
             f"{wall / 60:.1f} min on {a.jobs} worker(s). Window: t >= t_on + {settle:g} s.",
             "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]  # fmt: skip
    for r in rows:
        lines.append("| " + " | ".join(r[c] if isinstance(r[c], str) else f"{r[c]:.4g}"
                                       for c in cols) + " |")  # fmt: skip
    for label, _ in cases:
        best = max((r for r in rows if r["case"] == label and r["controller"] != "none"),
                   key=lambda r: r["suppression_percent"])  # fmt: skip
        lines.append(f"\n- {label}: the largest suppression is {best['controller']}'s, "
                     f"{best['suppression_percent']:.2f} %, with peak |u| "
                     f"{best['u_peak']:.3g} N/m.")
    with open(out.with_suffix(".csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows({c: r[c] for c in cols} for r in rows)
    harness.write_atomic(out, "\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"\nwrote {out} and {out.with_suffix('.csv')}")


if __name__ == "__main__":
    main()
