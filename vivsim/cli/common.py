"""What every `vivsim` command shares: one-line usage errors, exit codes, consoles,
`--set KEY=VALUE` overrides, the summary table and the JSON form of results.

Nothing a user typed is read as Rich markup or emoji codes (the consoles have both off),
usage errors are one line, and Ctrl-C at any moment, imports included, exits 130.
"""

from __future__ import annotations

import os
import sys

try:  # Ctrl-C while the libraries load: no traceback
    import json
    import math
    import re
    from contextlib import contextmanager

    import typer
    from rich.console import Console
    from typer.core import TyperGroup

    from vivsim.common.errors import ScenarioError, VivsimError, one_line, terminate_as_interrupt
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None

# markup and emoji off: paths, names and messages are printed exactly as they are
console = Console(markup=False, emoji=False, highlight=False)
err_console = Console(stderr=True, markup=False, emoji=False, highlight=False)
_state = {"interrupt_reported": False}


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
        if rv == 130 and not _state["interrupt_reported"]:  # Ctrl-C inside Typer's imports
            err_console.print("interrupted")
        if standalone_mode:
            sys.exit(rv if isinstance(rv, int) else 0)
        return rv


def leave_after_fmu_failure(code: int) -> None:
    """Exit with `code` without the interpreter's teardown if an FMU failed in this
    process (else return): an FMU built with pythonfmu runs its Python in this interpreter,
    and one that raised can leave it in a state that crashes the collector at exit (a
    segmentation fault instead of the exit code; cppfmu issue 3). What the run wrote is
    closed by then."""
    if _state.get("skip_teardown"):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def say(text: str, err: bool = False) -> None:
    """One line of user-visible text, never wrapped, never interpreted."""
    (err_console if err else console).print(text, soft_wrap=True)


@contextmanager
def exit_codes():
    """Map every failure to its exit code and one line on stderr (never a traceback)."""
    try:
        with terminate_as_interrupt(), _warnings_as_lines():
            yield
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM; a run's Interrupted has its checkpoint
        _state["interrupt_reported"] = True
        checkpoint = getattr(exc, "checkpoint", None)
        hint = getattr(exc, "hint", None)
        if hint is not None:
            say(f"interrupted: {hint}", err=True)
        elif checkpoint is not None:
            say(f"interrupted: checkpoint written to {checkpoint}; "
                "continue with the same command plus --resume", err=True)  # fmt: skip
        else:
            say("interrupted", err=True)
        raise typer.Exit(getattr(exc, "exit_code", 130)) from None
    except VivsimError as exc:
        kind = "error" if isinstance(exc, ScenarioError) else "run failed"
        say(f"{kind}: {one_line(exc)}", err=True)
        if type(exc).__name__ == "FMUError":  # vivsim.control.fmu: see `leave`
            _state["skip_teardown"] = True
        raise typer.Exit(exc.exit_code) from None
    except MemoryError:
        say("run failed: out of memory", err=True)
        raise typer.Exit(1) from None
    except OSError as exc:
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        say(f"run failed: {exc.strerror or exc}{where}", err=True)
        raise typer.Exit(1) from None
    except typer.Exit:
        raise
    except Exception as exc:  # noqa: BLE001 - the contract: never a traceback
        say(f"run failed: internal error {type(exc).__name__}: "
            f"{one_line(exc)[:200]} (please report it)", err=True)  # fmt: skip
        raise typer.Exit(1) from None


@contextmanager
def _warnings_as_lines():
    """A warning is one line on stderr ('warning: ...'), never Python's with a source path."""
    import warnings

    def show(message, category, filename, lineno, file=None, line=None):
        say(f"warning: {one_line(message)}", err=True)

    previous, warnings.showwarning = warnings.showwarning, show
    try:
        yield
    finally:
        warnings.showwarning = previous


_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def parse_sets(items: list[str] | None) -> dict:
    """`--set a.b=VALUE` items as {dotted key: value}, VALUE read as YAML by the scenario
    files' own bounded loader ('50' -> 50, '1e3' -> 1000.0, 'true' -> True, 'null' -> None,
    '[y]' -> ['y']); ScenarioError for a malformed item."""
    from vivsim.common.yaml_input import parse_value

    out: dict = {}
    for item in items or []:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not _KEY.match(key):
            raise ScenarioError(
                f"--set: '{one_line(item)}' is not allowed: use KEY=VALUE with a dotted key, "
                "e.g. --set time.end=50"
            )
        if key in out:
            raise ScenarioError(f"--set: '{key}' is given twice; give each key once")
        out[key] = parse_value(raw, f"--set: {key}") if raw.strip() else ""
    return out


