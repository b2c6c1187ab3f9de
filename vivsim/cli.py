"""The `vivsim` command line (Typer): run, validate, plot, animate, sweep, report.

The CLI only builds things, attaches progress and maps exceptions to exit codes:
0 success; 2 bad scenario or arguments (one line, no traceback); 1 a failed run
(divergence, unwritable output); 130 interrupted (a checkpoint was written).
Nothing a user typed is read as Rich markup or emoji codes (the consoles have both off),
usage errors are one line, and Ctrl-C at any moment, imports included, exits 130.
"""

from __future__ import annotations

import sys

try:  # Ctrl-C while the libraries load: no traceback
    import math
    from contextlib import contextmanager
    from pathlib import Path
    from typing import Optional

    import typer
    from rich.console import Console
    from typer.core import TyperGroup

    from .errors import ScenarioError, VivsimError, one_line
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None


def _is_usage_error(exc: BaseException) -> bool:
    """Click's (or Typer's vendored click's) usage errors, without importing either."""
    return hasattr(exc, "format_message") and isinstance(getattr(exc, "exit_code", None), int)


class OneLineErrors(TyperGroup):
    """Usage errors as one line ('error: ...'), not Rich's multi-line boxes."""

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        try:
            rv = super().main(*args, standalone_mode=False, **kwargs)
        except Exception as exc:  # noqa: BLE001 - re-raised unless a usage error
            if not standalone_mode:
                raise
            if type(exc).__name__ == "Abort":
                err_console.print("aborted")
                sys.exit(1)
            if not _is_usage_error(exc):
                raise
            if type(exc).__name__ == "NoArgsIsHelpError":
                exc.show()
            else:
                ctx = getattr(exc, "ctx", None)
                hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
                err_console.print(f"error: {one_line(exc.format_message())}{hint}",
                                  soft_wrap=True)  # fmt: skip
            sys.exit(exc.exit_code)
        except (KeyboardInterrupt, EOFError) as exc:  # Abort-like: outside our commands
            if not standalone_mode:
                raise
            err_console.print("interrupted" if isinstance(exc, KeyboardInterrupt) else "aborted")
            sys.exit(130 if isinstance(exc, KeyboardInterrupt) else 1)
        if rv == 130 and not _interrupt_reported:  # Ctrl-C inside Typer (its lazy imports)
            err_console.print("interrupted")
        if standalone_mode:
            sys.exit(rv if isinstance(rv, int) else 0)
        return rv


app = typer.Typer(
    cls=OneLineErrors,
    add_completion=False,
    no_args_is_help=True,
    help="vivsim: vortex-induced vibration of a spring-mounted cylinder and its active control.",
    pretty_exceptions_enable=False,
)
# markup and emoji off: paths, names and messages are printed exactly as they are
console = Console(markup=False, emoji=False, highlight=False)
err_console = Console(stderr=True, markup=False, emoji=False, highlight=False)


_interrupt_reported = False


def _say(text: str, err: bool = False) -> None:
    """One line of user-visible text, never wrapped, never interpreted."""
    (err_console if err else console).print(text, soft_wrap=True)


@contextmanager
def _exit_codes():
    try:
        yield
    except KeyboardInterrupt as exc:  # vivsim.runner.Interrupted carries its checkpoint
        global _interrupt_reported
        _interrupt_reported = True
        checkpoint = getattr(exc, "checkpoint", None)
        if checkpoint is not None:
            _say(f"interrupted: checkpoint written to {checkpoint}; "
                 "continue with the same command plus --resume", err=True)  # fmt: skip
        else:
            _say("interrupted", err=True)
        raise typer.Exit(130) from None
    except VivsimError as exc:
        kind = "error" if isinstance(exc, ScenarioError) else "run failed"
        _say(f"{kind}: {one_line(exc)}", err=True)
        raise typer.Exit(exc.exit_code) from None
    except MemoryError:
        _say("run failed: out of memory", err=True)
        raise typer.Exit(1) from None
    except OSError as exc:
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        _say(f"run failed: {exc.strerror or exc}{where}", err=True)
        raise typer.Exit(1) from None
    except typer.Exit:
        raise
    except Exception as exc:  # noqa: BLE001 - the contract: never a traceback
        _say(f"run failed: internal error {type(exc).__name__}: "
             f"{one_line(exc)[:200]} (please report it)", err=True)  # fmt: skip
        raise typer.Exit(1) from None


def _load(path: Path):
    from .scenario import load

    return load(path)


