"""Ctrl-C while the command line loads: one line and exit 130, never a traceback.

Until the libraries are loaded nothing has been written, so the start-up handler leaves
at once (os._exit). Raising KeyboardInterrupt instead could land in an import's weakref
callback, where Python prints it as an ignored exception and carries on. The package's
import holds SIGINT for the command line alone; vivsim.cli hands it back to Python's own
handler once its imports are done: a run's Ctrl-C then checkpoints as always.
"""

from __future__ import annotations

import os
import signal
import sys


def leave_at_start_up(signum, frame) -> None:
    sys.stderr.write("interrupted\n")
    os._exit(130)


#: the modules `python -m` runs as the `vivsim` command
COMMAND_MODULES = ("vivsim", "vivsim.cli")


def command_line_starting() -> bool:
    """Whether this process is the `vivsim` command being started: the console script,
    or `python -m vivsim` / `python -m vivsim.cli` (sys.orig_argv names the module)."""
    first = sys.argv[0] if sys.argv else ""
    if os.path.basename(first) in ("vivsim", "vivsim.exe"):
        return True
    argv = list(getattr(sys, "orig_argv", []))
    return any(a == "-m" and b in COMMAND_MODULES for a, b in zip(argv, argv[1:]))


def holding() -> bool:
    """Whether the start-up handler is installed."""
    return signal.getsignal(signal.SIGINT) is leave_at_start_up


def hold() -> None:
    """Install the start-up handler (not off the main thread, where signals cannot be
    handled)."""
    try:
        signal.signal(signal.SIGINT, leave_at_start_up)
    except ValueError:
        pass


def release() -> None:
    """Hand SIGINT back to Python's handler where the start-up handler holds it."""
    if holding():
        signal.signal(signal.SIGINT, signal.default_int_handler)