def clean(value):
    """A value as JSON can carry it: numpy scalars as Python, NaN and inf as null."""
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _tree(obj):
    if isinstance(obj, dict):
        return {str(k): _tree(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_tree(v) for v in obj]
    return clean(obj)


def dump_json(obj: dict) -> None:
    """One JSON document on one line of stdout (for scripts; JSON Lines for several)."""
    sys.stdout.write(json.dumps(_tree(obj), default=str, allow_nan=False) + "\n")
    sys.stdout.flush()


def print_summary(summary: dict, path) -> None:
    from rich.table import Table

    rows = [
        ("y_max / D", "y_max"), ("x' / D", "x_amplitude"), ("f_y / f_n", "f_y/f_n"),
        ("mean Cd", "cd_mean"), ("Cl amplitude", "cl_amplitude"),
        ("controlled y_max / D", "y_max_controlled"), ("suppression (%)", "suppression_percent"),
        ("SSE", "sse"), ("MSE", "mse"), ("RMSE", "rmse"), ("MAE", "mae"),
        ("wall time (s)", "wall_time_s"),
    ]  # fmt: skip
    table = Table(title="summary", show_header=True)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    # St only for a fixed cylinder: a moving body's lift frequency is not the shedding's
    fixed = not (summary.get("y_max") or 0.0) > 0.0
    rows.insert(5, ("St", "strouhal") if fixed else ("dominant C_L frequency f D/U",
                                                     "cl_frequency"))  # fmt: skip
    for label, key in rows:
        if key in summary and summary[key] is not None:
            v = summary[key]
            table.add_row(label, "nan" if isinstance(v, float) and math.isnan(v) else f"{v:.4g}")
    console.print(table)
    # the metrics' own warnings (the physics ones were printed before the run: print_warnings);
    # a file of an older vivsim has them in `warnings`
    metric = summary.get("metric_warnings", summary.get("warnings"))
    if metric:
        say(f"warning: {metric}; these metrics are indicative only")
    say(f"wrote {path}")


def print_warnings(lines: list[str]) -> None:
    """The physics warnings of a scenario (vivsim.scenario.physics), one line each on stderr."""
    for line in lines:
        say(f"warning: {one_line(line)}", err=True)


def parse_dof(dof: str | None) -> list[str] | None:
    """`--dof 'x,y'` or `'y'`: the axes (None: the scenario's own)."""
    if dof is None:
        return None
    axes = [a.strip() for a in dof.split(",") if a.strip()]
    if not axes or any(a not in ("x", "y") for a in axes) or "y" not in axes:
        raise ScenarioError(f"--dof: '{dof}' is not allowed: use 'x,y' or 'y'")
    return axes


def parse_sections(text: str) -> list[int]:
    """`--sections 2,11,14`: the report's section numbers (the range is checked by
    vivsim.report.build_report, which knows how many there are)."""
    try:
        numbers = [int(p) for p in text.split(",") if p.strip()]
    except ValueError:
        numbers = []
    if not numbers:
        raise ScenarioError(f"--sections: '{text}' is not allowed: give section numbers "
                            f"separated by commas, e.g. 2,11,14")  # fmt: skip
    return numbers


#: `vivsim calibrate --refine/--min-spacing` (calibration_runs.refine_sweep)
RefineOption = typer.Option(
    None, "--refine", min=0.0, help="add Navier-Stokes points midway between neighbours "
    "whose y_max differ by more than this fraction (e.g. 0.1), round by round")  # fmt: skip
MinSpacingOption = typer.Option(
    None, "--min-spacing", min=1e-3,
    help="--refine stops at this Ur spacing (default: calibration.MIN_SPACING, 0.125)")  # fmt: skip
EdgeSpacingOption = typer.Option(
    None, "--edge-spacing", min=1e-4,
    help="--refine then bisects the jumps in y_max it leaves (lock-in edges) to brackets "
    "this narrow, in Ur (default: calibration.EDGE_SPACING, 1/128)")  # fmt: skip
