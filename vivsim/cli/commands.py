"""The `vivsim` command line (Typer): run, validate, plot, animate, sweep, report, init,
scenarios.

The CLI only builds things, attaches progress and maps exceptions to exit codes:
0 success; 2 bad scenario or arguments (one line, no traceback); 1 a failed run
(divergence, unwritable output); 130 interrupted (a checkpoint was written).
A SCENARIO argument is a YAML path or the name of a packaged scenario (`vivsim scenarios`).
Shared pieces (error handling, `--set`, JSON) are in vivsim.cli_common.
"""

from __future__ import annotations

import sys

try:  # Ctrl-C while the libraries load: no traceback
    from pathlib import Path
    from typing import Optional

    import typer

    from vivsim._version import __version__
    from vivsim.cli.common import (
        EdgeSpacingOption,
        MinSpacingOption,
        OneLineErrors,
        RefineOption,
        console,
        dump_json,
        exit_codes,
        parse_dof,
        parse_sections,
        parse_sets,
        print_summary,
        say,
    )
    from vivsim.common.errors import ScenarioError
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None


app = typer.Typer(
    cls=OneLineErrors,
    add_completion=True,
    no_args_is_help=True,
    context_settings={"help_option_names": ["-h", "--help"]},
    help="vivsim: vortex-induced vibration of a spring-mounted cylinder and its active control.",
    pretty_exceptions_enable=False,
)

SET_HELP = "override a scenario key, e.g. --set time.end=50 (repeatable; VALUE is YAML)"
SetOption = typer.Option(None, "--set", metavar="KEY=VALUE", help=SET_HELP)
ThreadsOption = typer.Option(
    None, "--threads", min=1,
    help="threads of each run (= --set fluid.threads=N; navier-stokes); default: the "
         "available cores, in a sweep cores // worker processes; results are identical",
)  # fmt: skip


def _with_threads(overrides: dict, threads: int | None) -> dict:
    """`--threads N`: the `--set fluid.threads=N` override (it wins over a --set of it)."""
    return overrides if threads is None else {**overrides, "fluid.threads": threads}


def _show_version(value: bool) -> None:
    if value:
        say(f"vivsim {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_show_version, is_eager=True,
                                 help="print the version and exit"),  # fmt: skip
):
    """vivsim: vortex-induced vibration of a spring-mounted cylinder and its active control."""


def _load(arg: Path, sets: dict | None = None):
    """A scenario from a path or a packaged name, with `--set` overrides applied."""
    from vivsim.scenario import load, with_overrides
    from vivsim.scenario.packaged import resolve

    return with_overrides(load(resolve(arg)), sets or {})


