"""Side-by-side speed of OpenFOAM (pimpleFoam) and vivsim on the same flow.

    python validation/openfoam/compare.py [--end 5] [--n-theta 256 --n-r 176] [--quick]

Fixed cylinder at Re = 150 from rest for `--end` simulated seconds, one core each, one
after the other: the OpenFOAM case in fixedRe150/ (a copy of the project's reference case,
43,800 cells, dt = 0.008, endTime overridden) and vivsim's Navier-Stokes model on its
default grid. Prints wall seconds per simulated second of both and their ratio; meshing
and Numba compilation are excluded (reported separately). Without OpenFOAM on the machine
(Debian: `apt-get install openfoam`) it says so and exits 0. --quick: 0.5 s on the tiny
grid, vivsim's side alone (with or without OpenFOAM), and one line that OpenFOAM's was skipped.
Writes nothing.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "benchmarks"))

import harness  # noqa: E402


def run_vivsim(end: float, n_theta: int, n_r: int, r_outer: float = 40.0) -> dict:
    from vivsim.body.base import BodyMotion
    from vivsim.fluid.navier_stokes.model import NavierStokes

    t0 = time.perf_counter()
    model = NavierStokes(150.0, n_theta=n_theta, n_r=n_r, r_outer=r_outer)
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
    ap.add_argument("--end", type=float, default=None, help="simulated seconds (default 5)")
    ap.add_argument("--n-theta", type=int, default=256)
    ap.add_argument("--n-r", type=int, default=176)
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    args = ap.parse_args(argv)
    r_outer = 40.0
    if args.quick:
        g = harness.QUICK_GRID
        args.n_theta, args.n_r, r_outer = g["n_theta"], g["n_r"], g["r_outer"]
    end = args.end if args.end is not None else (0.5 if args.quick else 5.0)
    # --quick checks vivsim's side only: a run of OpenFOAM's 43,800 cells takes minutes
    have_openfoam = not args.quick and harness.openfoam_available(HERE / "fixedRe150")
    if not have_openfoam and not args.quick:
        print("OpenFOAM (pimpleFoam) is not installed on this machine: comparison skipped. "
              "Install it with `apt-get install openfoam` (Debian, v1912) and rerun.")
        return 0
    of = harness.run_openfoam_case(HERE / "fixedRe150", end) if have_openfoam else None
    vs = run_vivsim(end, args.n_theta, args.n_r, r_outer)
    if of:
        print(f"OpenFOAM pimpleFoam: {of['wall_per_sim_s']:.2f} wall s per simulated s "
              f"(43,800 cells, dt 0.008; meshing {of['mesh_s']:.1f} s excluded)")
    else:
        print("OpenFOAM side was skipped (--quick)." if args.quick else
              "OpenFOAM (pimpleFoam) is not installed: the OpenFOAM side was skipped.")
    print(f"vivsim navier-stokes: {vs['wall_per_sim_s']:.3f} wall s per simulated s "
          f"({vs['cells']} cells, dt {vs['dt']:.5f}; start-up {vs['startup_s']:.1f} s excluded)")
    harness.figure("from_rest_vivsim_wall_per_sim_s", vs["wall_per_sim_s"], "s/s")
    if of:
        ratio = of["wall_per_sim_s"] / vs["wall_per_sim_s"]
        print(f"speed-up: {ratio:.1f}x")
        harness.figure("from_rest_openfoam_wall_per_sim_s", of["wall_per_sim_s"], "s/s")
        harness.figure("from_rest_speedup", ratio, "x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
