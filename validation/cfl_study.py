"""The default CFL target, chosen by measurement (issue 13): developed flow at CFL 0.3-1.0.

    python validation/cfl_study.py [--cfl 0.3,0.4,0.5,0.7,1.0] [--settle T] [--window T]
        [--out results/validation/CFL_STUDY.md] [--quick]

Two cases on the default grid: the fixed cylinder at Re 150 (St, mean C_D, C_L amplitude)
and the paper's 2-DOF cylinder (Re 150, m* = 2, Ur = 5: y_max/D as well). Each is run
once at CFL 0.5 to a developed, saturated state (`--settle` s), then continued from that
one state at every CFL for `--window` s (Simulation.take_state: the variable-step AB2
takes the change), so start-up is removed and every CFL sees the same flow. Metrics are
vivsim.post.metrics' over the last 80 % of the window; the table gives each value's change
from the CFL 0.3 value. The largest CFL with every change below THRESHOLD percent is the
measured choice; a run that diverges is 'unstable'.

--quick: the tiny grid, CFL 0.5 and 1.0, settle 2 s, window 1 s (CFL_STUDY.md into --out
or a temporary directory).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "benchmarks"))

import harness  # noqa: E402

#: the issue's criterion: every metric within this many percent of its CFL 0.3 value
THRESHOLD = 0.3
CASES = {
    "fixed Re 150": "{dof: []}",
    "2-DOF Ur 5, m* = 2": "{dof: [x, y], mass_ratio: 2.0, reduced_velocity: 5.0}",
}
KEYS = {"strouhal": "St / f_L D/U", "cd_mean": "mean C_D", "cl_amplitude": "C_L amplitude",
        "y_max": "y_max/D"}  # fmt: skip


#: the fluid's grid: the default, or harness.QUICK_GRID with --quick
GRID: dict = {}
#: time.sample_every (--quick: 0.1, above the tiny grid's dt)
SAMPLE_EVERY = [0.02]


def _scenario(structure: str, cfl: float, end: float, settle: float):
    """The case at the dt of CFL `cfl`, rounded down to a divisor of `settle` (relative
    change < 1e-4) so that a continuation from t = settle lands on a whole step."""
    from vivsim.scenario import load_text

    grid = f", grid: {json.dumps(GRID)}" if GRID else ""

    def text(dt):
        return (f"name: cfl-study\nflow: {{reynolds: 150}}\n"
                f"fluid: {{model: navier-stokes, cfl: {cfl}, dt: {dt}{grid}}}\n"
                f"structure: {structure}\ntime: {{end: {end}, sample_every: {SAMPLE_EVERY[0]}}}\n"
                f"output: {{fields_every: 0, checkpoint_every: 0}}\n")  # fmt: skip

    target = load_text(text("auto"))
    from vivsim.simulation.cost import target_dt

    dt = settle / math.ceil(settle / target_dt(target.scenario))
    return load_text(text(repr(dt)))


def _metrics(sim, t0: float) -> dict:
    from vivsim.post.metrics import dominant_frequency, extrema_amplitude, window

    ts = sim.timeseries()
    w = window(ts["t"], t0, ts["t"][-1])
    return {"strouhal": dominant_frequency(ts["t"][w], ts["cl"][w]),
            "cd_mean": float(np.mean(ts["cd"][w])),
            "cl_amplitude": extrema_amplitude(ts["cl"][w]),
            "y_max": float(np.max(np.abs(ts["y"][w])))}  # fmt: skip


def study(structure: str, cfls: list[float], settle: float, window: float) -> dict:
    from vivsim.common.errors import DivergenceError
    from vivsim.simulation.loop import Simulation

    base = Simulation(_scenario(structure, 0.5, settle, settle))
    base.run()
    out = {}
    for cfl in cfls:
        sim = Simulation(_scenario(structure, cfl, settle + window, settle))
        sim.take_state(base)
        sim.sampler.rows = list(base.sampler.rows)[: sim.samples_through(sim.t)]
        start = time.perf_counter()
        try:
            sim.run()
        except DivergenceError as exc:
            out[cfl] = {"unstable": str(exc)[:80]}
            continue
        m = _metrics(sim, settle + 0.2 * window)
        m["dt"] = sim.dt
        m["wall_s_per_sim_s"] = (time.perf_counter() - start) / window
        out[cfl] = m
        print(f"  CFL {cfl}: {m}", flush=True)
    return out


def table(name: str, res: dict) -> str:
    ref = res[min(res)]
    head = ("| CFL | dt (s) | wall s / sim s | " + " | ".join(KEYS.values())
            + " | max change (%) |")  # fmt: skip
    lines = [f"### {name}", "", head, "|" + " --- |" * (len(KEYS) + 4)]
    for cfl, m in sorted(res.items()):
        if "unstable" in m:
            lines.append(f"| {cfl:g} | | | " + " | ".join("unstable" for _ in KEYS) + " | |")
            continue
        changes = [100 * abs(m[k] - ref[k]) / abs(ref[k]) for k in KEYS
                   if ref[k] and math.isfinite(ref[k]) and abs(ref[k]) > 1e-9]  # fmt: skip
        worst = max(changes) if changes else 0.0
        cells = " | ".join(f"{m[k]:.5g}" for k in KEYS)
        lines.append(f"| {cfl:g} | {m['dt']:.4g} | {m['wall_s_per_sim_s']:.3g} | {cells} | "
                     f"{worst:.3f} |")  # fmt: skip
    return "\n".join(lines)


def largest_within(res: dict) -> float:
    """The largest CFL whose every metric is within THRESHOLD % of the smallest CFL's, with
    every smaller CFL within it too (a non-monotone pass is not a choice)."""
    ref = res[min(res)]
    chosen = min(res)
    for cfl in sorted(res):
        m = res[cfl]
        if "unstable" in m:
            break
        worst = max((100 * abs(m[k] - ref[k]) / abs(ref[k]) for k in KEYS
                     if math.isfinite(ref[k]) and abs(ref[k]) > 1e-9), default=0.0)  # fmt: skip
        if worst >= THRESHOLD:
            break
        chosen = cfl
    return chosen


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cfl", default=None, help="default 0.3,0.4,0.5,0.7,1.0 (--quick 0.5,1.0)")
    ap.add_argument("--settle", type=float, default=None, help="default 120 (--quick 2)")
    ap.add_argument("--window", type=float, default=None, help="default 50 (--quick 1)")
    ap.add_argument("--out", type=Path, default=None,
                    help="default results/validation/CFL_STUDY.md")
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    args = ap.parse_args(argv)
    q = args.quick
    if q:
        GRID.update(harness.QUICK_GRID)
        SAMPLE_EVERY[0] = 0.1
    args.cfl = args.cfl or ("0.5,1.0" if q else "0.3,0.4,0.5,0.7,1.0")
    args.settle = args.settle if args.settle is not None else (2.0 if q else 120.0)
    args.window = args.window if args.window is not None else (1.0 if q else 50.0)
    out = harness.output_file(args.out, harness.RESULTS / "validation" / "CFL_STUDY.md", q)
    cfls = sorted(float(c) for c in args.cfl.split(","))
    parts, choices = [], {}
    for name, structure in CASES.items():
        print(f"{name}:", flush=True)
        res = study(structure, cfls, args.settle, args.window)
        md = table(name, res)
        choices[name] = largest_within(res)
        parts.append(md)
    choice = min(choices.values())
    text = "\n\n".join([
        "# CFL target chosen by measurement (`python validation/cfl_study.py"
        + (" --quick`, the tiny grid)" if q else "`)"),
        f"Developed flow: each case run at CFL 0.5 to t = {args.settle:g} s, then continued "
        f"from that state for {args.window:g} s at each CFL; metrics over the last 80 % of "
        f"the window, changes against CFL {cfls[0]:g}. Criterion: every change < "
        f"{THRESHOLD} %.",
        *parts,
        "Largest CFL meeting the criterion (all smaller ones meeting it too): "
        + ", ".join(f"{n}: {c:g}" for n, c in choices.items())
        + f". Over both cases: **{choice:g}**.",
    ])
    harness.write_atomic(out, text + "\n")
    print(text)
    print(f"\nwrote {out}")


if __name__ == "__main__":
    main()
