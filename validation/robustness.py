"""Randomised robustness benchmark of the controllers (issue 10), on the process pool.

    python validation/robustness.py [--draws 24] [--jobs 2] [--model navier-stokes]
                                    [--out results/robustness/ROBUSTNESS.md] [--quick]

Each draw, from a fixed-seed distribution (`draw`): Re in [100, 200], Ur in [4, 7] (the
paper's cylinder, m = 1.571 kg, 2-DOF), stiffness fraction in [-0.4, 0.4], actuator fraction
in [-0.5, 0.3], disturbance amplitude in [0, 1.2] m/s^2 and angular frequency in [0.5, 3]
rad/s, controller on at t_on in [70, 90] s and the uncertainty at t_on - 5 ... t_on + 15 s.
One free run from rest to t_on per draw; SMC, simple and composite learning (robust variant,
the paper's gains) are forked from its state (`Simulation.fork`) and run for 50 s more.
Metrics: the free y_max over its saturated window before the controller or the
uncertainty acts, whichever is first (vivsim.post.metrics; the free run carries the uncertainty
when it starts before t_on, as each controlled run's history does); the
controlled y_max and RMS of y over [t_on + SETTLE s, end] (the steady controlled window); the
suppression 100 (1 - y_max,controlled / y_max,free); the peak |u| over the controlled run.

Fixed cases from the paper's free run at t = 100 s: nominal, sensor noise of 1 and 5 % of
the free y_max, saturation at 2x and 1x the free run's peak lift, for SMC and composite.

Writes ROBUSTNESS.md and, beside it, draws.csv and robustness.png (wide:
robustness-wide-<model>.png) (default
results/robustness/; the report's section 9 summarises results/robustness/draws.csv).
Prints a line per finished task. --jobs 1 runs in this process.

--distribution wide (the control-across-the-plant issue): m* in [1, 10] (mass m* pi D^2 / 4,
so the cylinder's mass changes too), Ur in [3, 9], actuator fraction in [-0.7, 0.5], the
disturbance's angular frequency in [0.5, 8] rad/s, the rest as above, from the same seed;
each draw also gets vivsim.control.rejection's predicted suppression per controller
(`<kind>_predicted`, from the draw's measured free y_max and the fixed cylinder's lift of
its model). Its outputs go beside --out (default results/robustness/wide/ROBUSTNESS.md), and
its summary adds the draws where the prediction allows 98 % for composite learning. Its
runs go on to t_on + STEADY_CONTROL (90 s), and `<kind>_steady_suppression` is over their
last STEADY_WINDOW (20 s): the prediction is of the steady state, and a heavy cylinder's
learning transient after the uncertainty switches on can outlast the main window (whose
metrics stay those of the default distribution).

--quick: one draw and two fixed cases on the tiny grid, every time scaled down (the
controller on at 2 s, 2 s of control, the window from t_on + 1 s), in this process; the
three files into --out's folder or a temporary directory.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import harness  # noqa: E402

CONTROLLERS = ("smc", "nn-simple", "nn-composite")
CONTROLLED_TIME = 50.0
#: the controlled window starts this long after the switch-on
SETTLE = 20.0
#: the wide distribution's runs go on to t_on + STEADY_CONTROL, and its steady metrics
#: are over their last STEADY_WINDOW s: the prediction is of the steady state, and a
#: heavy cylinder's learning transient after the uncertainty's switch-on outlasts
#: the main window [t_on + SETTLE, t_on + CONTROLLED_TIME]
STEADY_CONTROL, STEADY_WINDOW = 90.0, 20.0
#: the fixed cases' free run ends (and their controller starts) here
FIXED_START = 100.0
SEED = 2026
#: the fluid grid (None: the scenario's; --quick: harness.QUICK_GRID)
GRID = None


def quick_mode() -> None:
    """Every time scaled down and the tiny grid, for --quick (compare_controllers too)."""
    global CONTROLLED_TIME, SETTLE, FIXED_START, GRID, STEADY_CONTROL, STEADY_WINDOW
    CONTROLLED_TIME, SETTLE, FIXED_START, GRID = 2.0, 1.0, 2.0, dict(harness.QUICK_GRID)
    STEADY_CONTROL, STEADY_WINDOW = 3.0, 1.0


def quick_draw(d: dict) -> dict:
    """A draw's times moved for --quick: the controller at 2 s, the uncertainty a tenth of
    its offset from it."""
    return {**d, "t_on": 2.0, "t_uncertainty": 2.0 + 0.1 * (d["t_uncertainty"] - d["t_on"])}


#: each distribution's ranges (docstring); the order of the draws is part of its definition
DISTRIBUTIONS = {
    "default": {"reynolds": (100, 200), "ur": (4, 7), "stiffness_fraction": (-0.4, 0.4),
                "actuator_fraction": (-0.5, 0.3), "amplitude": (0, 1.2),
                "omega": (0.5, 3.0), "t_on": (70, 90)},
    "wide": {"mass_ratio": (1, 10), "reynolds": (100, 200), "ur": (3, 9),
             "stiffness_fraction": (-0.4, 0.4), "actuator_fraction": (-0.7, 0.5),
             "amplitude": (0, 1.2), "omega": (0.5, 8.0), "t_on": (70, 90)},
}  # fmt: skip
PAPER_MASS = 1.571  # kg: the default distribution's cylinder (m* 2)


def draw(rng: np.random.Generator, distribution: str = "default") -> dict:
    """One set of conditions, drawn in the distribution's key order."""
    d = {k: rng.uniform(lo, hi) for k, (lo, hi) in DISTRIBUTIONS[distribution].items()}
    d["t_uncertainty"] = d["t_on"] + rng.uniform(-5, 15)
    return d


