"""Every actuator and controller pair on the same cases, on the Navier-Stokes model: one
table (issues 16 and 30).

    python validation/compare_controllers.py [--policy results/ppo/policy.npz] [--draws 0]
        [--rotation-policy FILE] [--model navier-stokes] [--jobs 2]
        [--out results/validation/COMPARISON.md] [--quick]

Cases: the paper's uncertain case (Re 150, m = 1.571 kg, Ur 5, 2-DOF, Delta on at 105 s,
controller at 100 s) and the listed draws of results/robustness/draws.csv (Re, Ur,
Delta1-Delta3 and switch-on times drawn by validation/robustness.py). Each case runs its
free vibration once to the controller's switch-on and forks every controller from that
state (vivsim.simulation.loop.Simulation.fork), for CONTROLLED_TIME s of control: none, pid,
lqr, smc, nn-simple, nn-composite (each with its documented defaults, no saturation) and
the learned policy where --policy names one (saturated at its own action scale), all
with the force actuator; then the flow actuators (vivsim.actuation): rotation with pid,
lqr designed on the identified lag (`lqr.lag`), the lag-blind lqr, and the policy of
--rotation-policy; jets with pid and lqr. The flow actuators' gain and lag come from
`vivsim identify` on the fixed cylinder at the paper's Re 150 (IDENTIFY: a step in the
command at t = 80 s), run once and kept in identified.json beside --out; every case uses
them (a draw at another Re tests the design's model error). Rotation's |alpha| <= 2 and
the jets' |Q| <= 0.1 (actuator.limit). With a flow actuator the uncertainty's actuator
fraction has no direct force to scale (Delta_2 = fraction b u with u reaching the body
only through the flow): its stiffness and disturbance parts act.
Measures over t >= t_on + 20 s: suppression of y_max against the free vibration before
either switch-on, y r.m.s.; over the control phase: u r.m.s., peak |u|, the control
energy integral u^2 dt and the work done on the body integral u y' dt; the command's
r.m.s. and peak (the actuator's unit: N/m, alpha, or m^2/s) and the mean actuator power
over the control phase (force: u y'; rotation: -M_z Omega; jets: their kinetic-energy
flux; W/m, vivsim's `actuator_power`). Writes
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
#: the flow actuators' pairs: (actuator, label, controller keys); lqr-blind ignores the lag
FLOW_PAIRS = (("rotation", "pid", {"kind": "pid"}),
              ("rotation", "lqr", {"kind": "lqr", "lqr": "identified"}),
              ("rotation", "lqr-blind", {"kind": "lqr"}),
              ("jets", "pid", {"kind": "pid"}),
              ("jets", "lqr", {"kind": "lqr", "lqr": "identified"}))  # fmt: skip
#: each flow actuator's bound on |command| and the step `vivsim identify` gives it
FLOW_LIMITS = {"rotation": 2.0, "jets": 0.1}
IDENTIFY = {"rotation": 0.5, "jets": 0.05}
#: --quick's tiny grid has 11.25-degree cells: its slots are 30 degrees (more than two)
QUICK_JETS_WIDTH = 30.0
CONTROLLED_TIME = 50.0
PAPER = {"reynolds": 150.0, "ur": 5.0, "stiffness_fraction": -0.2, "actuator_fraction": -0.2,
         "amplitude": 0.5, "omega": math.pi / 2, "t_on": 100.0, "t_uncertainty": 105.0}  # fmt: skip


def run_case(label: str, d: dict, model: str, policy: str | None, quick: bool = False,
             identified: dict | None = None, rotation_policy: str | None = None) -> list[dict]:
    from vivsim.common.errors import DivergenceError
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
    if identified:  # one time step for every pair: the smallest, a spinning wall's
        base = with_overrides(base, **{"fluid.dt": common_time_step(base, identified, quick)})
    free = Simulation(base)
    free.run(end=d["t_on"])
    ref = free_vibration_metrics(free.timeseries(), free.derived.natural_frequency,
                                 min(d["t_on"], d["t_uncertainty"]))  # fmt: skip
    rows = []
    for actuator, name, keys in pairs(policy, rotation_policy, identified or {}):
        controller = {**keys, "start": d["t_on"]}
        changes = {"controller": controller, "fluid.dt": free.dt}
        if actuator != "force":  # a policy's action is the command itself: no gain
            changes["actuator"] = actuator_keys(actuator, identified, quick, name != "policy")
        loaded = with_overrides(base, name=f"compare-{actuator}-{name}", **changes)
        t0 = time.perf_counter()
        sim = free.fork(loaded)
        try:
            sim.run()
            values = measures(sim.timeseries(), d["t_on"], ref["y_max"], actuator)
        except DivergenceError as e:  # a row of its own: the pair fails, the table stands
            values = {**dict.fromkeys(COLUMNS[3:], math.nan), "y_free": ref["y_max"],
                      "diverged": f"t = {e.t:.4g} s"}  # fmt: skip
        rows.append({"case": label, "actuator": actuator, "controller": name,
                     "diverged": "", **values, "wall_s": time.perf_counter() - t0})
        print(f"{label}: {actuator} with {name} done, suppression "
              f"{rows[-1]['suppression_percent']:.2f} % ({rows[-1]['wall_s']:.0f} s)",
              flush=True)  # progress: a line per finished run
    return rows


def actuator_keys(actuator: str, identified: dict, quick: bool, gain: bool = True) -> dict:
    """A flow actuator's section: its limit and, for a law designed in force units
    (`gain`), the identified gain that turns its lift into the command (--quick: wider
    slots). A learned policy's action is already the command (its environment's action)."""
    keys = {"kind": actuator, "limit": FLOW_LIMITS[actuator]}
    if gain:
        keys["gain"] = identified[actuator]["gain"]
    if quick and actuator == "jets":
        keys["jets"] = {"width": QUICK_JETS_WIDTH}
    return keys


def common_time_step(base, identified: dict, quick: bool) -> float:
    """The smallest start time step of the case with each flow actuator at its limit (the
    solver's estimate counts the wall's speed) and without."""
    from vivsim.scenario import with_overrides
    from vivsim.simulation.loop import Simulation

    steps = [Simulation(base).dt]
    for actuator in identified:
        keys = actuator_keys(actuator, identified, quick)
        steps.append(Simulation(with_overrides(base, actuator=keys)).dt)
    return min(steps)


def pairs(policy, rotation_policy, identified: dict) -> list[tuple[str, str, dict]]:
    """(actuator, label, controller keys) of every pair the comparison runs."""
    out = [("force", kind, {"kind": kind}) for kind in KINDS]
    if policy:
        out.append(("force", "policy", {"kind": "policy", "policy": {"file": policy}}))
    for actuator, name, keys in FLOW_PAIRS:
        if actuator in identified:
            if keys.get("lqr") == "identified":
                keys = {**keys, "lqr": {"lag": identified[actuator]["lag"]}}
            out.append((actuator, name, keys))
    if rotation_policy and "rotation" in identified:
        out.append(("rotation", "policy", {"kind": "policy",
                                           "policy": {"file": rotation_policy}}))
    return out


def measures(ts: dict, t_on: float, y_free: float, actuator: str) -> dict:
    """The table's columns of one controlled run (module docstring)."""
    t, y, vy = ts["t"], ts["y"], ts["vy"]
    u = ts["u"] if "u" in ts else np.zeros_like(t)
    late, on = t >= t_on + robustness.SETTLE - 1e-9, t >= t_on - 1e-9
    y_max = float(np.max(np.abs(y[late])))
    command = ts["command"] if actuator != "force" else u
    power = ts["actuator_power"] if actuator != "force" else u * vy
    return {"y_free": y_free, "y_max": y_max, "suppression_percent": 100 * (1 - y_max / y_free),
            "y_rms": float(np.sqrt(np.mean(y[late] ** 2))),
            "u_rms": float(np.sqrt(np.mean(u[on] ** 2))), "u_peak": float(np.max(np.abs(u[on]))),
            "command_rms": float(np.sqrt(np.mean(command[on] ** 2))),
            "command_peak": float(np.max(np.abs(command[on]))),
            "power_mean": float(np.mean(power[on])),
            "energy_u2": float(np.trapezoid(u[on] ** 2, t[on])),
            "work_u_vy": float(np.trapezoid(u[on] * vy[on], t[on]))}  # fmt: skip


