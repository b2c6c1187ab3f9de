"""`make bench`: every benchmark, results written to results/benchmarks/RESULTS.md.

    python benchmarks/run_all.py [--quick] [--skip-sweep] [--only SECTION,...]
        [--out-dir results/benchmarks] [--history results/benchmarks/history.csv]

Sections (--only takes their names): the machine; navier-stokes, the solver
(bench_navier_stokes.py bench: cells, dt, cell-updates/s, wall s per simulated s,
cold-cache compile, warm start-up, peak memory); roofline, the step's (roofline.py);
cost-growth over 11k-406k cells and the peak memory of a run (cost_growth.py); threads,
ms per step on 1, 2, ... threads and two runs sharing the machine (bench_threads.py, also
written to THREADS.md); fair, vivsim against OpenFOAM in developed flow on the same cores
(openfoam_fair.py, also written to FAIR.md; skipped where OpenFOAM is not installed);
from-rest, the first milestone's side-by-side (validation/openfoam/compare.py); wake, the
wake-oscillator model (bench_wake.py); env, the Gymnasium environment's throughput on
the Navier-Stokes model, 1 and 2 environments in parallel (bench_env.py); coupled, one
200 s free-vibration run on the default grid and the Ur 3..9 sweep with --jobs 2
(bench_coupled.py).
Setup, warm-up (compilation) and run time are reported separately. Each benchmark runs in
a child process of its own.

The headline figures of every benchmark (benchmarks/harness.py `figure`) are appended to
the history file, one row per figure: date, commit, host_cpu, figure, value, unit.

--quick passes --quick to every benchmark (seconds each, numbers meaningless) and writes
RESULTS.md, THREADS.md, FAIR.md, ENV.md and history.csv into --out-dir or a temporary directory,
never into results/.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys
import tempfile
from pathlib import Path

import harness

HERE = Path(__file__).resolve().parent
NS_RESULTS = harness.RESULTS / "validation" / "NS_RESULTS.md"
SECTIONS = ("navier-stokes", "roofline", "cost-growth", "threads", "fair", "from-rest", "wake",
            "env", "coupled")


class Runner:
    """Runs the benchmarks as children, collecting the figures each records."""

    def __init__(self, figures_file: Path):
        self.figures_file = figures_file

    def __call__(self, cmd: list[str], timeout: float) -> str:
        """The command's output (for RESULTS.md); says on stderr when it starts and ends."""
        env = harness.child_env(**{harness.FIGURES_ENV: str(self.figures_file)})
        res = harness.run_child(cmd, timeout, env=env, log=True)
        if res.timed_out:
            return f"(timed out after {timeout:.0f} s: {' '.join(cmd)})\n"
        out = res.stdout.strip()
        if res.returncode != 0:
            out += f"\n(exit {res.returncode}) {res.stderr.strip()[-2000:]}"
        return out + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    ap.add_argument("--skip-sweep", action="store_true", help="no 13-point sweep")
    ap.add_argument("--only", default=",".join(SECTIONS),
                    help=f"comma-separated sections, of {', '.join(SECTIONS)} (default all)")
    ap.add_argument("--out-dir", type=Path, default=None,
                    help="RESULTS.md, THREADS.md, FAIR.md (default results/benchmarks)")
    ap.add_argument("--history", type=Path, default=None,
                    help="the figures' history CSV (default OUT_DIR/history.csv)")
    args = ap.parse_args(argv)
    only = [s.strip() for s in args.only.split(",") if s.strip()]
    unknown = sorted(set(only) - set(SECTIONS))
    if unknown:
        ap.error(f"--only: unknown section(s) {', '.join(unknown)}; of {', '.join(SECTIONS)}")
    q = args.quick
    if q and args.history and harness._under_results(args.history):
        ap.error(f"--quick appends nothing under {harness.RESULTS}: --history {args.history}")
    out_dir = harness.output_dir(args.out_dir, harness.RESULTS / "benchmarks", q, "bench")
    history = args.history or out_dir / "history.csv"
    date = datetime.datetime.now().isoformat(timespec="seconds")
    py = sys.executable
    quick = ["--quick"] if q else []
    timeout = 300 if q else None
    with tempfile.TemporaryDirectory() as tmp:
        run = Runner(Path(tmp) / "figures.jsonl")
        parts = [
            "# vivsim benchmarks\n",
            "Produced by `make bench` (`python benchmarks/run_all.py"
            + (" --quick" if q else "") + "`).\n",
            "## Machine\n",
            harness.host_markdown(date),
        ]
        if "navier-stokes" in only:
            ns = [py, "benchmarks/bench_navier_stokes.py", "bench", *quick]
            parts += [
                "\n## Navier-Stokes solver, default grid (one core)\n",
                f"`{' '.join(ns[1:])}`\n\n```\n",
                run(ns, timeout or 1800),
                "```\n",
            ]
        if "roofline" in only:
            roof = [py, "benchmarks/roofline.py", *quick]
            parts += [
                "\n## Roofline of the step (one core)\n",
                f"`{' '.join(roof[1:])}`\n\n",
                run(roof, timeout or 1800),
            ]
        if "cost-growth" in only:
            growth = [py, "benchmarks/cost_growth.py", *quick]
            parts += [
                "\n## Cost growth with the grid, and peak memory\n",
                f"`{' '.join(growth[1:])}`\n\n",
                run(growth, timeout or 3600),
            ]
        if "threads" in only:
            threads = [py, "benchmarks/bench_threads.py", *quick]
            one_run = run(threads, timeout or 1800)
            two_runs = run(threads + ["--pair"], timeout or 1800)
            by_size = run(threads + ["--sweep"], timeout or 1800)
            pair_text = "\nTwo runs sharing the machine (the waiting policy's cost, `--pair`):\n\n"
            size_text = "\nAgainst the grid's size (`--sweep`):\n\n"
            title = "Threads in one run (`fluid.threads`, `--threads`), default grid"
            parts += [f"\n## {title}\n", f"`{' '.join(threads[1:])}`\n\n", one_run, pair_text,
                      two_runs, size_text, by_size]  # fmt: skip
            harness.write_atomic(out_dir / "THREADS.md", (
                f"# {title}\n\nFrom `make bench` on {date[:16].replace('T', ' ')} "
                f"(`{' '.join(threads[1:])}`, `--pair` and `--sweep`)\n\n" + one_run + pair_text
                + two_runs + size_text + by_size))
        if "fair" in only:
            fair = [py, "benchmarks/openfoam_fair.py", *quick, "--out", str(out_dir / "FAIR.md")]
            parts += [
                "\n## Side by side with OpenFOAM, developed flow, same cores (the fair way)\n",
                f"`{' '.join(fair[1:-2])}` (also written to `{harness.shown(fair[-1])}`)\n\n",
                run(fair, timeout or 3600),
            ]
        if "from-rest" in only:
            of = [py, "validation/openfoam/compare.py", *(quick or ["--end", "5"])]
            parts += [
                "\n## Side by side with OpenFOAM from rest (same flow, one core each; the first "
                "milestone's measurement, kept for comparison)\n",
                f"`{' '.join(of[1:])}`\n\n```\n",
                run(of, timeout or 3600),
                "```\n",
            ]
        if "wake" in only:
            parts += [
                "\n## Wake oscillator and the structure/controller loop\n",
                run([py, "benchmarks/bench_wake.py", *quick], timeout or 600),
            ]
        if "env" in only:
            env = [py, "benchmarks/bench_env.py", *quick, "--out", str(out_dir / "ENV.md")]
            parts += [
                "\n## Gymnasium environment on the Navier-Stokes model (decisions per second)\n",
                f"`{' '.join(env[1:-2])}` (also written to `{harness.shown(env[-1])}`)\n\n",
                run(env, timeout or 3600),
            ]
        if "coupled" in only:
            coupled = [py, "benchmarks/bench_coupled.py", *quick]
            if args.skip_sweep:
                coupled.append("--skip-sweep")
            if q:
                coupled += ["--out", str(out_dir / "bench")]
            parts += ["\n## Coupled fluid-structure runs\n", run(coupled, timeout or 6 * 3600)]
        figures = harness.read_figures(run.figures_file)
    rows = harness.append_history(history, figures, date=date)
    parts += ["\n## Headline figures\n",
              f"Appended to `{harness.shown(history)}` ({rows} rows; commit "
              f"{harness.git_commit()}).\n\n| figure | value | unit |\n| --- | --- | --- |\n",
              *(f"| {f['figure']} | {f['value']:.4g} | {f['unit']} |\n" for f in figures)]
    if NS_RESULTS.exists() and not q:
        parts += ["\n---\n\n", NS_RESULTS.read_text()]
    text = "".join(parts)
    harness.write_atomic(out_dir / "RESULTS.md", text)
    print(text)
    print(f"wrote {harness.shown(out_dir / 'RESULTS.md')}; {rows} figures appended to "
          f"{harness.shown(history)}", file=sys.stderr)


if __name__ == "__main__":
    os.chdir(harness.ROOT)
    main()