#: fluid.threads of this worker's runs (set by the pool's initializer: cores // jobs)
_THREADS = None


def _set_threads(threads: int, quick: bool = False) -> None:
    """A worker's set-up (the pool's initializer): its runs' threads, and --quick's times."""
    global _THREADS
    _THREADS = threads
    if quick:
        quick_mode()


def _fluid_keys(model: str) -> dict:
    keys = {"fluid.model": model, "fluid.threads": _THREADS}
    if GRID and model == "navier-stokes":
        keys["fluid.grid"] = GRID
    return keys


def _base(model: str, d: dict):
    from vivsim.scenario import load, with_overrides

    return with_overrides(load(ROOT / "scenarios/paper-free.yaml"), **{
        "name": "robustness-free", "flow.reynolds": d["reynolds"],
        "structure": {"dof": ["x", "y"], "mass": mass_of(d), "reduced_velocity": d["ur"]},
        "time.end": d["t_on"] + (STEADY_CONTROL if "mass_ratio" in d else CONTROLLED_TIME),
        "output.fields_every": 0.0,
        "output.checkpoint_every": 0.0, **_fluid_keys(model)})  # fmt: skip


def mass_of(d: dict) -> float:
    from vivsim.common.units import DISPLACED_MASS

    return d["mass_ratio"] * DISPLACED_MASS if "mass_ratio" in d else PAPER_MASS


def predicted(free_sim, kind: str, d: dict, y_free: float) -> float:
    """vivsim.control.rejection's suppression (%) of `kind` at draw `d`, from the draw's
    free y_max and the fixed cylinder's lift of the model (the wake's C_L0 and St, or the
    reference's bands for Navier-Stokes)."""
    import math

    from vivsim.common.units import FORCE_SCALE
    from vivsim.control.base import NominalPlant
    from vivsim.control.learning_loop import activation_energy
    from vivsim.control.parameters import make_controller
    from vivsim.control.rejection import closed_loop, input_filter, residual
    from vivsim.scenario.physics import lift_amplitude, shedding_strouhal

    dv = free_sim.derived
    plant = NominalPlant(mass=dv.mass, stiffness=dv.stiffness_y, damping=dv.damping_y)
    c = make_controller(kind, plant, start=0.0)
    mu2 = activation_energy(c.network) if kind != "smc" else 0.0
    loop = closed_loop(kind, c.gains, dv.mass, dv.stiffness_y, dv.damping_y, dv.b,
                       dv.stiffness_y, d["stiffness_fraction"], d["actuator_fraction"],
                       c.gains["Gamma"] * mu2, input_filter(c))  # fmt: skip
    fluid = free_sim.fluid
    if hasattr(fluid, "cl0"):  # the wake oscillator: its own fixed-cylinder lift
        cl, st = fluid.cl0, fluid.strouhal
    else:
        cl, st = lift_amplitude(d["reynolds"]), shedding_strouhal(d["reynolds"])
    r = residual(loop, d["amplitude"], d["omega"], cl * FORCE_SCALE, 2 * math.pi * st)
    return r.suppression(y_free)


