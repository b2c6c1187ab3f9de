"""Performance and validation runs of vivsim's Navier-Stokes solver (not a test).

    python benchmarks/bench_navier_stokes.py bench [--n-theta 256 --n-r 176] [--steps 400]
        cells, dt, cell-updates/s, wall s per simulated s, cold-cache Numba compile time,
        warm start-up time, peak memory (one process per measurement, one core)
    python benchmarks/bench_navier_stokes.py fixed --re 150 [--n-theta N --n-r N
        --r-outer R --end T --cfl C --convection quick] --out /tmp/run.npz
        fixed cylinder from rest, Cd/Cl time series saved, then analysed
    python benchmarks/bench_navier_stokes.py analyse /tmp/run.npz [--tstart T]
        mean Cd, lift amplitude, St over whole shedding cycles
    python benchmarks/bench_navier_stokes.py [bench|fixed] --quick [--out DIR]
        the same on the tiny grid, a few steps (fixed: 2 s); no cold-cache compile

Results and the commands that produced them: results/validation/NS_RESULTS.md.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import harness
import numpy as np


def analyse(t, cd, cl, tstart=None):
    """Mean Cd, lift amplitude (mean per-cycle (max - min)/2), St by zero crossings and FFT.

    The window is whole Cl cycles after `tstart` (default: the last 60 % of the record),
    the same rule as the OpenFOAM reference's common/analyse.py.
    """
    t, cd, cl = map(np.asarray, (t, cd, cl))
    if tstart is None:
        tstart = t[0] + 0.4 * (t[-1] - t[0])
    m = t >= tstart
    t, cd, cl = t[m], cd[m], cl[m]
    c = cl - cl.mean()
    idx = np.where((c[:-1] < 0) & (c[1:] >= 0))[0]
    tz = t[idx] - c[idx] * (t[idx + 1] - t[idx]) / (c[idx + 1] - c[idx])
    if len(tz) < 3:
        return {"cycles": max(len(tz) - 1, 0)}
    w = (t >= tz[0]) & (t <= tz[-1])
    amps = [0.5 * (cl[(t >= a) & (t < b)].max() - cl[(t >= a) & (t < b)].min())
            for a, b in zip(tz[:-1], tz[1:])]
    tw, clw = t[w], cl[w] - cl[w].mean()
    dtu = np.diff(tw).mean()
    nfft = 16 * len(clw)
    spec = np.abs(np.fft.rfft(clw * np.hanning(len(clw)), nfft))
    freq = np.fft.rfftfreq(nfft, dtu)
    return {"window": [float(tz[0]), float(tz[-1])], "cycles": len(tz) - 1,
            "cd_mean": float(cd[w].mean()), "cd_amplitude": float(0.5 * np.ptp(cd[w])),
            "cl_amplitude": float(np.mean(amps)), "cl_rms": float(clw.std()),
            "st_zero_crossings": float(1.0 / np.mean(np.diff(tz))),
            "st_fft": float(freq[np.argmax(spec)])}


def run_fixed(args, out: Path) -> None:
    from vivsim.body.base import BodyMotion
    from vivsim.fluid.navier_stokes.model import NavierStokes

    model = NavierStokes(args.re, n_theta=args.n_theta, n_r=args.n_r, r_outer=args.r_outer,
                         cfl=args.cfl, convection=args.convection)
    dt = model.stable_dt()
    steps = int(round(args.end / dt))
    body = BodyMotion()
    t_series, cd, cl, cfl = np.empty(steps), np.empty(steps), np.empty(steps), 0.0
    wall0 = time.perf_counter()
    for n in range(steps):
        f = model.advance(n * dt, dt, body)
        t_series[n], cd[n], cl[n] = (n + 1) * dt, 2.0 * f.fx, 2.0 * f.fy
        cfl = max(cfl, f.cfl)
        if n % 5000 == 0:
            print(f"t = {t_series[n]:8.2f}  Cd = {cd[n]:.4f}  Cl = {cl[n]:+.4f}  "
                  f"CFL = {f.cfl:.3f}  wall {time.perf_counter() - wall0:.0f} s", flush=True)
    wall = time.perf_counter() - wall0
    info = dict(model.settings(), wall_s=wall, wall_per_sim_s=wall / args.end, cfl_max=cfl,
                added_mass=model.added_mass(dt))
    np.savez(out, t=t_series, cd=cd, cl=cl, info=json.dumps(info))
    print(json.dumps(info, indent=1))
    print(f"wrote {out}")
    print(json.dumps(analyse(t_series, cd, cl, args.tstart), indent=1))


def bench_child(kind: str, n_theta: int, n_r: int, steps: int, warmup: int = 50) -> dict:
    """Runs in a fresh process: 'compile' (cold cache) or 'run' (warm cache)."""
    t0 = time.perf_counter()
    from vivsim.body.base import BodyMotion
    from vivsim.fluid.navier_stokes.model import NavierStokes

    model = NavierStokes(150, n_theta=n_theta, n_r=n_r)
    dt = model.stable_dt()
    model.advance(0.0, dt, BodyMotion())
    startup = time.perf_counter() - t0
    out = {"startup_s": startup, "cells": model.mesh.cells, "dt": dt}
    if kind == "run":
        for n in range(warmup):  # past the impulsive start
            model.advance(n * dt, dt, BodyMotion())
        t1 = time.perf_counter()
        for n in range(steps):
            model.advance(n * dt, dt, BodyMotion())
        per_step = (time.perf_counter() - t1) / steps
        out.update(step_ms=1e3 * per_step, cell_updates_per_s=model.mesh.cells / per_step,
                   wall_per_sim_s=per_step / dt)
    out["peak_rss_mb"] = harness.peak_rss_mb()
    return out


def child_cmd(n_theta: int, n_r: int, steps: int, kind: str = "run", warmup: int = 50) -> list:
    """The command of one measurement in a fresh process (cost_growth.py uses it too)."""
    return [sys.executable, __file__, "child", "--n-theta", str(n_theta), "--n-r", str(n_r),
            "--steps", str(steps), "--kind", kind, "--warmup", str(warmup)]  # fmt: skip


def bench(args) -> None:
    """One core (NUMBA_NUM_THREADS=1); a cold-cache compile (skipped with --quick), then a
    warm-cache run, each in a fresh process."""
    cmd = child_cmd(args.n_theta, args.n_r, args.steps, warmup=args.warmup)
    with tempfile.TemporaryDirectory() as cache:
        cold = None
        if not args.quick:
            compile_cmd = child_cmd(args.n_theta, args.n_r, args.steps, "compile")
            cold = harness.child_json(compile_cmd, threads=1,
                                      env=harness.child_env(1, NUMBA_CACHE_DIR=cache))
        warm = harness.child_json(cmd, threads=1, env=harness.child_env(
            1, **({} if args.quick else {"NUMBA_CACHE_DIR": cache})))
    print(f"grid {args.n_theta} x {args.n_r} = {warm['cells']} cells, dt = {warm['dt']:.5f}")
    print((f"cold-cache start-up (Numba compile) {cold['startup_s']:.1f} s; " if cold else
           "cold-cache start-up skipped (--quick: the existing cache); ")
          + f"warm-cache start-up {warm['startup_s']:.2f} s")
    print(f"{warm['step_ms']:.2f} ms/step, "
          f"{warm['cell_updates_per_s'] / 1e6:.1f} M cell-updates/s, "
          f"{warm['wall_per_sim_s']:.3f} wall s per simulated s; "
          f"peak RSS {warm['peak_rss_mb']:.0f} MB")
    print(f"vs OpenFOAM pimpleFoam (11.6-15 wall s per simulated s, reference README): "
          f"{11.6 / warm['wall_per_sim_s']:.0f}-{15 / warm['wall_per_sim_s']:.0f}x faster")
    harness.figure("ns_step_ms", warm["step_ms"], "ms")
    harness.figure("ns_cell_updates_per_s", warm["cell_updates_per_s"] / 1e6, "M/s")
    harness.figure("ns_wall_per_sim_s", warm["wall_per_sim_s"], "s/s")
    harness.figure("ns_warm_startup_s", warm["startup_s"], "s")
    harness.figure("ns_peak_rss", warm["peak_rss_mb"], "MB")
    if cold:
        harness.figure("ns_cold_compile_s", cold["startup_s"], "s")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("mode", nargs="?", default="bench", choices=["bench", "fixed", "analyse",
                                                                  "child"])
    ap.add_argument("file", nargs="?")
    ap.add_argument("--re", type=float, default=150.0)
    ap.add_argument("--n-theta", type=int, default=256)
    ap.add_argument("--n-r", type=int, default=176)
    ap.add_argument("--r-outer", type=float, default=40.0)
    ap.add_argument("--cfl", type=float, default=0.5)
    ap.add_argument("--convection", default="quick")
    ap.add_argument("--end", type=float, default=200.0)
    ap.add_argument("--tstart", type=float, default=None)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--warmup", type=int, default=50)
    ap.add_argument("--kind", default="run")
    ap.add_argument("--out", type=Path, default=None,
                    help="fixed: the .npz (default /tmp/ns_run.npz; --quick: a directory)")
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    args = ap.parse_args(argv)
    if args.quick:
        grid = harness.QUICK_GRID
        args.n_theta, args.n_r, args.r_outer = grid["n_theta"], grid["n_r"], grid["r_outer"]
        args.steps, args.warmup, args.end = 5, 5, 2.0
    if args.mode == "bench":
        bench(args)
    elif args.mode == "fixed":
        if args.quick:
            args.out = harness.output_dir(args.out, Path("/tmp"), True, "ns-fixed") / "run.npz"
        run_fixed(args, args.out or Path("/tmp/ns_run.npz"))
    elif args.mode == "analyse":
        d = np.load(args.file)
        print(d["info"])
        print(json.dumps(analyse(d["t"], d["cd"], d["cl"], args.tstart), indent=1))
    else:
        print(json.dumps(bench_child(args.kind, args.n_theta, args.n_r, args.steps,
                                     args.warmup)))


if __name__ == "__main__":
    main()
