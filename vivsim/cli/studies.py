"""The commands of many runs: sweep, calibrate, report (vivsim.cli)."""

from __future__ import annotations

import sys

try:  # Ctrl-C while the libraries load: no traceback
    from pathlib import Path
    from typing import Optional

    import typer

    from vivsim.calibration.fit import COUPLINGS
    from vivsim.cli.app import SetOption, ThreadsOption, _load, _with_threads, app
    from vivsim.cli.common import (
        EdgeSpacingOption,
        MinSpacingOption,
        RefineOption,
        exit_codes,
        parse_dof,
        parse_sections,
        parse_sets,
        say,
    )
    from vivsim.common.errors import ScenarioError
    from vivsim.scenario.packaged import SWEEP_BASE
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None


@app.command()
def sweep(
    ur: str = typer.Option(..., "--ur", help="reduced velocities START:END[:STEP] (step 0.5)"),
    base: str = typer.Option(
        SWEEP_BASE, "--base",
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
        from vivsim.batch.pool import check_scheduler
        from vivsim.cli.sweep_table import announce, print_sweep
        from vivsim.simulation.progress import count_progress
        from vivsim.simulation.runner import with_end

        check_scheduler(scheduler)
        urs = sw.parse_range(ur)
        loaded = with_end(_load(Path(base), _with_threads(parse_sets(sets), threads)), end)
        axes = parse_dof(dof)
        points = sw.sweep_points(loaded, urs, axes)
        out = sw.prepare_out_dir(out)  # before any run: a file in the way is exit 2 now
        announce(base, loaded, points, jobs, scheduler, out)
        with count_progress("sweep", "points", len(points), quiet) as bar:
            try:
                results = sw.run_many(points, out, jobs=jobs, scheduler=scheduler,
                                      progress=bar)  # fmt: skip
            except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM: the workers are stopped
                exc.hint = (f"the completed points are kept in {out}; run the same command "
                            "again to run the rest (completed points are reused, interrupted "
                            "ones continue from their checkpoints)")
                raise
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
    base: str = typer.Option(SWEEP_BASE, "--base", help="sweep base scenario"),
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
    coupling: str = typer.Option(COUPLINGS[0], "--coupling", help="'table' (A matched to y_max at "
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
        from vivsim.calibration import runs as cr
        from vivsim.simulation.progress import count_progress

        urs, held = cr.reduced_velocities(ur, holdout, coupling, runs, out, force)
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
    robustness: Optional[Path] = typer.Option(
        None, "--robustness", help="the randomised benchmark's draws, from `make robustness` "
        "(default results/robustness/draws.csv)"),  # fmt: skip
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar or lines"),
):
    """Regenerate REPORT.md with every table and figure (PNG and PDF), rerunning only the
    runs whose scenario or solver changed."""
    with exit_codes():
        from vivsim.batch.pool import check_scheduler
        from vivsim.report import build_report
        from vivsim.simulation.progress import count_progress

        check_scheduler(scheduler)
        if model not in (None, "wake"):
            raise ScenarioError(f"--model: '{model}' is not allowed: only 'wake'")
        target = out if out is not None else Path("results/quick" if quick else "results")
        from vivsim.batch.sweep import parse_range

        urs = parse_range(ur, default_step=1.0) if ur is not None else None
        numbers = parse_sections(sections) if sections is not None else None
        with count_progress("report", "runs", 0, quiet) as bar:
            path = build_report(
                target, quick=quick, jobs=jobs, scheduler=scheduler, scenarios=scenarios,
                progress=bar, models=model, urs=urs, sections=numbers, robustness=robustness,
            )  # fmt: skip
        say(f"wrote {path}")