@app.command()
def run(
    scenarios: list[Path] = typer.Argument(..., help="scenario YAML files or packaged names"),
    out: Optional[Path] = typer.Option(None, "--out", help="output .h5 path or directory"),
    end: Optional[float] = typer.Option(None, "--end", help="override time.end (s)"),
    sets: Optional[list[str]] = SetOption,
    threads: Optional[int] = ThreadsOption,
    resume: bool = typer.Option(False, "--resume", help="continue from the latest checkpoint"),
    force: bool = typer.Option(False, "--force", help="overwrite an existing result file"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar or lines"),
    as_json: bool = typer.Option(False, "--json", help="print each summary as one JSON line"),
):
    """Run scenarios one after the other; each writes one HDF5 file and prints a summary.
    Off a terminal, progress is a plain line on stderr every 30 s (VIVSIM_PROGRESS_EVERY)."""
    with exit_codes():
        from vivsim.simulation import runner

        overrides = _with_threads(parse_sets(sets), threads)
        loaded = [runner.with_end(_load(s, overrides), end) for s in scenarios]  # all checked
        if len(loaded) > 1 and out is not None and out.suffix == ".h5":
            raise ScenarioError(f"--out: '{out}' is a file; with several scenarios give a "
                                "directory")  # fmt: skip
        for one in loaded:
            _run_one(one, out, resume, force, quiet, as_json)


def _run_one(loaded, out, resume: bool, force: bool, quiet: bool, as_json: bool) -> None:
    from vivsim.simulation import runner
    from vivsim.simulation.progress import run_progress

    final = runner.default_output(loaded, out)
    name = loaded.scenario.name
    if not force and not resume:
        previous = runner.completed_summary(final, loaded)
        if previous is not None:
            if as_json:
                dump_json({"name": name, "path": str(final), "reused": True, "summary": previous})
                return
            say(f"{final} is a completed run of this identical scenario: reused it, "
                "nothing was run (--force reruns it)")  # fmt: skip
            print_summary(previous, final)
            return
    with run_progress(f"run {name}", loaded.scenario.time.end, quiet) as bar:
        path, summary, _ = runner.run(loaded, out=out, resume=resume, progress=bar, force=force)
    if as_json:
        dump_json({"name": name, "path": str(path), "reused": False, "summary": summary})
    else:
        print_summary(summary, path)


@app.command()
def validate(
    scenario: Path = typer.Argument(..., help="scenario YAML file or packaged name"),
    sets: Optional[list[str]] = SetOption,
    as_json: bool = typer.Option(False, "--json", help="print the result as one JSON object"),
):
    """Check a scenario without running it; print it resolved, with derived values and
    what the run will cost (nothing is allocated)."""
    with exit_codes():
        import yaml

        from vivsim.scenario import derive, derived_table
        from vivsim.simulation import cost as resources

        loaded = _load(scenario, parse_sets(sets))
        est = resources.check(loaded.scenario)
        resolved = loaded.scenario.model_dump(by_alias=True)
        derived = {**derived_table(derive(loaded.scenario)), "time step dt (s)": est.dt,
                   "steps (-)": est.steps}  # fmt: skip
        if as_json:
            dump_json({"ok": True, "path": str(scenario), "scenario": resolved,
                       "derived": derived, "estimate": vars(est)})  # fmt: skip
            return
        console.print(yaml.safe_dump(resolved, sort_keys=False), end="", soft_wrap=True)
        say("# derived")
        for k, v in derived.items():
            say(f"#   {k}: {v:.6g}")
        say("# estimated cost")
        say(f"#   memory: {resources.human_bytes(est.memory_bytes)}")
        say(f"#   disk: {resources.human_bytes(est.disk_bytes)}")
        say(f"#   wall time: {resources.human_seconds(est.wall_seconds)}")
        say(f"ok: {scenario}")


@app.command()
def plot(
    result: Path = typer.Argument(..., help="result .h5 file"),
    out: Optional[Path] = typer.Option(
        None, "--out", help="directory for the figures (default: beside the file, NAME/)"
    ),
    pdf: bool = typer.Option(False, "--pdf", help="a vector PDF beside each PNG"),
):
    """Figures of one run (PNG, 300 dpi): y(t), x(t), the x-y orbit, Cl/Cd(t), u(t)."""
    with exit_codes():
        from vivsim.post.plots import plot_result

        for p in plot_result(_result(result), out, pdf=pdf):
            say(f"wrote {p}")


@app.command()
def animate(
    result: Path = typer.Argument(..., help="result .h5 file with field snapshots"),
    out: Optional[Path] = typer.Option(None, "--out", help="output .gif or .mp4"),
    fps: int = typer.Option(8, "--fps", min=1, max=60),
):
    """A vorticity animation (GIF, or MP4 where ffmpeg exists)."""
    with exit_codes():
        from vivsim.post.plots import animate_vorticity

        say(f"wrote {animate_vorticity(_result(result), out, fps)}")


@app.command()
def sweep(
    ur: str = typer.Option(..., "--ur", help="reduced velocities START:END[:STEP] (step 0.5)"),
    base: str = typer.Option(
        "validation-sweep-base", "--base",
        help="base scenario, a path or a packaged name (Ur is overridden); default: the "
             "packaged validation base, navier-stokes, m* = 2.56, 2-DOF",
    ),  # fmt: skip
    jobs: Optional[int] = typer.Option(None, "--jobs", min=1, help="worker processes (cores)"),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", help="Dask scheduler address, e.g. tcp://host:8786"
    ),
    out: Path = typer.Option(Path("results/sweep"), "--out", help="output directory"),
    end: Optional[float] = typer.Option(None, "--end", help="override time.end (s)"),
    dof: Optional[str] = typer.Option(None, "--dof", help="override structure.dof: 'x,y' or 'y'"),
    sets: Optional[list[str]] = SetOption,
    threads: Optional[int] = ThreadsOption,
    quiet: bool = typer.Option(False, "--quiet", "-q"),
):
    """Free-vibration runs over reduced velocity: one HDF5 per point, a CSV and a figure.
    Announces the base, the model, the points and the estimated wall time first."""
    with exit_codes():
        from vivsim.batch import sweep as sw
        from vivsim.cli.sweep_table import announce, print_sweep
        from vivsim.simulation.progress import count_progress
        from vivsim.simulation.runner import with_end

        urs = sw.parse_range(ur)
        loaded = with_end(_load(Path(base), _with_threads(parse_sets(sets), threads)), end)
        axes = parse_dof(dof)
        points = sw.sweep_points(loaded, urs, axes)
        out = sw.prepare_out_dir(out)  # before any run: a file in the way is exit 2 now
        announce(base, loaded, points, jobs, scheduler, out)
        with count_progress("sweep", "points", len(points), quiet) as bar:
            results = sw.run_many(points, out, jobs=jobs, scheduler=scheduler, progress=bar)
        rows = sw.sweep_table(urs, results)
        csv_path = sw.write_csv(rows, out / "sweep.csv")
        png = sw.plot_sweep(rows, out / "sweep.png", loaded.scenario)
        print_sweep(rows)
        say(f"wrote {csv_path}, {png} and {png.with_suffix('.pdf')}")
        if not any(r.ok for r in results):
            raise typer.Exit(1)


