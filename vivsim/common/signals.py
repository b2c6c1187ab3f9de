"""Signals that asked a process to stop, remembered where nobody was listening yet.

A sweep's worker process receives SIGINT when its command is interrupted; if that comes
while the worker is between points, or building a point's run, the run's own handler
(vivsim.simulation.runner) is not installed yet. The worker's handler records it here, and
the run stops at its first chance, writing its checkpoint, instead of running on.
"""

from __future__ import annotations

import signal

#: the signal number asked for and not yet acted on (None: none)
PENDING: dict[str, int | None] = {"signal": None}


def remember(signum, frame) -> None:
    """A handler that only records the signal (vivsim.batch.pool's workers use it)."""
    PENDING["signal"] = signum


def take() -> int | None:
    """The pending signal, cleared."""
    signum, PENDING["signal"] = PENDING["signal"], None
    return signum


def install_remembering() -> None:
    signal.signal(signal.SIGINT, remember)
