"""The side-by-side the fair way (issue 13): developed flow, both pinned to the same cores.

    python benchmarks/openfoam/fair.py [--core 0] [--of-ends 1,4] [--vivsim-ends 10,30]
        [--two-cores 0,1] [--repeats 3] [--out benchmarks/openfoam/FAIR.md]

The fixed cylinder at Re 150 on this machine. Each code is run twice from rest, for two
lengths, pinned to the same core set (`taskset -c`, each run a fresh process): one core
(vivsim on one thread, OpenFOAM serial), then two (vivsim on two threads, OpenFOAM on
two MPI ranks, `decomposePar` with the case's simple 2 x 1 split, decomposition excluded
from the time; `--two-cores ''` skips it); the cost of developed flow is the difference
of the two wall times over the difference of the two lengths, so start-up, meshing,
compilation and the impulsive start cancel. vivsim runs the whole coupled loop of a
scenario with `sample_every: 0.02` (the output cadence of the issue), OpenFOAM its
reference case (43,800 cells, dt = 0.008, `fixedRe150/`). The accuracy columns are each
code's values against Qu et al. (2013) from vivsim/data/reference.yaml: vivsim's from
the report's default-grid run (results/runs/fixed-re150.h5), OpenFOAM's from its
reference case's 200 s run (reference.yaml `openfoam.re150`, measured on this machine
kind).

The host's speed drifts by tens of per cent within minutes, and drift only ever adds
time, so the measurement is repeated `--repeats` times per core set, vivsim's pair of
runs and OpenFOAM's taking turns: the ratio of the two codes' best rounds is the
headline (each code's least-disturbed cost, as timeit takes a minimum), and the median
of the rounds' own ratios is given beside it.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT))

SCENARIO = """name: fair-fixed
flow: {reynolds: 150}
fluid: {model: navier-stokes, threads: THREADS}
structure: {dof: []}
time: {end: END, sample_every: 0.02}
output: {fields_every: 0, checkpoint_every: 0}
"""


def openfoam_wall(end: float, cores: list[int]) -> float:
    """Wall seconds of pimpleFoam alone (meshing and decomposition excluded) for `end`
    simulated seconds, on `cores` (MPI ranks where several)."""
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "fixedRe150"
        shutil.copytree(HERE / "fixedRe150", case)
        ctrl = case / "system" / "controlDict"
        ctrl.write_text(re.sub(r"endTime\s+[0-9.]+;", f"endTime         {end:g};",
                               ctrl.read_text()))  # fmt: skip

        def sh(cmd: str) -> float:
            t0 = time.perf_counter()
            subprocess.run(["bash", "-c", f". ./ofenv.sh; {cmd}"], cwd=case, check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
            return time.perf_counter() - t0

        sh("blockMesh && rm -rf 0 && cp -r 0.orig 0 && setFields")
        cpus = ",".join(map(str, cores))
        if len(cores) == 1:
            return sh(f"taskset -c {cpus} pimpleFoam > log.pimpleFoam 2>&1")
        sh(f"foamDictionary -entry numberOfSubdomains -set {len(cores)} "
           "system/decomposeParDict && decomposePar -force")
        return sh(f"taskset -c {cpus} mpirun --allow-run-as-root -np {len(cores)} "
                  "pimpleFoam -parallel > log.pimpleFoam 2>&1")


def vivsim_wall(end: float, cores: list[int]) -> tuple[float, float]:
    """(wall seconds of Simulation.run, dt) for `end` simulated seconds on `cores`, one
    thread per core, in a fresh process started by `taskset -c` like OpenFOAM's: numba
    sizes its thread pool from the affinity at import and its threads keep the affinity
    they were started with, so the core sets cannot share one process."""
    cmd = ["taskset", "-c", ",".join(map(str, cores)), sys.executable, __file__,
           "--child", repr(float(end)), str(len(cores))]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    wall, dt, threads = json.loads(out.strip().splitlines()[-1])
    if threads != len(cores):
        raise RuntimeError(f"vivsim ran {threads} threads on {len(cores)} cores")
    return wall, dt


def _child(end: float, threads: int) -> None:
    from vivsim.scenario import load_text
    from vivsim.simulation.loop import Simulation

    text = SCENARIO.replace("END", repr(end)).replace("THREADS", str(threads))
    sim = Simulation(load_text(text))
    t0 = time.perf_counter()
    sim.run()
    print(json.dumps([time.perf_counter() - t0, sim.dt, sim.fluid.threads]))


def _cost(values: list[float], digits: int) -> str:
    """The best of a code's rounds, the median in brackets where there are several."""
    best = f"{min(values):.{digits}f}"
    return best if len(values) == 1 else f"{best} ({statistics.median(values):.{digits}f})"


