"""A memory roofline of the Navier-Stokes step (issue 13): how near the machine's limit?

    python benchmarks/roofline.py [--n-theta 256 --n-r 176] [--steps 200] [--quick]

1. The machine's bandwidth, one core: a STREAM triad a = b + s c (Numba, one thread),
   counted as STREAM does (24 bytes per element), best of 5 passes, at two sizes:
   - DRAM: 3 arrays of 50 M doubles (1.2 GB, beyond any cache of this machine);
   - in-cache: 3 arrays of the default grid's size (45k doubles, 1.1 MB), the size the
     step's kernels stream over.
2. The step (one thread, or --threads N; from rest + 50 steps), timed whole, and each of
   its kernels timed apart on the arguments of a step (ns_step.projection_step calls them
   from compiled code, so they cannot be timed inside it): wall ms and share, and the
   bytes each must move: every array it reads or writes counted once (arguments, result
   and, for the solvers, their stored factors). A lower bound on the traffic, so the
   achieved bandwidth below is a lower bound too.
3. The achieved fraction of each limit per kernel and for the whole step.

--quick: the tiny grid, 10 steps, one pass of a 1 M-element "DRAM" triad (it is not).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import harness
import numpy as np
from numba import njit


@njit(cache=True)
def triad(a, b, c, s):
    for i in range(a.size):
        a[i] = b[i] + s * c[i]


def stream_bandwidth(n: int, passes: int = 5, elements: float = 2e7) -> float:
    """Best triad bandwidth (bytes/s) over `passes` blocks of ~`elements` elements (each
    >= 0.2 s at the default)."""
    b, c = np.random.default_rng(0).random(n), np.random.default_rng(1).random(n)
    a = np.empty(n)
    reps = max(1, int(elements // n))
    best = harness.best_of(lambda: triad(a, b, c, 3.0), reps, passes)
    return 24.0 * n / best


def _nbytes(*values) -> int:
    total = 0
    for v in values:
        if isinstance(v, np.ndarray):
            total += v.nbytes
        elif isinstance(v, (tuple, list)):
            total += _nbytes(*v)
    return total


def _kernel_calls(args):
    """{name: call} of every kernel of `ns_step.projection_step`, on that call's arguments
    (fresh outputs: the fields it was given are not changed)."""
    from vivsim.fluid.navier_stokes import convection as conv
    from vivsim.fluid.navier_stokes import poisson
    from vivsim.fluid.navier_stokes import predictor as pred
    from vivsim.fluid.navier_stokes import projection as proj

    fields, boundary, mv, geometry, laps, solvers, scalars, quick, threads, source, work, out = args
    ur, ut, p, hr_prev, ht_prev = fields
    nu, c1, c2, dt, a = scalars
    r_f, r_c, r_m, dr, delta, dth = geometry
    nr, n = ut.shape
    hr, ht = np.zeros_like(ur), np.empty_like(ut)
    padded = (conv.pad_theta_into(ur, work[0]), conv.pad_theta_into(ut, work[1]))
    velocity = tuple(conv.pad_theta_1d(v) for v in mv)
    rhs_r, rhs_t, new_r, new_t = (np.empty((m, n)) for m in (nr - 1, nr, nr - 1, nr))
    div, phi, p_new = np.empty((nr, n)), np.empty((nr, n)), np.empty((nr, n))
    return {
        "padded_with_cfl_rate (CFL maximum + periodic copies)": lambda: (
            conv.padded_with_cfl_rate(ur, ut, mv[0], mv[1], dr, r_c, dth, work[0], work[1])),
        "momentum_terms (explicit convection + viscous coupling)": lambda: conv.momentum_terms(
            padded, boundary[:2], velocity, geometry, nu, quick, hr, ht),
        "predictor_rhs (u_r and u_theta)": lambda: pred.predictor_rhs(
            (ur, ut), (hr, hr_prev, ht, ht_prev), p, c1, c2, dt, a, laps[:4], laps[4:],
            (delta, r_c, dth), boundary, rhs_r, rhs_t),
        "viscous solves (solve_two: u_r, u_theta)": lambda: poisson.solve_two(
            (rhs_r, *solvers[0:3], work[6]), (rhs_t, *solvers[3:6], work[7]), new_r, new_t),
        "divergence": lambda: proj.divergence(ur, ut, r_f, r_c, dr, dth, div),
        "poisson solve": lambda: poisson.fourier_tridiagonal_solve_into(
            div, *solvers[6:9], True, threads, work[8], phi),
        "project_with_pressure (projection, p + phi)": lambda: proj.project_with_pressure(
            new_r, new_t, phi, delta, r_c, dth, 0.0, p, p_new),
    }


def _bytes_moved(name: str, args) -> int:
    """Every array the kernel reads or writes, once (its factors included for the solves)."""
    fields, boundary, mv, geometry, laps, solvers = args[:6]
    ur, ut, p, hr_prev, ht_prev = fields
    field = ut.nbytes
    table = {"padded_with_cfl_rate (CFL maximum + periodic copies)": 4 * field,
             "momentum_terms (explicit convection + viscous coupling)": 4 * field,
             "predictor_rhs (u_r and u_theta)": 9 * field,
             "viscous solves (solve_two: u_r, u_theta)": 4 * field + _nbytes(*solvers[:6]),
             "divergence": 3 * field, "poisson solve": 2 * field + _nbytes(*solvers[6:]),
             "project_with_pressure (projection, p + phi)": 7 * field}  # fmt: skip
    return table[name]


def profile(n_theta: int, n_r: int, steps: int, threads: int = 1, passes: int = 5,
            warmup: int = 50) -> tuple[dict, dict, float, int]:
    """(ms per step per kernel, bytes per step per kernel, ms per whole step, cells).

    The whole step is timed over `steps` steps of a developing flow (from rest + 50 steps);
    each kernel apart, on the arguments of the last of them, best of `passes` blocks."""
    import numba

    import vivsim.fluid.navier_stokes.model as ns
    from vivsim.body.base import BodyMotion

    model = ns.NavierStokes(150, n_theta=n_theta, n_r=n_r, threads=threads)
    dt = model.stable_dt()
    model.set_time_step(dt)
    for n in range(warmup):  # compile, and past the impulsive start
        model.advance(n * dt, dt, BodyMotion())
    t0 = time.perf_counter()
    for n in range(steps):
        model.advance((warmup + n) * dt, dt, BodyMotion())
    total = (time.perf_counter() - t0) / steps
    captured = []
    step = ns.projection_step
    ns.projection_step = lambda *a: captured.append(a) or step(*a)
    try:
        model.advance(0.0, dt, BodyMotion())
    finally:
        ns.projection_step = step
    before = numba.get_num_threads()
    numba.set_num_threads(model.threads)
    try:
        calls = _kernel_calls(captured[0])
        n = max(min(20, steps), steps // 4)
        ms = {k: 1e3 * harness.best_of(call, n, passes) for k, call in calls.items()}
    finally:
        numba.set_num_threads(before)
    moved = {k: _bytes_moved(k, captured[0]) for k in ms}
    return ms, moved, 1e3 * total, model.mesh.cells


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n-theta", type=int, default=256)
    ap.add_argument("--n-r", type=int, default=176)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--threads", type=int, default=1, help="the step's threads (the triad: 1)")
    ap.add_argument("--quick", action="store_true", help="tiny grid, 10 steps, 1 pass")
    a = ap.parse_args(argv)
    passes, dram_n, warmup = 5, 50_000_000, 50
    if a.quick:
        a.n_theta, a.n_r = harness.QUICK_GRID["n_theta"], harness.QUICK_GRID["n_r"]
        a.steps, passes, dram_n, warmup = 10, 1, 1_000_000, 5
    ms, moved, total_ms, cells = profile(a.n_theta, a.n_r, a.steps, a.threads, passes, warmup)
    dram = stream_bandwidth(dram_n, passes, 2e7 if not a.quick else 2e6)
    cache = stream_bandwidth(cells, passes, 2e7 if not a.quick else 2e6)
    print(f"STREAM triad, one core: DRAM {dram / 1e9:.1f} GB/s (3 x {8 * dram_n / 1e6:.0f} MB"
          f"{', --quick: not beyond the caches' if a.quick else ''}); in-cache "
          f"{cache / 1e9:.1f} GB/s (3 x {8 * cells / 1e6:.2f} MB, the grid's array size)\n")
    print(f"grid {a.n_theta} x {a.n_r} = {cells} cells; {total_ms:.2f} ms per step "
          f"({a.steps} steps, {a.threads} thread{'s' if a.threads > 1 else ''})\n")
    print("| kernel | ms/step | share | bytes/cell/step (lower bound) | GB/s | of DRAM "
          "| of in-cache |")
    print("|---|---|---|---|---|---|---|")
    rows = sorted(ms, key=ms.get, reverse=True)
    other_ms = total_ms - sum(ms.values())
    for k in rows:
        bw = moved[k] / (ms[k] / 1e3)
        print(f"| {k} | {ms[k]:.3f} | {100 * ms[k] / total_ms:.1f} % | {moved[k] / cells:.0f} | "
              f"{bw / 1e9:.2f} | {100 * bw / dram:.0f} % | {100 * bw / cache:.0f} % |")
    print(f"| rest of the step (Python between kernels; the kernels timed apart run warm in "
          f"cache, in the step they do not) | "
          f"{other_ms:.3f} | "
          f"{100 * other_ms / total_ms:.1f} % | - | - | - | - |")
    whole = sum(moved.values()) / (total_ms / 1e3)
    print(f"| **whole step** | {total_ms:.3f} | 100 % | {sum(moved.values()) / cells:.0f} | "
          f"{whole / 1e9:.2f} | {100 * whole / dram:.0f} % | {100 * whole / cache:.0f} % |")
    harness.figure("triad_dram", dram / 1e9, "GB/s")
    harness.figure("triad_in_cache", cache / 1e9, "GB/s")
    harness.figure("roofline_step_ms", total_ms, "ms")
    harness.figure("roofline_step_of_dram", 100 * whole / dram, "%")
    working = model_bytes(a.n_theta, a.n_r)
    caches = cache_sizes()
    l2, l3 = caches.get(2, 0), caches.get(3, 0)
    print(f"\nWorking set: {working / 1e6:.1f} MB (the model's arrays: fields, history, "
          f"solver factors); caches per sysfs: L2 {l2 / 1e6:.1f} MB, L3 {l3 / 1e6:.0f} MB. "
          + ("It fits in L3, so DRAM bandwidth is not this step's limit and the in-cache "
             "triad is the relevant roof." if working < l3 else
             "It exceeds L3: DRAM is the relevant roof."))


def model_bytes(n_theta: int, n_r: int) -> int:
    """Bytes of every array a NavierStokes model holds (its steady working set)."""
    from vivsim.body.base import BodyMotion
    from vivsim.fluid.navier_stokes.model import NavierStokes

    model = NavierStokes(150, n_theta=n_theta, n_r=n_r, threads=1)
    model.advance(0.0, model.stable_dt(), BodyMotion())
    seen, total = set(), 0

    def walk(v, depth=0):
        nonlocal total
        if isinstance(v, np.ndarray) and id(v) not in seen:
            seen.add(id(v))
            total += v.nbytes
        elif isinstance(v, (tuple, list)) and depth < 6:
            for x in v:
                walk(x, depth + 1)
        elif isinstance(v, dict) and depth < 6:
            for x in v.values():
                walk(x, depth + 1)
        elif hasattr(v, "__dict__") and depth < 6 and not isinstance(v, type):
            for x in vars(v).values():
                walk(x, depth + 1)

    walk(model)
    return total


def cache_sizes() -> dict[int, int]:
    """Data/unified cache size (bytes) per level, from /sys (empty where unreadable)."""
    out = {}
    for index in Path("/sys/devices/system/cpu/cpu0/cache").glob("index*"):
        try:
            if (index / "type").read_text().strip() == "Instruction":
                continue
            size = (index / "size").read_text().strip()
            level = int((index / "level").read_text())
        except OSError:
            continue
        scale = {"K": 1024, "M": 1024**2}.get(size[-1], 1)
        out[level] = int(size.rstrip("KM")) * scale
    return out


if __name__ == "__main__":
    main()