def _controlled(free_sim, loaded, t_on: float, y_free: float) -> dict:
    sim = free_sim.fork(loaded)
    sim.run()
    ts = sim.timeseries()
    t = ts["t"]
    control = (t >= t_on) & (t <= t_on + CONTROLLED_TIME + 1e-9)
    w = control & (t >= t_on + SETTLE - 1e-9)
    y_max = float(np.max(np.abs(ts["y"][w])))
    out = {
        "y_max": y_max,
        "suppression": 100.0 * (1.0 - y_max / y_free),
        "rms": float(np.sqrt(np.mean(ts["y"][w] ** 2))),
        "u_peak": float(np.max(np.abs(ts["u"][control]))),
    }
    if t[-1] > t_on + CONTROLLED_TIME + 1e-6:  # the wide distribution's steady window
        steady = float(np.max(np.abs(ts["y"][t >= t[-1] - STEADY_WINDOW - 1e-9])))
        out["steady_suppression"] = 100.0 * (1.0 - steady / y_free)
    return out


def run_draw(model: str, index: int, d: dict) -> dict:
    from vivsim.post.metrics import free_vibration_metrics
    from vivsim.scenario import with_overrides
    from vivsim.simulation.loop import Simulation

    unc = {"start": d["t_uncertainty"], "stiffness_fraction": d["stiffness_fraction"],
           "actuator_fraction": d["actuator_fraction"],
           "disturbance": {"amplitude": d["amplitude"], "angular_frequency": d["omega"]}}
    # the free run carries the uncertainty too, in case it starts before the controller
    base = with_overrides(_base(model, d), uncertainty=unc)
    free = Simulation(base)
    free.run(end=d["t_on"])
    free_end = min(d["t_on"], d["t_uncertainty"])  # the reference: before either acts
    ref = free_vibration_metrics(free.timeseries(), free.derived.natural_frequency, free_end)
    row = {"draw": index, **d, "y_free": ref["y_max"], "saturation_time": ref["saturation_time"]}
    for kind in CONTROLLERS:
        loaded = with_overrides(base, name=f"robustness-{kind}", uncertainty=unc,
                                controller={"kind": kind, "start": d["t_on"]})  # fmt: skip
        for key, v in _controlled(free, loaded, d["t_on"], ref["y_max"]).items():
            row[f"{kind}_{key}"] = v
        if "mass_ratio" in d:  # the wide distribution: the prediction beside it
            row[f"{kind}_predicted"] = predicted(free, kind, d, ref["y_max"])
    return row


