"""Progress of runs, sweeps and the report, on a terminal and off it.

On a terminal (stderr is a TTY) a Rich bar; anywhere else (nohup, SLURM, CI, a pipe, a
file) one plain line on stderr every `interval()` seconds of wall time, so a batch log
shows that the job is alive, how far it is and when it will finish:

    run paper-free: t = 42.0 / 200 s (21 %), 1480 steps/s, elapsed 31 s, ETA 1 min 57 s
    sweep: 3/13 points done, elapsed 6 min 2 s, ETA 20 min 7 s

The interval is `VIVSIM_PROGRESS_EVERY` (seconds, default 30). Lines go to stderr, so
stdout keeps only results (and `--json` output stays parseable).
"""

from __future__ import annotations

import os
import sys
import threading
import time
from contextlib import contextmanager

#: environment variable: seconds between two plain progress lines
EVERY_ENV = "VIVSIM_PROGRESS_EVERY"
DEFAULT_EVERY = 30.0


def interval() -> float:
    """Seconds between plain progress lines (VIVSIM_PROGRESS_EVERY, default 30, >= 0.1)."""
    try:
        value = float(os.environ.get(EVERY_ENV, DEFAULT_EVERY))
    except ValueError:
        value = DEFAULT_EVERY
    return max(value, 0.1) if value == value else DEFAULT_EVERY


def human(seconds: float) -> str:
    """'42 s', '3 min 5 s', '2 h 10 min'."""
    if not seconds == seconds or seconds == float("inf"):
        return "?"
    s = int(round(max(seconds, 0.0)))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60} s"
    return f"{s // 3600} h {(s % 3600) // 60} min"


def _say(stream, text: str) -> None:
    stream.write(text + "\n")
    stream.flush()


def _is_tty(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


class RunLines:
    """`progress(t, k)` of one run as a plain line every `every` seconds of wall time."""

    def __init__(self, label: str, total: float, stream, every: float):
        self.label, self.total, self.stream, self.every = label, total, stream, every
        self.start = time.perf_counter()
        self.first: tuple[float, float, int] | None = None  # (wall, t, k) of the first call
        self.last_line = -float("inf")
        self.t, self.k = 0.0, 0

    def line(self, now: float) -> str:
        elapsed = now - self.start
        head = f"{self.label}: t = {self.t:.1f} / {self.total:g} s"
        if self.total > 0:
            head += f" ({100.0 * self.t / self.total:.0f} %)"
        if self.first is None or now <= self.first[0] or self.t <= self.first[1]:
            return f"{head}, elapsed {human(elapsed)}"
        w0, t0, k0 = self.first
        rate = (self.k - k0) / (now - w0)
        eta = (self.total - self.t) * (now - w0) / (self.t - t0)
        return f"{head}, {rate:.0f} steps/s, elapsed {human(elapsed)}, ETA {human(eta)}"

    def __call__(self, t: float, k: int) -> None:
        now = time.perf_counter()
        self.t, self.k = float(t), int(k)
        if self.first is None:
            self.first = (now, self.t, self.k)
        if now - self.last_line >= self.every:
            self.last_line = now
            _say(self.stream, self.line(now))

    def close(self) -> None:
        _say(self.stream, self.line(time.perf_counter()) + " (done)")


class CountLines:
    """`progress(done, total)` of a sweep, the report or calibrate: a line at each
    completion and a heartbeat every `every` seconds from a background thread while
    nothing completes; `skip(count)` as in count_progress."""

    def __init__(self, label: str, unit: str, total: int, stream, every: float):
        self.label, self.unit, self.stream, self.every = label, unit, stream, every
        self.done, self.total = 0, total
        self.start = time.perf_counter()
        self.skipped = 0  # of done, those that took no work (reused runs): not in the rate
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._beat, daemon=True)
        self._thread.start()

    def line(self) -> str:
        elapsed = time.perf_counter() - self.start
        text = f"{self.label}: {self.done}/{self.total} {self.unit} done, elapsed {human(elapsed)}"
        made = self.done - self.skipped
        if made > 0 and self.done < self.total:
            text += f", ETA {human(elapsed / made * (self.total - self.done))}"
        return text

    def _beat(self) -> None:
        while not self._stop.wait(self.every):
            with self._lock:
                _say(self.stream, self.line())

    def skip(self, count: int) -> None:
        """`count` of the runs reported done took no work (reused): not in the ETA's rate."""
        with self._lock:
            self.skipped += int(count)

    def __call__(self, done: int, total: int) -> None:
        with self._lock:
            self.done, self.total = int(done), int(total)
            _say(self.stream, self.line())

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)


@contextmanager
def run_progress(label: str, total: float, quiet: bool = False, stream=None):
    """A progress callback `(t, k)` for one run: a Rich bar on a terminal, plain lines
    elsewhere, None when `quiet`."""
    stream = stream if stream is not None else sys.stderr
    if quiet:
        yield None
        return
    if not _is_tty(stream):
        lines = RunLines(label, total, stream, interval())
        yield lines
        lines.close()
        return
    with _rich_run_bar(total, stream) as bar:
        yield bar


@contextmanager
def count_progress(label: str, unit: str, total: int, quiet: bool = False, stream=None):
    """A progress callback `(done, total)` for many runs (sweep, report, calibrate); its
    `skip(count)` says that `count` of the runs to be reported took no work (reused), so
    that the ETA's rate leaves them out."""
    stream = stream if stream is not None else sys.stderr
    if quiet:
        yield None
        return
    if not _is_tty(stream):
        lines = CountLines(label, unit, total, stream, interval())
        try:
            yield lines
        finally:
            lines.close()
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    console = Console(file=stream, markup=False, emoji=False, highlight=False)
    with Progress(label, BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  console=console) as bar:  # fmt: skip
        task = bar.add_task(label, total=total)
        yield _RichCount(bar, task)


class _RichCount:
    """count_progress's callback on a terminal: a Rich bar whose ETA leaves out the runs
    that took no work (`skip`; Rich's rate is reset after them)."""

    def __init__(self, bar, task):
        self.bar, self.task, self.skipped = bar, task, False

    def skip(self, count: int) -> None:
        self.skipped = self.skipped or count > 0

    def __call__(self, done: int, total: int) -> None:
        if self.skipped:  # reused runs, done at once: the rate starts after them
            self.bar.reset(self.task, total=total, completed=done)
            self.skipped = False
        self.bar.update(self.task, completed=done, total=total)


@contextmanager
def _rich_run_bar(total: float, stream):
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("t = {task.completed:.2f} / {task.total:.0f} s"),
        TextColumn("{task.fields[rate]:.0f} steps/s"),
        TimeRemainingColumn(),
    )
    console = Console(file=stream, markup=False, emoji=False, highlight=False)
    with Progress(*columns, console=console, transient=False) as bar:
        task = bar.add_task("running", total=total, rate=0.0)
        state = {"t0": None, "k0": 0}

        def update(t: float, k: int) -> None:
            now = time.perf_counter()
            if state["t0"] is None:
                state["t0"], state["k0"] = now, k
            elapsed = now - state["t0"]
            rate = (k - state["k0"]) / elapsed if elapsed > 0 else 0.0
            bar.update(task, completed=t, rate=rate)

        yield update
