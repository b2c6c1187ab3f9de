"""The side-by-side the fair way (issue 13): developed flow, both pinned to the same cores.

    python benchmarks/openfoam_fair.py [--core 0] [--of-ends 1,4] [--vivsim-ends 10,30]
        [--two-cores 0,1] [--repeats 3] [--out results/benchmarks/FAIR.md] [--quick]

The fixed cylinder at Re 150 on this machine. Each code is run twice from rest, for two
lengths, pinned to the same core set (`taskset -c`, each run a fresh process): one core
(vivsim on one thread, OpenFOAM serial), then two (vivsim on two threads, OpenFOAM on
two MPI ranks, `decomposePar` with the case's simple 2 x 1 split, decomposition excluded
from the time; `--two-cores ''` skips it); the cost of developed flow is the difference
of the two wall times over the difference of the two lengths, so start-up, meshing,
compilation and the impulsive start cancel. vivsim runs the whole coupled loop of a
scenario with `sample_every: 0.02` (the output cadence of the issue), OpenFOAM its
reference case (43,800 cells, dt = 0.008, `validation/openfoam/fixedRe150/`). The
accuracy columns are each code's values against Qu et al. (2013) from
vivsim/data/reference.yaml: vivsim's from the report's default-grid run
(results/runs/fixed-re150.h5), OpenFOAM's from its reference case's 200 s run
(reference.yaml `openfoam.re150`, measured on this machine kind).

The host's speed drifts by tens of per cent within minutes, and drift only ever adds
time, so the measurement is repeated `--repeats` times per core set, vivsim's pair of
runs and OpenFOAM's taking turns. A code's headline cost is the difference of each
run length's fastest wall time (each least disturbed, as timeit takes a minimum; the
fastest of the rounds' differences would be biased low, since a disturbed short run
shrinks its round's difference); the headline ratio is of those, and the median of the
rounds' own ratios is given beside it.

Without OpenFOAM the whole comparison is skipped (exit 0). --quick: vivsim alone on the
tiny grid, 0.2 and 0.4 s in one pinned child, one core, one round (OpenFOAM too where it
is installed: 0.02 and 0.04 s); FAIR.md written into --out or a temporary directory.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import harness

CASE = harness.ROOT / "validation" / "openfoam" / "fixedRe150"
SCENARIO = """name: fair-fixed
flow: {reynolds: 150}
fluid: {model: navier-stokes, threads: THREADS, grid: GRID}
structure: {dof: []}
time: {end: END, sample_every: 0.02}
output: {fields_every: 0, checkpoint_every: 0}
"""
DEFAULT_GRID = "{n_theta: 256, n_r: 176, r_outer: 40.0}"


def openfoam_wall(end: float, cores: list[int]) -> float:
    """Wall seconds of pimpleFoam alone (meshing and decomposition excluded) for `end`
    simulated seconds, on `cores` (MPI ranks where several)."""
    return harness.run_openfoam_case(CASE, end, cores)["wall_s"]


def vivsim_walls(ends: list[float], cores: list[int], quick: bool = False) -> list[tuple]:
    """[(wall seconds of Simulation.run, dt, cells)] for each of `ends` simulated seconds
    on `cores`, one thread per core, in a fresh process per end started by `taskset -c`
    like OpenFOAM's: numba sizes its thread pool from the affinity at import and its
    threads keep the affinity they were started with, so the core sets cannot share one
    process. --quick: every end in one process."""
    groups = [ends] if quick else [[e] for e in ends]
    out = []
    for group in groups:
        cmd = [sys.executable, __file__, "--child", ",".join(map(repr, map(float, group))),
               str(len(cores))] + (["--quick"] if quick else [])  # fmt: skip
        for wall, dt, threads, cells in harness.child_json(cmd, cores=cores):
            if threads != len(cores):
                raise RuntimeError(f"vivsim ran {threads} threads on {len(cores)} cores")
            out.append((wall, dt, cells))
    return out


def _child(ends: list[float], threads: int, quick: bool) -> None:
    from vivsim.scenario import load_text
    from vivsim.simulation.loop import Simulation

    grid = json.dumps(harness.QUICK_GRID) if quick else DEFAULT_GRID
    rows = []
    for end in ([0.1] if quick else []) + ends:  # --quick: the kernels loaded untimed first
        text = (SCENARIO.replace("END", repr(end)).replace("THREADS", str(threads))
                .replace("GRID", grid))  # fmt: skip
        sim = Simulation(load_text(text))
        wall, _ = harness.timed(sim.run)
        rows.append([wall, sim.dt, sim.fluid.threads, sim.fluid.mesh.cells])
    print(json.dumps(rows[1:] if quick else rows))


class Costs:
    """A code's wall s per simulated s from its rounds' (short, long) wall times.

    `best` takes each length's least-disturbed wall time (drift only ever adds time), then
    their difference: the best of the rounds' differences would be biased low, since a
    disturbed short run shrinks its round's difference. `rounds` are each round's own."""

    def __init__(self, walls: list[tuple[float, float]], ends: list[float]):
        span = ends[1] - ends[0]
        self.rounds = [(w1 - w0) / span for w0, w1 in walls]
        self.best = ((min(w[1] for w in walls) - min(w[0] for w in walls)) / span
                     if walls else float("nan"))  # fmt: skip

    def __bool__(self) -> bool:
        return bool(self.rounds)


def _cost(c: Costs, digits: int) -> str:
    """The best estimate, the median of the rounds in brackets where there are several."""
    best = f"{c.best:.{digits}f}"
    if len(c.rounds) == 1:
        return best
    return f"{best} ({harness.best_median(c.rounds)[1]:.{digits}f})"


def accuracy() -> dict:
    from vivsim.common.reference import load_reference
    from vivsim.output.result_file import Result

    ref = load_reference()
    lit = {k: 0.5 * sum(v) for k, v in ref["fixed"]["re150"].items()}
    out = {"literature": lit, "openfoam": ref["openfoam"]["re150"]}
    path = harness.RESULTS / "runs" / "fixed-re150.h5"
    if path.exists():
        s = Result(path).summary
        out["vivsim"] = {k: float(s[k]) for k in ("cd_mean", "cl_amplitude", "strouhal")}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--core", type=int, default=0)
    ap.add_argument("--of-ends", default=None, help="default 1,4 (--quick 0.02,0.04)")
    ap.add_argument("--vivsim-ends", default=None, help="default 10,30 (--quick 0.2,0.4)")
    ap.add_argument("--two-cores", default=None,
                    help="the 2-core set ('' to skip; default 0,1, --quick '')")
    ap.add_argument("--repeats", type=int, default=None,
                    help="rounds per core set (>= 1; default 3, --quick 1)")
    ap.add_argument("--out", type=Path, default=None, help="default results/benchmarks/FAIR.md")
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    ap.add_argument("--child", nargs=2, metavar=("ENDS", "THREADS"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        _child([float(e) for e in args.child[0].split(",")], int(args.child[1]), args.quick)
        return 0
    q = args.quick
    v_ends = [float(x) for x in (args.vivsim_ends or ("0.2,0.4" if q else "10,30")).split(",")]
    o_ends = [float(x) for x in (args.of_ends or ("0.02,0.04" if q else "1,4")).split(",")]
    two = args.two_cores if args.two_cores is not None else ("" if q else "0,1")
    repeats = max(1, args.repeats if args.repeats is not None else (1 if q else 3))
    have_openfoam = harness.openfoam_available(CASE)
    if not have_openfoam and not q:
        print("OpenFOAM (pimpleFoam) is not installed: `apt-get install openfoam`; skipped.")
        return 0
    out = harness.output_file(args.out, harness.RESULTS / "benchmarks" / "FAIR.md", q)
    core_sets = [[args.core]] + ([[int(c) for c in two.split(",")]] if two else [])
    rows = []
    if not q:
        vivsim_walls([1.0], core_sets[0])  # compile the kernels into Numba's cache untimed
    for cores in core_sets:
        v_walls, o_walls = [], []
        for _ in range(repeats):  # the two codes take turns
            (v0, dt, cells), (v1, _, _) = vivsim_walls(v_ends, cores, q)
            v_walls.append((v0, v1))
            if have_openfoam:
                o_walls.append(tuple(openfoam_wall(e, cores) for e in o_ends))
        rows.append((cores, dt, cells, Costs(v_walls, v_ends), Costs(o_walls, o_ends)))
    if not have_openfoam:
        print("OpenFOAM (pimpleFoam) is not installed: the OpenFOAM side was skipped.")
    acc = accuracy()

    def cells_of(code):
        if code not in acc:
            return "n/a | n/a | n/a"
        a, lit = acc[code], acc["literature"]
        return " | ".join(f"{a[k]:.4g} ({100 * (a[k] - lit[k]) / lit[k]:+.1f} %)"
                          for k in ("cd_mean", "cl_amplitude", "strouhal"))  # fmt: skip

    def plural(n, word):
        return f"{n} {word}{'s' if n > 1 else ''}"

    lit = acc["literature"]
    table = []
    for cores, dt, cells, v, o in rows:
        n = len(cores)
        table.append(f"| {n} | vivsim ({'tiny grid, --quick' if q else 'default grid'}, "
                     f"{plural(n, 'thread')}) | {cells:,} | {dt:.4g} | {_cost(v, 3)} | "
                     f"{cells_of('vivsim')} |")
        table.append(f"| {n} | OpenFOAM pimpleFoam v1912 ({plural(n, 'rank')}) | 43,800 | "
                     f"0.008 | {_cost(o, 2) if o else 'skipped (not installed)'} | "
                     f"{cells_of('openfoam')} |")
    ratios = [f"Ratio on {plural(len(cores), 'core')}: **{o.best / v.best:.1f}x** (OpenFOAM / "
              "vivsim wall time per simulated second, best estimates); the rounds' ratios "
              f"{', '.join(f'{a / b:.1f}' for a, b in zip(o.rounds, v.rounds))}x, median "
              f"{statistics.median(a / b for a, b in zip(o.rounds, v.rounds)):.1f}x."
              for cores, _, _, v, o in rows if o]  # fmt: skip
    text = "\n".join([
        "# vivsim against OpenFOAM, developed flow, same cores "
        "(`python benchmarks/openfoam_fair.py" + (" --quick" if q else "") + "`)", "",
        "Fixed cylinder, Re 150, both pinned to the same cores (one, then two); cost = "
        f"difference of two run lengths (vivsim {v_ends[0]:g} and {v_ends[1]:g} s with "
        f"sample_every 0.02; OpenFOAM {o_ends[0]:g} and {o_ends[1]:g} s), so start-up, "
        "meshing, decomposition and compilation cancel. The accuracy columns do not depend "
        "on the core count (vivsim is bit-identical on any thread count). Accuracy against "
        "the middle of Qu et al. (2013)'s bands "
        f"(C_D {lit['cd_mean']:.4g}, C_L amplitude {lit['cl_amplitude']:.4g}, St "
        f"{lit['strouhal']:.4g}).", "",
        f"Each cost is the difference of each run length's fastest of {repeats} rounds "
        "(the median of the rounds' own differences in brackets); the rounds alternate the "
        "two codes.", "",
        "| cores | code | cells | dt (s) | wall s per simulated s | mean C_D | C_L amplitude "
        "| St |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
        *table, "", *ratios,
        f"Measured {time.strftime('%Y-%m-%d %H:%M')} on {harness.available_cores()} cores "
        f"({harness.cpu_model()}).",
    ])
    harness.write_atomic(out, text + "\n")
    print(text)
    print(f"\nwrote {out}")
    for cores, _, _, v, o in rows:
        harness.figure(f"fair_vivsim_{len(cores)}core_wall_per_sim_s", v.best, "s/s")
        if o:
            harness.figure(f"fair_openfoam_{len(cores)}core_wall_per_sim_s", o.best, "s/s")
            harness.figure(f"fair_ratio_{len(cores)}core", o.best / v.best, "x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