def run_fixed(model: str, cases: list[str]) -> list[dict]:
    """The paper's free run to FIXED_START (100 s), then each fixed case for SMC and
    composite."""
    from vivsim.post.metrics import free_vibration_metrics
    from vivsim.scenario import load, with_overrides
    from vivsim.simulation.loop import Simulation

    t0 = FIXED_START
    base = with_overrides(load(ROOT / "scenarios/paper-free.yaml"), **{
        "output.fields_every": 0.0, "output.checkpoint_every": 0.0, **_fluid_keys(model),
        **({"time.end": t0 + CONTROLLED_TIME} if GRID else {})})  # --quick: shorter
    free = Simulation(base)
    free.run(end=t0)
    ts = free.timeseries()
    ref = free_vibration_metrics(ts, free.derived.natural_frequency, t0)
    lift_peak = float(np.max(np.abs(ts["fy"][ts["t"] >= ref["saturation_time"]])))
    changes = {"nominal": {}, "noise 1 %": {"sensor_noise": 0.01 * ref["y_max"]},
               "noise 5 %": {"sensor_noise": 0.05 * ref["y_max"]},
               "saturation 2x peak lift": {"max_force": 2 * lift_peak},
               "saturation 1x peak lift": {"max_force": lift_peak}}  # fmt: skip
    rows = []
    for case in cases:
        row = {"case": case, "y_free": ref["y_max"], "lift_peak": lift_peak}
        for kind in ("smc", "nn-composite"):
            c = {"kind": kind, "start": t0, **changes[case]}
            loaded = with_overrides(base, name=f"fixed-{kind}", controller=c)
            for key, v in _controlled(free, loaded, t0, ref["y_max"]).items():
                row[f"{kind}_{key}"] = v
        rows.append(row)
    return rows


FIXED_CASES = ("nominal", "noise 1 %", "noise 5 %", "saturation 2x peak lift",
               "saturation 1x peak lift")  # fmt: skip
QUICK_FIXED_CASES = ("nominal", "saturation 1x peak lift")


class _InProcess:
    """A stand-in for the pool with --jobs 1: each task runs in this process when
    `finished` reaches it, so progress is printed task by task."""

    def __init__(self, threads: int, quick: bool):
        _set_threads(threads, quick)

    def submit(self, func, *args):
        from concurrent.futures import Future

        fut = Future()
        fut.task = (func, args)
        return fut

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def finished(futures):
    """The futures as they finish: the pool's as they complete, the stand-in's in order,
    each run as it is reached."""
    if not all(hasattr(f, "task") for f in futures):
        yield from as_completed(futures)
        return
    for fut in futures:
        func, args = fut.task
        try:
            fut.set_result(func(*args))
        except Exception as exc:  # noqa: BLE001 - handed over like the pool's
            fut.set_exception(exc)
        yield fut


def pool(jobs: int, threads: int, quick: bool = False):
    """Worker processes (spawned; each sets its fluid.threads) or, for one job, this one."""
    if jobs <= 1:
        return _InProcess(threads, quick)
    return ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn"),
                               initializer=_set_threads, initargs=(threads, quick))  # fmt: skip


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=None, help="default 24 (--quick 1)")
    ap.add_argument("--jobs", type=int, default=None,
                    help="worker processes (default the cores, --quick 1: this process)")
    ap.add_argument("--model", default="navier-stokes",
                    choices=["navier-stokes", "wake-oscillator"])
    ap.add_argument("--out", type=Path, default=None,
                    help="ROBUSTNESS.md (default results/robustness/ROBUSTNESS.md); "
                         "draws.csv and robustness.png beside it")
    ap.add_argument("--no-fixed", action="store_true", help="skip the fixed cases")
    ap.add_argument("--distribution", default="default", choices=list(DISTRIBUTIONS),
                    help="the draws' ranges (docstring); wide: no fixed cases")
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    args = ap.parse_args(argv)
    q = args.quick
    args.draws = args.draws if args.draws is not None else (1 if q else 24)
    args.jobs = args.jobs if args.jobs is not None else (1 if q else os.cpu_count() or 1)
    wide = args.distribution == "wide"
    folder = harness.RESULTS / "robustness" / ("wide" if wide else "")
    out = harness.output_file(args.out, folder / "ROBUSTNESS.md", q)
    args.no_fixed = args.no_fixed or wide
    if q:
        quick_mode()
    rng = np.random.default_rng(SEED)
    draws = [draw(rng, args.distribution) for _ in range(args.draws)]
    if q:
        draws = [quick_draw(d) for d in draws]
    start = time.perf_counter()
    if args.jobs > 1:
        _warm(args.model)
    rows: list = [None] * len(draws)
    fixed: list = []
    from vivsim.batch.sweep import threads_per_worker
    from vivsim.common.cores import available_cores

    threads = threads_per_worker(args.jobs, available_cores())  # no oversubscription
    with pool(args.jobs, threads, q) as workers:
        futures = {}
        if not args.no_fixed:  # long tasks first, so the pool ends together
            half = len(FIXED_CASES) // 2 + 1
            parts = [QUICK_FIXED_CASES] if q else [FIXED_CASES[:half], FIXED_CASES[half:]]
            for part in parts:
                futures[workers.submit(run_fixed, args.model, list(part))] = ("fixed", part)
        for i, d in enumerate(draws):
            futures[workers.submit(run_draw, args.model, i, d)] = ("draw", i)
        for n, fut in enumerate(finished(futures), start=1):
            kind, key = futures[fut]
            if kind == "fixed":
                fixed += fut.result()
            else:
                rows[key] = fut.result()
            wall = time.perf_counter() - start
            eta = wall / n * (len(futures) - n)
            print(f"[{n}/{len(futures)}] {kind} {key} done; {wall:.0f} s, ETA {eta:.0f} s",
                  flush=True)  # fmt: skip
    wall = time.perf_counter() - start
    fixed.sort(key=lambda r: FIXED_CASES.index(r["case"]))
    write_outputs(out, rows, fixed, args, wall)
    return 0