def accuracy() -> dict:
    from vivsim.common.reference import load_reference
    from vivsim.output.result_file import Result

    ref = load_reference()
    lit = {k: 0.5 * sum(v) for k, v in ref["fixed"]["re150"].items()}
    out = {"literature": lit, "openfoam": ref["openfoam"]["re150"]}
    path = ROOT / "results" / "runs" / "fixed-re150.h5"
    if path.exists():
        s = Result(path).summary
        out["vivsim"] = {k: float(s[k]) for k in ("cd_mean", "cl_amplitude", "strouhal")}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--core", type=int, default=0)
    ap.add_argument("--of-ends", default="1,4")
    ap.add_argument("--vivsim-ends", default="10,30")
    ap.add_argument("--two-cores", default="0,1", help="the 2-core set ('' to skip)")
    ap.add_argument("--repeats", type=int, default=3, help="rounds per core set (>= 1)")
    ap.add_argument("--out", type=Path, default=HERE / "FAIR.md")
    ap.add_argument("--child", nargs=2, metavar=("END", "THREADS"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        _child(float(args.child[0]), int(args.child[1]))
        return 0
    probe = subprocess.run(["bash", "-c", ". ./ofenv.sh; command -v pimpleFoam"],
                           cwd=HERE / "fixedRe150", capture_output=True, text=True)
    if probe.returncode or not probe.stdout.strip():
        print("OpenFOAM (pimpleFoam) is not installed: `apt-get install openfoam`; skipped.")
        return 0
    v_ends = [float(x) for x in args.vivsim_ends.split(",")]
    o_ends = [float(x) for x in args.of_ends.split(",")]
    core_sets = [[args.core]] + ([[int(c) for c in args.two_cores.split(",")]]
                                 if args.two_cores else [])
    rows = []
    vivsim_wall(1.0, core_sets[0])  # compile the kernels into Numba's cache untimed
    for cores in core_sets:
        v_costs, o_costs = [], []
        for _ in range(max(1, args.repeats)):  # the two codes take turns
            (v0, dt), (v1, _) = (vivsim_wall(e, cores) for e in v_ends)
            o0, o1 = (openfoam_wall(e, cores) for e in o_ends)
            v_costs.append((v1 - v0) / (v_ends[1] - v_ends[0]))
            o_costs.append((o1 - o0) / (o_ends[1] - o_ends[0]))
        rows.append((cores, dt, v_costs, o_costs))
    acc = accuracy()

    def cells(code):
        if code not in acc:
            return "n/a | n/a | n/a"
        a, lit = acc[code], acc["literature"]
        return " | ".join(f"{a[k]:.4g} ({100 * (a[k] - lit[k]) / lit[k]:+.1f} %)"
                          for k in ("cd_mean", "cl_amplitude", "strouhal"))  # fmt: skip

    lit = acc["literature"]
    text = "\n".join([
        "# vivsim against OpenFOAM, developed flow, same cores "
        "(`python benchmarks/openfoam/fair.py`)", "",
        "Fixed cylinder, Re 150, both pinned to the same cores (one, then two); cost = "
        f"difference of two run lengths (vivsim {v_ends[0]:g} and {v_ends[1]:g} s with "
        f"sample_every 0.02; OpenFOAM {o_ends[0]:g} and {o_ends[1]:g} s), so start-up, "
        "meshing, decomposition and compilation cancel. The accuracy columns do not depend "
        "on the core count (vivsim is bit-identical on any thread count). Accuracy against "
        "the middle of Qu et al. (2013)'s bands "
        f"(C_D {lit['cd_mean']:.4g}, C_L amplitude {lit['cl_amplitude']:.4g}, St "
        f"{lit['strouhal']:.4g}).", "",
        f"Each cost is the best of {max(1, args.repeats)} rounds (the median in brackets); "
        "the rounds alternate the two codes.", "",
        "| cores | code | cells | dt (s) | wall s per simulated s | mean C_D | C_L amplitude "
        "| St |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
        *(line for cores, dt, v, o in rows for line in (
            f"| {len(cores)} | vivsim (default grid, {len(cores)} thread"
            f"{'s' if len(cores) > 1 else ''}) | 45,056 | {dt:.4g} | {_cost(v, 3)} | "
            f"{cells('vivsim')} |",
            f"| {len(cores)} | OpenFOAM pimpleFoam v1912 ({len(cores)} rank"
            f"{'s' if len(cores) > 1 else ''}) | 43,800 | 0.008 | {_cost(o, 2)} | "
            f"{cells('openfoam')} |")),
        "",
        *(f"Ratio on {len(cores)} core{'s' if len(cores) > 1 else ''}: **{min(o) / min(v):.1f}x** "
          "(OpenFOAM / vivsim wall time per simulated second, best rounds); the rounds' "
          f"ratios {', '.join(f'{a / b:.1f}' for a, b in zip(o, v))}x, median "
          f"{statistics.median(a / b for a, b in zip(o, v)):.1f}x."
          for cores, _, v, o in rows),
        f"Measured {time.strftime('%Y-%m-%d %H:%M')} on {os.cpu_count()} cores.",
    ])
    args.out.write_text(text + "\n", encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
