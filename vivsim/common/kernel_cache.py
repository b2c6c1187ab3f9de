"""Numba's on-disk cache of vivsim's compiled kernels, keyed by the kernels' source.

Numba checks a cached function against its own source file only: a kernel that calls (or
inlines) one from another file keeps the old compiled callee when only that file changes,
and would run stale code, silently (a changed array layout in poisson.py ran a cached
ns_step.projection_step into a CFL blow-up). Where NUMBA_CACHE_DIR is set (the Makefile
sets it), `key_numba_cache` points it at a subfolder named by a hash of every vivsim
source file that uses numba, so any change to a kernel compiles all of them afresh, once.
Without NUMBA_CACHE_DIR numba's default (__pycache__ beside each file) is kept: an
installed package's files change together, on upgrade.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

PREFIX = "vivsim-"


def kernel_source_key(root: Path | None = None) -> str:
    """A short hash of the bytes of every vivsim source file that mentions numba."""
    root = Path(__file__).resolve().parents[1] if root is None else root
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        text = path.read_bytes()
        if b"numba" in text:
            h.update(str(path.relative_to(root)).encode())
            h.update(text)
    return h.hexdigest()[:16]


def key_numba_cache(environ=os.environ) -> str | None:
    """NUMBA_CACHE_DIR <- its own subfolder for today's kernel sources (idempotent: a child
    process that inherits the keyed folder keeps it); returns the folder, or None where
    NUMBA_CACHE_DIR is unset. Where numba is already imported, numba's config is set
    instead of the environment."""
    base = environ.get("NUMBA_CACHE_DIR")
    if not base:
        return None
    folder = PREFIX + kernel_source_key()
    keyed = base if Path(base).name == folder else str(Path(base) / folder)
    config = sys.modules.get("numba.core.config")
    if config is None:
        environ["NUMBA_CACHE_DIR"] = keyed  # numba reads it at import; children inherit it
    else:
        # numba imported first: set its config alone. A changed NUMBA_* variable makes
        # numba re-read all of them at its next compile, NUMBA_NUM_THREADS included, which
        # fails once its pool runs on another affinity (pytest-xdist's pinned workers);
        # children key the inherited base themselves when they import vivsim.
        config.CACHE_DIR = keyed
    return keyed


_COMPILED: set[str] = set()


def compile_once(name: str, compile_kernels) -> None:
    """compile_kernels() once per process, and once across the processes that share the
    keyed cache folder: the first compiles and writes numba's cache under a file lock, the
    others wait for it and then load what it wrote (a second process compiling the same
    kernels at once would only repeat the work, and concurrent writes of one cache entry
    are a known source of crashes). Without NUMBA_CACHE_DIR each process compiles itself."""
    if name in _COMPILED:
        return
    _COMPILED.add(name)
    from numba.core.config import CACHE_DIR

    if not CACHE_DIR:
        compile_kernels()
        return
    from filelock import FileLock

    folder = Path(CACHE_DIR)
    folder.mkdir(parents=True, exist_ok=True)
    with FileLock(str(folder / f"{name}.lock")):
        compile_kernels()  # the second process finds the cache and only loads it