def _warm(model: str) -> None:
    if model == "navier-stokes":
        from vivsim.batch.sweep import warm_numba_cache
        from vivsim.scenario import load

        warm_numba_cache([load(ROOT / "scenarios/paper-free.yaml")])


def write_outputs(out: Path, rows, fixed, args, wall: float) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    csv_path = out.with_name("draws.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()}
                    for r in rows)  # fmt: skip
    wide = "mass_ratio" in rows[0]
    wide_flag = " --distribution wide" if wide else ""
    # the docs site puts every figure of the benchmarks in one folder: a name of its own
    png = f"robustness-wide-{args.model}.png" if wide else "robustness.png"
    figure(rows, out.with_name(png))
    from vivsim.report.sections_study import robustness_sentences, robustness_summary

    s = robustness_summary(rows)
    lines = [
        "# Robustness of the controllers: randomised draws on the "
        f"{args.model} model\n",
        f"`python validation/robustness.py --draws {args.draws} --jobs {args.jobs} --model "
        f"{args.model}{wide_flag}{' --quick' if args.quick else ''}`: {len(rows)} draws "
        f"({args.distribution} distribution, seed {SEED}) "
        f"and {len(fixed)} fixed cases, "
        f"{wall:.0f} s wall on {args.jobs} worker processes "
        f"({time.strftime('%Y-%m-%d')}). Robust variant (the default), the paper's gains, "
        "network seed 1. Definitions in the script's docstring; y in D.\n",
        "## Summary\n",
        robustness_sentences(s) + ("\n\n" + reachable_sentence(rows) if wide else "") + "\n",
        f"![suppression and RMS per draw]({png})\n",
        "## Draws\n",
        ("| draw | m* " if wide else "| draw ")
        + "| Re | Ur | stiff. | act. | A (m/s^2) | w (rad/s) | t_on | t_unc | free y_max | "
        "SMC % | simple % | composite % | SMC RMS | simple RMS | composite RMS | "
        "composite peak u (N/m) |" + (" predicted SMC / simple / composite % | composite "
                                      "steady % |" if wide else ""),
        "| --- " * (20 if wide else 17) + "|",
    ]
    for r in rows:
        lines.append(
            f"| {r['draw']} | " + (f"{r['mass_ratio']:.2f} | " if wide else "")
            + f"{r['reynolds']:.0f} | {r['ur']:.2f} | "
            f"{r['stiffness_fraction']:+.2f} | {r['actuator_fraction']:+.2f} | "
            f"{r['amplitude']:.2f} | {r['omega']:.2f} | {r['t_on']:.1f} | "
            f"{r['t_uncertainty']:.1f} | {r['y_free']:.3f} | "
            + " | ".join(f"{r[f'{k}_suppression']:.2f}" for k in CONTROLLERS) + " | "
            + " | ".join(f"{r[f'{k}_rms']:.2e}" for k in CONTROLLERS)
            + f" | {r['nn-composite_u_peak']:.2f} |"
            + (" " + " / ".join(f"{r[f'{k}_predicted']:.1f}" for k in CONTROLLERS) + " | "
               + f"{r.get('nn-composite_steady_suppression', float('nan')):.2f} |"
               if wide else "")
        )
    if fixed:
        lines += [
            "\n## Fixed cases (paper cylinder, Ur = 5, Re = 150, from the free state at "
            f"{FIXED_START:g} s)\n",
            f"Free y_max/D = {fixed[0]['y_free']:.4f}, peak lift {fixed[0]['lift_peak']:.3f} N/m."
            f" Controlled window {FIXED_START + SETTLE:g}-{FIXED_START + CONTROLLED_TIME:g} s."
            "\n",
            "| case | SMC y_max | SMC % | composite y_max | composite % | composite RMS | "
            "composite peak u |",
            "| --- | --- | --- | --- | --- | --- | --- |",
        ]
        for r in fixed:
            lines.append(
                f"| {r['case']} | {r['smc_y_max']:.2e} | {r['smc_suppression']:.2f} | "
                f"{r['nn-composite_y_max']:.2e} | {r['nn-composite_suppression']:.2f} | "
                f"{r['nn-composite_rms']:.2e} | {r['nn-composite_u_peak']:.3f} |"
            )
    text = "\n".join(lines) + "\n"
    harness.write_atomic(out, text)
    print(text)
    print(f"wrote {out}, {csv_path} and {out.with_name(png)}")


