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


class OutputError(VivsimError):
    """An output that cannot be written (unwritable directory, full disk, locked file)."""

    exit_code = 1


class CheckpointError(VivsimError):
    """A checkpoint that cannot be resumed from (truncated, corrupt, inconsistent)."""

    exit_code = 1
