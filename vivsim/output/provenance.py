"""Where a result came from: the solver revision that decides whether a stored result is
reused, the versions and the command line that made it."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path


def _git_revision() -> str:
    """The package's git commit (with '-dirty' for local changes), '' outside a checkout."""
    root = Path(__file__).resolve().parents[2]
    if not (root / ".git").exists():
        return ""
    try:
        def git(*args):
            return subprocess.run(["git", "-C", str(root), *args], capture_output=True,
                                  text=True, timeout=5).stdout.strip()  # fmt: skip

        rev = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no", "--", "vivsim")
        return f"{rev}-dirty" if rev and dirty else rev
    except (OSError, subprocess.SubprocessError):
        return ""


_CACHE: dict[str, dict] = {}


def provenance() -> dict[str, str]:
    """Where a result came from: versions, git revision, the command line, the host."""
    if "p" not in _CACHE:
        import h5py
        import numpy

        try:
            import numba

            numba_version = numba.__version__
        except ImportError:  # pragma: no cover - numba is a dependency
            numba_version = ""
        _CACHE["p"] = {
            "git_revision": _git_revision(),
            "python_version": platform.python_version(),
            "numpy_version": numpy.__version__,
            "numba_version": numba_version,
            "h5py_version": h5py.__version__,
            "hdf5_version": h5py.version.hdf5_version,
            "platform": platform.platform(),
        }
    return {**_CACHE["p"], "command_line": " ".join([os.path.basename(sys.argv[0]),
                                                     *sys.argv[1:]])}  # fmt: skip


#: the modules whose code determines a run's numbers (solver_revision hashes them)
NUMERICS = (
    "fluid",
    "control",
    "body",
    "simulation",
    "scenario",
    "common",
    "post/metrics.py",
    "output/schema.py",
)


def solver_revision() -> str:
    """Hash of the code that determines a run's numbers: results cached by `vivsim sweep`
    and `vivsim report` are reused only while it holds. It hashes the syntax tree, so
    comments and formatting do not count, code and docstrings do."""
    import ast
    import hashlib

    from vivsim._version import __version__

    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256(__version__.encode())
    for name in NUMERICS:
        for path in (
            sorted((root / name).rglob("*.py")) if (root / name).is_dir() else [root / name]
        ):
            h.update(str(path.relative_to(root)).encode())
            h.update(ast.dump(ast.parse(path.read_text(encoding="utf-8"))).encode())
    return h.hexdigest()[:16]