@app.command()
def calibrate(
    ur: str = typer.Option("3:9:1", "--ur", help="reduced velocities fitted, START:END[:STEP]"),
    holdout: Optional[str] = typer.Option(None, "--holdout", help="Ur run, never fitted"),
    reynolds: Optional[float] = typer.Option(None, "--reynolds", help="override flow.reynolds"),
    mass_ratio: Optional[float] = typer.Option(
        None, "--mass-ratio", help="override structure.mass_ratio of the sweep"
    ),
    dof: Optional[str] = typer.Option(None, "--dof", help="override structure.dof: 'x,y' or 'y'"),
    base: str = typer.Option("validation-sweep-base", "--base", help="sweep base scenario"),
    fixed: str = typer.Option("fixed-re150", "--fixed", help="fixed-cylinder scenario"),
    end: Optional[float] = typer.Option(None, "--end", help="override time.end of every run (s)"),
    runs: Path = typer.Option(
        Path("results/calibration/runs"), "--runs",
        help="folder of the Navier-Stokes runs (completed ones reused)",
    ),  # fmt: skip
    reuse_any_revision: bool = typer.Option(
        False, "--reuse-any-revision",
        help="also reuse completed runs of an older solver revision (recorded in the file)",
    ),  # fmt: skip
    out: Path = typer.Option(
        Path("results/calibration/wake-calibration.yaml"), "--out",
        help="the calibration file (fluid.wake.calibration: FILE)",
    ),  # fmt: skip
    force: bool = typer.Option(False, "--force", help="replace an existing --out"),
    starts: Optional[int] = typer.Option(
        None, "--starts", min=1, help="random starts of the fit (default: calibration.STARTS, 24)"
    ),
    coupling: str = typer.Option("table", "--coupling", help="'table' (A matched to y_max at "
                                 "each fitted Ur) or 'power' (powers of Ur only)"),  # fmt: skip
    refine: Optional[float] = RefineOption,
    min_spacing: Optional[float] = MinSpacingOption,
    edge_spacing: Optional[float] = EdgeSpacingOption,
    jobs: Optional[int] = typer.Option(None, "--jobs", min=1, help="worker processes"),
    sets: Optional[list[str]] = SetOption,
    quiet: bool = typer.Option(False, "--quiet", "-q"),
):
    """Fit the wake oscillator to Navier-Stokes runs of vivsim itself: a fixed cylinder and
    a free-vibration sweep at your Re, m* and dof. Writes a coefficient file and a figure."""
    with exit_codes():
        from vivsim.batch.sweep import parse_range
        from vivsim.calibration import runs as cr
        from vivsim.simulation.progress import count_progress

        cr.check_coupling(coupling)
        urs = parse_range(ur, default_step=1.0)
        held = parse_range(holdout, 1.0, "--holdout") if holdout else []
        overrides = parse_sets(sets)
        fixed_s, base_s = cr.plan(_load(Path(fixed), overrides), _load(Path(base), overrides),
                                  reynolds, mass_ratio, parse_dof(dof), end)  # fmt: skip
        say(f"calibrate: {len(urs)} fitted and {len(held)} hold-out points, Re "
            f"{base_s.scenario.flow.reynolds:g}, base {base}; runs in {runs}")  # fmt: skip
        with count_progress("calibrate", "runs", 1 + len(urs) + len(held), quiet) as bar:
            doc = cr.calibrate(
                fixed_s, base_s, urs, held, runs, out, jobs=jobs, starts=starts,
                coupling=coupling, reuse_any_revision=reuse_any_revision, force=force, log=say,
                refine=refine, min_spacing=min_spacing, edge_spacing=edge_spacing,
                command=" ".join(sys.argv), progress=bar,
            )  # fmt: skip
        say(cr.fit_summary(doc))
        say(f"wrote {out} and {out.with_suffix('.png')}")


