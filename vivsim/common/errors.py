"""vivsim's exceptions. The CLI maps them to exit codes (README 'Failure behaviour')."""

import re

_BREAKS = re.compile(r"[^\S ]+")


def one_line(text: object) -> str:
    """`text` with every line break, tab or other non-space whitespace run made one space."""
    return _BREAKS.sub(" ", str(text))


class VivsimError(Exception):
    """Base class of vivsim's own errors."""

    exit_code = 1


class ScenarioError(VivsimError):
    """A bad scenario or bad arguments: one line naming the key, the value, what is allowed."""

    exit_code = 2


class DivergenceError(VivsimError):
    """The solution blew up (NaN/Inf or a CFL above the scheme's limit)."""

    exit_code = 1

    def __init__(self, message: str, *, t: float, step: int, cfl: float):
        super().__init__(message)
        self.t = t
        self.step = step
        self.cfl = cfl

    def __reduce__(self):  # keyword-only fields: pickled whole across a process pool
        return _divergence, (str(self), self.t, self.step, self.cfl)


def _divergence(message: str, t: float, step: int, cfl: float) -> DivergenceError:
    return DivergenceError(message, t=t, step=step, cfl=cfl)


class OutputError(VivsimError):
    """An output that cannot be written (unwritable directory, full disk, locked file)."""

    exit_code = 1


class CheckpointError(VivsimError):
    """A checkpoint that cannot be resumed from (truncated, corrupt, inconsistent)."""

    exit_code = 1


class Terminated(KeyboardInterrupt):
    """SIGTERM, turned into an exception where vivsim handles it (`terminate_as_interrupt`):
    a run or a sweep stops as it does at Ctrl-C, and the command exits 143."""

    exit_code = 143


class terminate_as_interrupt:  # noqa: N801 - used as a function: `with terminate_as_interrupt():`
    """SIGTERM raises Terminated in the main thread while inside (elsewhere: nothing)."""

    def __enter__(self):
        import signal
        import threading

        self.previous = None
        if threading.current_thread() is threading.main_thread() and hasattr(signal, "SIGTERM"):
            def handler(signum, frame):
                raise Terminated()

            self.previous = signal.signal(signal.SIGTERM, handler)
        return self

    def __exit__(self, *exc):
        if self.previous is not None:
            import signal

            signal.signal(signal.SIGTERM, self.previous)
