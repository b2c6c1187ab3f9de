"""The `vivsim` command line (Typer): the application and its shared options in
vivsim.cli.app, the commands of one run in vivsim.cli.commands (run, validate, plot,
animate, scenarios, init), those of many in vivsim.cli.studies (sweep, calibrate, report),
a flow actuator's step identification in vivsim.cli.identify,
what they share in vivsim.cli.common."""

import sys

from vivsim.common import interrupt as _interrupt

try:  # Ctrl-C while the libraries load: no traceback
    from vivsim.cli import commands, identify, studies  # noqa: F401 - they register the commands
    from vivsim.cli.app import app
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None
finally:  # held since the package's import where this is the command line
    _interrupt.release()

__all__ = ["app", "main"]


def main() -> None:  # console-script entry point
    from vivsim.cli.common import leave_after_fmu_failure

    try:
        app()
    except KeyboardInterrupt:  # between Typer's own steps
        sys.stderr.write("interrupted\n")
        raise SystemExit(130) from None
    except SystemExit as exc:  # the command's exit code
        if isinstance(exc.code, int):
            leave_after_fmu_failure(exc.code)
        raise
