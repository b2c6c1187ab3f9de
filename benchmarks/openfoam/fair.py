"""The side-by-side the fair way (issue 13): developed flow, both pinned to one core.

    python benchmarks/openfoam/fair.py [--core 0] [--of-ends 1,4] [--vivsim-ends 10,30]
        [--out benchmarks/openfoam/FAIR.md]

The fixed cylinder at Re 150 on this machine. Each code is run twice from rest, for two
lengths, pinned to the same core (`taskset -c CORE` for OpenFOAM, the process affinity for
vivsim, one thread); the cost of developed flow is the difference of the two wall times
over the difference of the two lengths, so start-up, meshing, compilation and the
impulsive start cancel. vivsim runs the whole coupled loop of a scenario with
`sample_every: 0.02` (the output cadence of the issue), OpenFOAM its reference case
(43,800 cells, dt = 0.008, `fixedRe150/`). The accuracy columns are each code's values
against Qu et al. (2013) from vivsim/data/reference.yaml: vivsim's from the report's
default-grid run (results/runs/fixed-re150.h5), OpenFOAM's from its reference case's
200 s run (reference.yaml `openfoam.re150`, measured on this machine kind).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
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
fluid: {model: navier-stokes, threads: 1}
structure: {dof: []}
time: {end: END, sample_every: 0.02}
output: {fields_every: 0, checkpoint_every: 0}
"""


def openfoam_wall(end: float, core: int) -> float:
    """Wall seconds of pimpleFoam alone (meshing excluded) for `end` simulated seconds."""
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
        return sh(f"taskset -c {core} pimpleFoam > log.pimpleFoam 2>&1")


def vivsim_wall(end: float) -> tuple[float, float]:
    """(wall seconds of Simulation.run, dt) for `end` simulated seconds (this process)."""
    from vivsim.scenario import load_text
    from vivsim.simulation import Simulation

    sim = Simulation(load_text(SCENARIO.replace("END", repr(float(end)))))
    t0 = time.perf_counter()
    sim.run()
    return time.perf_counter() - t0, sim.dt


def accuracy() -> dict:
    from vivsim.io import Result
    from vivsim.reference import load_reference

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
    ap.add_argument("--out", type=Path, default=HERE / "FAIR.md")
    args = ap.parse_args(argv)
    probe = subprocess.run(["bash", "-c", ". ./ofenv.sh; command -v pimpleFoam"],
                           cwd=HERE / "fixedRe150", capture_output=True, text=True)
    if probe.returncode or not probe.stdout.strip():
        print("OpenFOAM (pimpleFoam) is not installed: `apt-get install openfoam`; skipped.")
        return 0
    os.sched_setaffinity(0, {args.core})
    v_ends = [float(x) for x in args.vivsim_ends.split(",")]
    o_ends = [float(x) for x in args.of_ends.split(",")]
    vivsim_wall(1.0)  # compile or load the Numba cache outside the measurement
    (v0, dt), (v1, _) = (vivsim_wall(e) for e in v_ends)
    o0, o1 = (openfoam_wall(e, args.core) for e in o_ends)
    v = (v1 - v0) / (v_ends[1] - v_ends[0])
    o = (o1 - o0) / (o_ends[1] - o_ends[0])
    acc = accuracy()

    def cells(code):
        if code not in acc:
            return "n/a | n/a | n/a"
        a, lit = acc[code], acc["literature"]
        return " | ".join(f"{a[k]:.4g} ({100 * (a[k] - lit[k]) / lit[k]:+.1f} %)"
                          for k in ("cd_mean", "cl_amplitude", "strouhal"))  # fmt: skip

    lit = acc["literature"]
    text = "\n".join([
        "# vivsim against OpenFOAM, developed flow, one core each "
        "(`python benchmarks/openfoam/fair.py`)", "",
        f"Fixed cylinder, Re 150, both pinned to core {args.core}; cost = difference of two "
        f"run lengths (vivsim {v_ends[0]:g} and {v_ends[1]:g} s with sample_every 0.02, one "
        f"thread; OpenFOAM {o_ends[0]:g} and {o_ends[1]:g} s), so start-up, meshing and "
        "compilation cancel. Accuracy against the middle of Qu et al. (2013)'s bands "
        f"(C_D {lit['cd_mean']:.4g}, C_L amplitude {lit['cl_amplitude']:.4g}, St "
        f"{lit['strouhal']:.4g}).", "",
        "| code | cells | dt (s) | wall s per simulated s | mean C_D | C_L amplitude | St |",
        "| --- | --- | --- | --- | --- | --- | --- |",
        f"| vivsim (default grid) | 45,056 | {dt:.4g} | {v:.3f} | {cells('vivsim')} |",
        f"| OpenFOAM pimpleFoam v1912 | 43,800 | 0.008 | {o:.2f} | {cells('openfoam')} |", "",
        f"Ratio: **{o / v:.1f}x** (OpenFOAM / vivsim wall time per simulated second).",
        f"Measured {time.strftime('%Y-%m-%d %H:%M')} on {os.cpu_count()} cores.",
    ])
    args.out.write_text(text + "\n", encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
