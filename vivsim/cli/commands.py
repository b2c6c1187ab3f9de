"""The commands of one run: run, validate, plot, animate, scenarios, init (vivsim.cli).

The CLI only builds things, attaches progress and maps exceptions to exit codes:
0 success; 2 bad scenario or arguments (one line, no traceback); 1 a failed run
(divergence, unwritable output); 130 interrupted (a checkpoint was written).
A SCENARIO argument is a YAML path or the name of a packaged scenario (`vivsim scenarios`).
"""

from __future__ import annotations

import sys

try:  # Ctrl-C while the libraries load: no traceback
    from pathlib import Path
    from typing import Optional

    import typer

    from vivsim.cli.app import SetOption, ThreadsOption, _load, _with_threads, app
    from vivsim.cli.common import (
        console,
        dump_json,
        exit_codes,
        parse_sets,
        print_summary,
        print_warnings,
        say,
    )
    from vivsim.common.errors import ScenarioError
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None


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
        _check_outputs(loaded, scenarios, out, resume, force)  # every one, before the first
        for one in loaded:
            _run_one(one, out, resume, force, quiet, as_json)


def _check_outputs(loaded: list, args: list, out, resume: bool, force: bool) -> None:
    """Every output of one `vivsim run` is checked before any is written: two scenarios
    mapping to one file, or a file that must not be replaced, is exit 2 before the first."""
    from vivsim.output.result_file import checkpoint_path
    from vivsim.simulation import runner

    seen: dict = {}
    for one, arg in zip(loaded, args):
        final = runner.default_output(one, out)
        if final in seen:
            raise ScenarioError(
                f"{arg} and {seen[final]} both write {final} (the scenario name "
                f"'{one.scenario.name}' names the file); give them distinct names")
        seen[final] = arg
        if not resume and (force or runner.completed_summary(final, one) is not None):
            continue  # replaced as asked, or reused
        runner.check_output(final, checkpoint_path(final), resume, force)


def _run_one(loaded, out, resume: bool, force: bool, quiet: bool, as_json: bool) -> None:
    from vivsim.scenario.physics import physics_warnings
    from vivsim.simulation import runner
    from vivsim.simulation.progress import run_progress

    final = runner.default_output(loaded, out)
    name = loaded.scenario.name
    print_warnings(physics_warnings(loaded.scenario))  # once per run, before it (or its reuse)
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
        from vivsim.scenario.physics import physics_warnings
        from vivsim.simulation import cost as resources

        loaded = _load(scenario, parse_sets(sets))
        est = resources.check(loaded.scenario)
        resolved = loaded.scenario.model_dump(by_alias=True)
        derived = {**derived_table(derive(loaded.scenario)), "time step dt (s)": est.dt,
                   "steps (-)": est.steps}  # fmt: skip
        found = physics_warnings(loaded.scenario)
        picked = _auto_calibration(loaded.scenario)
        if as_json:
            dump_json({"ok": True, "path": str(scenario), "scenario": resolved,
                       "derived": derived, "estimate": vars(est), "warnings": found})  # fmt: skip
            return
        console.print(yaml.safe_dump(resolved, sort_keys=False), end="", soft_wrap=True)
        if picked:
            say(f"# {picked}")
        say("# derived")
        for k, v in derived.items():
            say(f"#   {k}: {v:.6g}")
        say("# estimated cost")
        say(f"#   memory: {resources.human_bytes(est.memory_bytes)}")
        say(f"#   disk: {resources.human_bytes(est.disk_bytes)}")
        say(f"#   wall time: {resources.human_seconds(est.wall_seconds)}")
        print_warnings(found)
        say(f"ok: {scenario}")


def _auto_calibration(s) -> str:
    """What `calibration: auto` picked for the scenario's fluid model (the wake oscillator's
    fluid.wake), as a comment line; '' if it picked nothing."""
    from vivsim.fluid import registry as fluids

    entry = fluids.entry(s.fluid.model)
    p = entry.parameters_of(s.fluid)
    if not getattr(p, "picked_by_auto", False):
        return ""
    return (f"fluid.{entry.section}.calibration: auto picked {p.calibration}, the packaged "
            "calibration that covers this scenario's Re, m* and dof")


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
        from vivsim.common.paths import check_folder
        from vivsim.post.plots import plot_result

        if out is not None:
            check_folder(out, "--out", "the figures go into")  # before the file is read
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
        from vivsim.post.plots import animate_vorticity, check_animation_path

        check_animation_path(out)  # before the file is read
        say(f"wrote {animate_vorticity(_result(result), out, fps)}")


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


@app.command()
def export(
    result: Path = typer.Argument(..., help="result .h5 file with field snapshots"),
    kind: str = typer.Option("xdmf", "--format", help="xdmf (one mesh, a time series) or "
                               "vtk (one .vtu a snapshot and a .pvd collection)"),
    out: Optional[Path] = typer.Option(None, "--out", help="the .xdmf or .pvd file (default: "
                                       "beside the result, NAME.fields.xdmf / .pvd)"),
    frame: str = typer.Option("body", "--frame", help="body (the grid as stored, moving with "
                              "the cylinder) or lab (each snapshot at the body's position; vtk)"),
    force: bool = typer.Option(False, "--force", help="replace existing export files"),
):
    """Field snapshots (vorticity, pressure) for ParaView: the polar grid as a curvilinear mesh."""
    with exit_codes():
        from vivsim.output.paraview import check_export, default_output, export_fields

        target = out if out is not None else default_output(result, kind)
        check_export(kind, frame, target, force, result)  # before the file is read
        for p in export_fields(_result(result).path, target, kind, frame, force):
            say(f"wrote {p}")