def reachable_sentence(rows: list[dict]) -> str:
    """The wide benchmark's second target: composite learning's suppression on the draws
    where vivsim.control.rejection predicts it can reach MIN_SUPPRESSION, in the steady
    window (what the prediction is of) and in the main window."""
    from vivsim.report.sections_study import MIN_SUPPRESSION, fmt

    chosen = [r for r in rows if r["nn-composite_predicted"] >= MIN_SUPPRESSION]
    parts = []
    for key, where in (("steady_suppression", f"over the last {STEADY_WINDOW:g} s of "
                                              f"{STEADY_CONTROL:g} s of control"),
                       ("suppression", f"over t_on + {SETTLE:g} ... {CONTROLLED_TIME:g} s, "
                                       "the learning transient included")):  # fmt: skip
        ok = [r[f"nn-composite_{key}"] for r in chosen if f"nn-composite_{key}" in r]
        if not ok:
            continue
        reached = sum(v >= MIN_SUPPRESSION for v in ok)
        met = "meeting" if reached == len(ok) else "short of"
        parts.append(f"{where}, it suppresses >= {MIN_SUPPRESSION:g} % on {reached} of them "
                     f"(worst {fmt(min(ok))} %), {met} the target of all")
    return (f"The prediction allows {MIN_SUPPRESSION:g} % for composite learning on "
            f"{len(chosen)} of {len(rows)} draws" + ("; " + "; ".join(parts) if parts else "")
            + ".")


def figure(rows, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.arange(len(rows))
    fig, (a, b) = plt.subplots(2, 1, figsize=(7.0, 4.6), sharex=True)
    labels = {"smc": "SMC", "nn-simple": "simple learning", "nn-composite": "composite"}
    for k, (kind, label) in enumerate(labels.items()):
        a.plot(x + (k - 1) * 0.22, [100 - r[f"{kind}_suppression"] for r in rows], "os^"[k],
               ms=4, label=label)  # fmt: skip
        b.plot(x + (k - 1) * 0.22, [r[f"{kind}_rms"] for r in rows], "os^"[k], ms=4)
    a.axhline(2.0, color="0.4", ls="--", lw=0.8)  # 98 % suppression
    a.set(yscale="log", ylabel="100 - suppression (%)")
    b.set(yscale="log", ylabel="RMS of y (D)", xlabel="draw")
    a.legend(fontsize=8, ncol=3, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    for ax in (a, b):
        ax.grid(alpha=0.3, which="both")
        ax.tick_params(labelsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=200)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
