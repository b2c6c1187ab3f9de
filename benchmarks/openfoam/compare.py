"""Side-by-side speed of OpenFOAM (pimpleFoam) and vivsim on the same flow.

    python benchmarks/openfoam/compare.py [--end 5] [--n-theta 256 --n-r 176]

Fixed cylinder at Re = 150 from rest for `--end` simulated seconds, one core each, one
after the other: the OpenFOAM case in fixedRe150/ (a copy of the project's reference case,
43,800 cells, dt = 0.008, endTime overridden) and vivsim's Navier-Stokes model on its
default grid. Prints wall seconds per simulated second of both and their ratio; meshing
and Numba compilation are excluded (reported separately). Without OpenFOAM on the machine
(Debian: `apt-get install openfoam`) it says so and exits 0.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def openfoam_available() -> bool:
    probe = subprocess.run(["bash", "-c", ". ./ofenv.sh; command -v pimpleFoam"],
                           cwd=HERE / "fixedRe150", capture_output=True, text=True)
    return probe.returncode == 0 and bool(probe.stdout.strip())


def run_openfoam(end: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "fixedRe150"
        shutil.copytree(HERE / "fixedRe150", case)
        ctrl = case / "system" / "controlDict"
        text = re.sub(r"endTime\s+[0-9.]+;", f"endTime         {end:g};", ctrl.read_text())
        ctrl.write_text(text)

        def sh(cmd: str) -> float:
            t0 = time.perf_counter()
            subprocess.run(["bash", "-c", f". ./ofenv.sh; {cmd}"], cwd=case, check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
            return time.perf_counter() - t0

        mesh = sh("blockMesh && rm -rf 0 && cp -r 0.orig 0 && setFields")
        wall = sh("pimpleFoam > log.pimpleFoam 2>&1")
    return {"mesh_s": mesh, "wall_s": wall, "wall_per_sim_s": wall / end}


def run_vivsim(end: float, n_theta: int, n_r: int) -> dict:
    sys.path.insert(0, str(ROOT))
    from vivsim.body.base import BodyMotion
    from vivsim.fluid.navier_stokes.model import NavierStokes

    t0 = time.perf_counter()
    model = NavierStokes(150.0, n_theta=n_theta, n_r=n_r)
    dt = model.stable_dt()
    model.advance(0.0, dt, BodyMotion())  # compiles (or loads the Numba cache)
    startup = time.perf_counter() - t0
    steps = int(round(end / dt))
    t1 = time.perf_counter()
    for n in range(1, steps):
        model.advance(n * dt, dt, BodyMotion())
    wall = (time.perf_counter() - t1) * steps / max(steps - 1, 1)
    return {"startup_s": startup, "wall_s": wall, "wall_per_sim_s": wall / end,
            "cells": model.mesh.cells, "dt": dt}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--end", type=float, default=5.0, help="simulated seconds (default 5)")
    ap.add_argument("--n-theta", type=int, default=256)
    ap.add_argument("--n-r", type=int, default=176)
    args = ap.parse_args(argv)
    if not openfoam_available():
        print("OpenFOAM (pimpleFoam) is not installed on this machine: comparison skipped. "
              "Install it with `apt-get install openfoam` (Debian, v1912) and rerun.")
        return 0
    of = run_openfoam(args.end)
    vs = run_vivsim(args.end, args.n_theta, args.n_r)
    print(f"OpenFOAM pimpleFoam: {of['wall_per_sim_s']:.2f} wall s per simulated s "
          f"(43,800 cells, dt 0.008; meshing {of['mesh_s']:.1f} s excluded)")
    print(f"vivsim navier-stokes: {vs['wall_per_sim_s']:.3f} wall s per simulated s "
          f"({vs['cells']} cells, dt {vs['dt']:.5f}; start-up {vs['startup_s']:.1f} s excluded)")
    print(f"speed-up: {of['wall_per_sim_s'] / vs['wall_per_sim_s']:.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