@contextmanager
def progress_bar(total_time: float, quiet: bool):
    """A rich bar over simulated time (with steps/s and ETA); silent off a terminal."""
    if quiet or not sys.stderr.isatty():
        yield None
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("t = {task.completed:.2f} / {task.total:.0f} s"),
        TextColumn("{task.fields[rate]:.0f} steps/s"),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=err_console, transient=False) as bar:
        task = bar.add_task("running", total=total_time, rate=0.0)
        state = {"t0": None, "k0": 0}

        def update(t: float, k: int) -> None:
            import time

            now = time.perf_counter()
            if state["t0"] is None:
                state["t0"], state["k0"] = now, k
            elapsed = now - state["t0"]
            rate = (k - state["k0"]) / elapsed if elapsed > 0 else 0.0
            bar.update(task, completed=t, rate=rate)

        yield update


def print_summary(summary: dict, path: Path) -> None:
    from rich.table import Table

    rows = [
        ("y_max / D", "y_max"), ("x' / D", "x_amplitude"), ("f_y / f_n", "f_y/f_n"),
        ("mean Cd", "cd_mean"), ("Cl amplitude", "cl_amplitude"), ("St", "strouhal"),
        ("controlled y_max / D", "y_max_controlled"), ("suppression (%)", "suppression_percent"),
        ("SSE", "sse"), ("MSE", "mse"), ("RMSE", "rmse"), ("MAE", "mae"),
        ("wall time (s)", "wall_time_s"),
    ]  # fmt: skip
    table = Table(title="summary", show_header=True)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for label, key in rows:
        if key in summary and summary[key] is not None:
            v = summary[key]
            table.add_row(label, "nan" if isinstance(v, float) and math.isnan(v) else f"{v:.4g}")
    console.print(table)
    _say(f"wrote {path}")


