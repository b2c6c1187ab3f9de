"""Numba's cache folder is keyed by the kernels' source (vivsim.kernel_cache): a kernel
that inlines one from another file must never load a cached compile of the old callee."""

from __future__ import annotations

import sys

import numba.core.config

from vivsim.common import kernel_cache


def _tree(root, kernel_body: str, other_body: str):
    (root / "fluid").mkdir(parents=True, exist_ok=True)
    (root / "fluid" / "poisson.py").write_text(f"from numba import njit\n{kernel_body}\n")
    (root / "plotting.py").write_text(other_body)
    return root


def test_key_changes_with_a_kernel_file_only(tmp_path):
    root = _tree(tmp_path, "x = 1", "y = 1")
    key = kernel_cache.kernel_source_key(root)
    assert kernel_cache.kernel_source_key(root) == key
    _tree(tmp_path, "x = 1", "y = 2")  # a file without numba: same compiled code
    assert kernel_cache.kernel_source_key(root) == key
    _tree(tmp_path, "x = 2", "y = 2")  # a kernel file changed: every kernel recompiles
    assert kernel_cache.kernel_source_key(root) != key


def test_cache_dir_keyed_once_and_inherited(tmp_path, monkeypatch):
    """Before numba is imported the environment is keyed (children inherit it); after, only
    numba's config: a changed NUMBA_* variable would make numba re-read them all."""
    keyed = str(tmp_path / (kernel_cache.PREFIX + kernel_cache.kernel_source_key()))
    before = numba.core.config.CACHE_DIR
    try:
        env = {"NUMBA_CACHE_DIR": str(tmp_path)}
        assert kernel_cache.key_numba_cache(env) == keyed
        assert env["NUMBA_CACHE_DIR"] == str(tmp_path)  # numba imported here: env untouched
        assert numba.core.config.CACHE_DIR == keyed
        assert kernel_cache.key_numba_cache({"NUMBA_CACHE_DIR": keyed}) == keyed  # not nested
        monkeypatch.delitem(sys.modules, "numba.core.config")  # as before numba's import
        env = {"NUMBA_CACHE_DIR": str(tmp_path)}
        assert kernel_cache.key_numba_cache(env) == keyed
        assert env["NUMBA_CACHE_DIR"] == keyed
    finally:
        numba.core.config.CACHE_DIR = before
    assert kernel_cache.key_numba_cache({}) is None  # unset: numba's default is kept


def test_this_process_runs_on_the_keyed_folder():
    """The test session's own cache (conftest sets NUMBA_CACHE_DIR before vivsim loads)."""
    folder = numba.core.config.CACHE_DIR
    assert folder.rsplit("/", 1)[-1] == kernel_cache.PREFIX + kernel_cache.kernel_source_key()