def identify_actuators(folder: Path, quick: bool) -> dict:
    """{actuator: {gain, lag, command}} from `vivsim identify` on the fixed cylinder at
    the paper's Re (IDENTIFY), kept in folder/identified.json (reused while it exists)."""
    import json
    import subprocess
    import tempfile

    import yaml

    path = folder / "identified.json"
    if path.is_file() and not quick:
        return json.loads(path.read_text())
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for actuator, step in IDENTIFY.items():
            scenario = Path(tmp) / f"identify-{actuator}.yaml"
            end, at = (4.0, 2.0) if quick else (130.0, 80.0)
            grid = f"fluid: {{grid: {dict(harness.QUICK_GRID)}}}\n" if quick else ""
            slots = f", jets: {{width: {QUICK_JETS_WIDTH:g}}}" if quick else ""
            scenario.write_text(
                f"name: identify-{actuator}\nflow: {{reynolds: {PAPER['reynolds']:g}}}\n"
                f"structure: {{dof: []}}\nactuator: {{kind: {actuator}{slots}}}\n{grid}"
                f"time: {{end: {end:g}, sample_every: 0.05}}\n"
                f"output: {{fields_every: 0, checkpoint_every: 0}}\n")
            keys = Path(tmp) / f"{actuator}.yaml"
            cmd = [sys.executable, "-m", "vivsim", "identify", str(scenario), "--step",
                   f"{step:g}", "--at", f"{at:g}", "--out", str(keys)]  # fmt: skip
            done = subprocess.run(cmd, capture_output=True, text=True)
            if done.returncode != 0:
                raise SystemExit(f"{' '.join(cmd[2:])}: {done.stderr.strip()}")
            k = yaml.safe_load(keys.read_text())
            out[actuator] = {"gain": k["actuator"]["gain"], "lag": k["controller"]["lqr"]["lag"],
                             "command": " ".join(cmd[2:4] + [scenario.name] + cmd[5:9]),
                             "said": done.stdout.strip().splitlines()[-1]}  # fmt: skip
    if not quick:
        harness.write_atomic(path, json.dumps(out, indent=1) + "\n")
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--policy", default=None, help="a policy .npz (controller.kind: policy)")
    ap.add_argument("--rotation-policy", default=None,
                    help="a policy .npz whose action is the rotation rate alpha")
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
    identified = identify_actuators(out.parent, q) if a.model == "navier-stokes" else {}
    args = (a.model, a.policy, q, identified, a.rotation_policy)
    if a.jobs <= 1:
        rows = [r for label, d in cases for r in run_case(label, d, *args)]
    else:
        with ProcessPoolExecutor(a.jobs, mp_context=get_context("spawn")) as pool:
            futures = [pool.submit(run_case, label, d, *args) for label, d in cases]
            rows = [r for f in futures for r in f.result()]
    wall = time.perf_counter() - start
    control = robustness.CONTROLLED_TIME if q else CONTROLLED_TIME
    settle = robustness.SETTLE if q else 20.0
    args_text = " ".join(sys.argv[1:] if argv is None else argv)
    lines = [f"# Controller comparison ({a.model})", "",
             f"`python validation/compare_controllers.py {args_text}` — "
             f"{len(cases)} case(s), {control:g} s of control each, wall "
             f"{wall / 60:.1f} min on {a.jobs} worker(s). Window: t >= t_on + {settle:g} s. "
             f"command: N/m (force), alpha (rotation), m^2/s (jets); power: W/m, the mean "
             f"over the control phase (force u y', rotation -M_z Omega, jets their "
             f"kinetic-energy flux).", "", *table(rows, COLUMNS), ""]  # fmt: skip
    for actuator, e in identified.items():
        lines.append(f"- {actuator}: `{e['command']}` (Re {PAPER['reynolds']:g}, fixed "
                     f"cylinder): gain {e['gain']:.4g} N/m per unit command, lag "
                     f"{e['lag']:.3g} s.")
    lines += [""] + [summary(label, rows) for label, _ in cases]
    with open(out.with_suffix(".csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows({c: r[c] for c in COLUMNS} for r in rows)
    harness.write_atomic(out, "\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"\nwrote {out} and {out.with_suffix('.csv')}")


COLUMNS = ["case", "actuator", "controller", "diverged", "y_free", "y_max", "suppression_percent",
           "y_rms", "command_rms", "command_peak", "power_mean", "u_rms", "u_peak",
           "energy_u2", "work_u_vy"]  # fmt: skip


def table(rows: list[dict], cols: list[str]) -> list[str]:
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(r[c] if isinstance(r[c], str) else f"{r[c]:.4g}"
                                       for c in cols) + " |")  # fmt: skip
    return lines


def summary(label: str, rows: list[dict]) -> str:
    """A case's sentence: each actuator's largest suppression, with its mean power; which
    actuator suppresses most is decided by the numbers shown."""
    mine = [r for r in rows if r["case"] == label and r["controller"] != "none"
            and not r["diverged"]]
    best = {}
    for r in mine:
        b = best.get(r["actuator"])
        if b is None or r["suppression_percent"] > b["suppression_percent"]:
            best[r["actuator"]] = r
    parts = [f"{act} with {r['controller']}, {r['suppression_percent']:.2f} % at mean power "
             f"{r['power_mean']:.3g} W/m" for act, r in best.items()]
    top = max(best.values(), key=lambda r: r["suppression_percent"])
    failed = [f"{r['actuator']} with {r['controller']}" for r in rows
              if r["case"] == label and r["diverged"]]
    diverged = f" Diverged: {', '.join(failed)}." if failed else ""
    return (f"- {label}: the largest suppression per actuator: {'; '.join(parts)}. Overall "
            f"the largest is {top['actuator']} with {top['controller']}'s.{diverged}")


if __name__ == "__main__":
    main()