@app.command()
def run(
    scenario: Path = typer.Argument(..., help="scenario YAML file"),
    out: Optional[Path] = typer.Option(None, "--out", help="output .h5 path or directory"),
    end: Optional[float] = typer.Option(None, "--end", help="override time.end (s)"),
    resume: bool = typer.Option(False, "--resume", help="continue from the latest checkpoint"),
    force: bool = typer.Option(False, "--force", help="overwrite an existing result file"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
):
    """Run one scenario; writes one HDF5 file and prints a summary."""
    with _exit_codes():
        from . import runner

        loaded = _load(scenario)
        final = runner.default_output(loaded, out)
        if not force and not resume:
            previous = runner.completed_summary(final, runner.with_end(loaded, end))
            if previous is not None:
                _say(f"{final} is a completed run of this identical scenario: reused it, "
                     "nothing was run (--force reruns it)")  # fmt: skip
                print_summary(previous, final)
                return
        total = end if end is not None else loaded.scenario.time.end
        with progress_bar(total, quiet) as bar:
            path, summary, _ = runner.run(
                loaded, out=out, end=end, resume=resume, progress=bar, force=force
            )
        print_summary(summary, path)


@app.command()
def validate(scenario: Path = typer.Argument(..., help="scenario YAML file")):
    """Check a scenario without running it; print it resolved, with derived values and
    what the run will cost (nothing is allocated)."""
    with _exit_codes():
        import yaml

        from . import resources
        from .scenario import derive

        loaded = _load(scenario)
        est = resources.check(loaded.scenario)
        resolved = loaded.scenario.model_dump(by_alias=True)
        console.print(yaml.safe_dump(resolved, sort_keys=False), end="", soft_wrap=True)
        d = derive(loaded.scenario)
        derived = {
            "nu (m^2/s)": d.nu, "mass m (kg/m)": d.mass, "mass ratio m*": d.mass_ratio,
            "stiffness K_y (N/m^2)": d.stiffness_y, "stiffness K_x (N/m^2)": d.stiffness_x,
            "natural frequency f_n (Hz, in vacuum)": d.natural_frequency,
            "reduced velocity Ur": d.reduced_velocity, "b = 1/m (m/kg)": d.b,
            "damping c_y (kg/(m s))": d.damping_y, "time step dt (s)": est.dt,
            "steps": est.steps,
        }  # fmt: skip
        _say("# derived")
        for k, v in derived.items():
            _say(f"#   {k}: {v:.6g}")
        _say("# estimated cost")
        _say(f"#   memory: {resources.human_bytes(est.memory_bytes)}")
        _say(f"#   disk: {resources.human_bytes(est.disk_bytes)}")
        _say(f"#   wall time: {resources.human_seconds(est.wall_seconds)}")
        _say(f"ok: {scenario}")


@app.command()
def plot(
    result: Path = typer.Argument(..., help="result .h5 file"),
    out: Optional[Path] = typer.Option(None, "--out", help="directory for the PNGs"),
):
    """Figures of one run: y(t), x(t), the x-y orbit, Cl/Cd(t), u(t)."""
    with _exit_codes():
        from .plotting import plot_result

        for p in plot_result(_result(result), out):
            _say(f"wrote {p}")


@app.command()
def animate(
    result: Path = typer.Argument(..., help="result .h5 file with field snapshots"),
    out: Optional[Path] = typer.Option(None, "--out", help="output .gif or .mp4"),
    fps: int = typer.Option(8, "--fps", min=1, max=60),
):
    """A vorticity animation (GIF, or MP4 where ffmpeg exists)."""
    with _exit_codes():
        from .plotting import animate_vorticity

        _say(f"wrote {animate_vorticity(_result(result), out, fps)}")


@app.command()
def sweep(
    ur: str = typer.Option(..., "--ur", help="reduced velocities START:END[:STEP] (step 0.5)"),
    base: Path = typer.Option(
        Path("scenarios/paper-free.yaml"), "--base", help="base scenario (Ur is overridden)"
    ),
    jobs: Optional[int] = typer.Option(None, "--jobs", min=1, help="worker processes (cores)"),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", help="Dask scheduler address, e.g. tcp://host:8786"
    ),
    out: Path = typer.Option(Path("results/sweep"), "--out", help="output directory"),
    end: Optional[float] = typer.Option(None, "--end", help="override time.end (s)"),
    dof: Optional[str] = typer.Option(None, "--dof", help="override structure.dof: 'x,y' or 'y'"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
):
    """Free-vibration runs over reduced velocity: one HDF5 per point, a CSV and a PNG."""
    with _exit_codes():
        from . import sweep as sw
        from .runner import with_end

        urs = sw.parse_range(ur)
        loaded = with_end(_load(base), end)
        axes = None
        if dof is not None:
            axes = [a.strip() for a in dof.split(",") if a.strip()]
            if not axes or any(a not in ("x", "y") for a in axes) or "y" not in axes:
                raise ScenarioError(f"--dof: '{dof}' is not allowed: use 'x,y' or 'y'")
        points = sw.sweep_points(loaded, urs, axes)
        out = sw.prepare_out_dir(out)  # before any run: a file in the way is exit 2 now
        with sweep_bar(len(points), quiet) as bar:
            results = sw.run_many(points, out, jobs=jobs, scheduler=scheduler, progress=bar)
        rows = sw.sweep_table(urs, results)
        csv_path = sw.write_csv(rows, out / "sweep.csv")
        png = sw.plot_sweep(rows, out / "sweep.png", f"{loaded.scenario.name}: amplitude response")
        _print_sweep(rows)
        _say(f"wrote {csv_path} and {png}")
        if not any(r.ok for r in results):
            raise typer.Exit(1)


@app.command()
def report(
    quick: bool = typer.Option(False, "--quick", help="coarse grids, short runs (< 10 min)"),
    out: Optional[Path] = typer.Option(None, "--out", help="output directory (results/)"),
    jobs: Optional[int] = typer.Option(None, "--jobs", min=1, help="worker processes"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address"),
    scenarios: Path = typer.Option(Path("scenarios"), "--scenarios", help="scenario folder"),
    model: Optional[str] = typer.Option(
        None, "--model", help="'wake': swap every scenario to the wake-oscillator model"
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
):
    """Regenerate every table and figure of the report (SPEC section 5), cached."""
    with _exit_codes():
        from .report import build_report

        if model not in (None, "wake"):
            raise ScenarioError(f"--model: '{model}' is not allowed: only 'wake'")
        target = out if out is not None else Path("results/quick" if quick else "results")
        with sweep_bar(1, quiet) as bar:
            path = build_report(
                target, quick=quick, jobs=jobs, scheduler=scheduler, scenarios=scenarios,
                progress=bar, models=model,
            )
        _say(f"wrote {path}")


@contextmanager
def sweep_bar(total: int, quiet: bool):
    if quiet or not sys.stderr.isatty():
        yield None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    with Progress(
        "sweep", BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=err_console
    ) as bar:
        task = bar.add_task("sweep", total=total)
        yield lambda done, n: bar.update(task, completed=done, total=n)


def _print_sweep(rows: list[dict]) -> None:
    from rich.table import Table

    table = Table(title="sweep")
    for col in ("Ur", "y_max/D", "x'/D", "f_y/f_n", "St", "Cd mean", "wall (s)", "status"):
        table.add_column(col, justify="right")
    for r in rows:
        table.add_row(
            f"{r['ur']:g}",
            f"{r['y_max_over_D']:.4f}",
            f"{r['x_amplitude_over_D']:.4f}",
            f"{r['f_y_over_f_n']:.3f}",
            f"{r['strouhal']:.4f}",
            f"{r['cd_mean']:.3f}",
            f"{r['wall_time_s']:.1f}",
            r["status"] + (f": {r['error'][:60]}" if r["error"] else ""),
        )
    console.print(table)


def _result(path: Path):
    from .io import Result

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
