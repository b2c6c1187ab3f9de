"""One exclusive lock per output file (`NAME.h5.lock`), held while a run writes it.

An OS lock (filelock: fcntl/flock on POSIX, msvcrt on Windows) on the lock file: the
kernel releases it when the process ends however it ends, so a lock of a dead process
can never block a later run, and a lock file left behind is simply reused. A second run
on a file being written is refused at once (no waiting).
"""

from __future__ import annotations

from pathlib import Path

from filelock import FileLock, Timeout

from vivsim.common.errors import OutputError


def lock_path(final: Path) -> Path:
    return final.with_name(final.name + ".lock")


class OutputLock:
    """acquire() or OutputError naming the lock; release() removes the lock file."""

    def __init__(self, final: Path):
        self.final = Path(final)
        self.path = lock_path(self.final)
        self._lock = FileLock(str(self.path), timeout=0)
        self.held = False

    def acquire(self) -> None:
        try:
            self._lock.acquire(timeout=0)
        except Timeout:
            raise OutputError(
                f"{self.final.name} is being written by another run "
                f"(lock {self.path}); wait for it to finish"
            ) from None
        except OSError as exc:
            raise OutputError(f"cannot write in {self.path.parent}: {exc.strerror}") from None
        self.held = True

    def release(self) -> None:
        if self.held:
            # removed while still held: a run that opened the old file fails to lock it
            self.path.unlink(missing_ok=True)
            self._lock.release()
            self.held = False
