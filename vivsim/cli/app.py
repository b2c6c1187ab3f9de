"""The `vivsim` command line's application (Typer), its shared options and scenario loading;
the commands register on it from vivsim.cli.commands (runs) and vivsim.cli.studies.

The CLI only builds things, attaches progress and maps exceptions to exit codes:
0 success; 2 bad scenario or arguments (one line, no traceback); 1 a failed run
(divergence, unwritable output); 130 interrupted (a checkpoint was written).
A SCENARIO argument is a YAML path or the name of a packaged scenario (`vivsim scenarios`).
Shared pieces (error handling, `--set`, JSON) are in vivsim.cli.common.
"""

from __future__ import annotations

import sys

try:  # Ctrl-C while the libraries load: no traceback
    from pathlib import Path

    import typer

    from vivsim._version import __version__
    from vivsim.cli.common import (
        OneLineErrors,
        say,
    )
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