@app.command()
def report(
    quick: bool = typer.Option(False, "--quick", help="coarse grids, short runs (< 10 min)"),
    out: Optional[Path] = typer.Option(
        None, "--out", help="output directory (default results/, with --quick results/quick/)"
    ),
    jobs: Optional[int] = typer.Option(None, "--jobs", min=1, help="worker processes"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address"),
    scenarios: Path = typer.Option(Path("scenarios"), "--scenarios",
                                   help="folder of the paper's scenarios"),  # fmt: skip
    model: Optional[str] = typer.Option(
        None, "--model", help="'wake': swap every scenario to the wake-oscillator model"
    ),
    ur: Optional[str] = typer.Option(
        None, "--ur", help="the validation sweep's Ur, START:STOP[:STEP] (default 3:9:0.5)"
    ),
    sections: Optional[str] = typer.Option(
        None, "--sections", help="regenerate only these sections, e.g. 2,11,14, into the "
        "existing REPORT.md (the others are kept, each with its own date and solver revision)"
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar or lines"),
):
    """Regenerate REPORT.md with every table and figure (PNG and PDF), rerunning only the
    runs whose scenario or solver changed."""
    with exit_codes():
        from vivsim.report import build_report
        from vivsim.simulation.progress import count_progress

        if model not in (None, "wake"):
            raise ScenarioError(f"--model: '{model}' is not allowed: only 'wake'")
        target = out if out is not None else Path("results/quick" if quick else "results")
        from vivsim.batch.sweep import parse_range

        urs = parse_range(ur, default_step=1.0) if ur is not None else None
        numbers = parse_sections(sections) if sections is not None else None
        with count_progress("report", "runs", 0, quiet) as bar:
            path = build_report(
                target, quick=quick, jobs=jobs, scheduler=scheduler, scenarios=scenarios,
                progress=bar, models=model, urs=urs, sections=numbers,
            )  # fmt: skip
        say(f"wrote {path}")


@app.command()
def scenarios():
    """List the packaged example scenarios (names usable wherever a scenario is asked for)."""
    with exit_codes():
        from vivsim.scenario.packaged import describe, directory, names

        for name in names():
            say(f"{name:34s} {describe(name)}")
        say(f"# in {directory()}; copy one out with 'vivsim init NAME [DIR]'")


@app.command()
def init(
    name: str = typer.Argument("demo", help="packaged scenario (see 'vivsim scenarios')"),
    directory: Path = typer.Argument(Path("."), help="where to copy it (a folder or a .yaml)"),
    force: bool = typer.Option(False, "--force", help="replace an existing file"),
):
    """Copy a packaged scenario into a folder, to edit and run."""
    with exit_codes():
        from vivsim.scenario.packaged import copy_out

        target = copy_out(name, directory, force)
        say(f"wrote {target}; run it with: vivsim run {target}")


def _result(path: Path):
    from vivsim.output.result_file import Result

    if not path.exists():
        raise ScenarioError(f"result file '{path}' does not exist")
    try:
        return Result(path)
    except Exception as exc:  # noqa: BLE001 - any damage to the file: not a result
        why = " ".join(f"{type(exc).__name__}: {exc}".split())[:120]
        raise ScenarioError(f"'{path}' is not a vivsim result file ({why})") from None


def main() -> None:  # console-script entry point
    try:
        app()
    except KeyboardInterrupt:  # between Typer's own steps
        sys.stderr.write("interrupted\n")
        raise SystemExit(130) from None


if __name__ == "__main__":
    main()
