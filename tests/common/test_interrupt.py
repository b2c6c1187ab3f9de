"""vivsim.common.interrupt: the start-up handler is the command line's alone, and it is handed
back to Python's once the command line has loaded (a run's Ctrl-C checkpoints)."""

from __future__ import annotations

import signal
import subprocess
import sys

import pytest

from vivsim.common import interrupt as _interrupt


@pytest.mark.parametrize("argv,orig,starting", [
    (["/usr/bin/vivsim", "run", "s.yaml"], ["python", "/usr/bin/vivsim"], True),
    (["-m", "run"], ["python", "-m", "vivsim.cli", "run"], True),
    (["-m"], ["python", "-m", "vivsim"], True),
    (["-m"], ["python", "-m", "mypackage"], False),  # a user's module importing vivsim
    (["-m"], ["python", "-m", "vivsim.report"], False),
    (["script.py"], ["python", "script.py"], False),
])  # fmt: skip
def test_only_the_command_line_is_starting(monkeypatch, argv, orig, starting):
    monkeypatch.setattr(sys, "argv", argv)
    monkeypatch.setattr(sys, "orig_argv", orig)
    assert _interrupt.command_line_starting() is starting


def test_release_hands_back_pythons_handler_not_the_start_up_one():
    before = signal.getsignal(signal.SIGINT)
    try:
        _interrupt.hold()  # as the package's import does for the command line
        assert _interrupt.holding()
        _interrupt.release()  # as vivsim.cli does once loaded
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, before)


def test_the_command_line_runs_with_pythons_handler():
    code = ("import sys, signal; sys.argv = ['vivsim']; import vivsim.cli; "
            "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "True", out.stderr
