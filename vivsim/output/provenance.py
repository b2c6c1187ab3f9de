"""Where a result came from: the solver revision that decides whether a stored result is
reused, the versions and the command line that made it."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import threading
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


_CACHE: dict = {}
_LOCK = threading.Lock()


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


#: the module that writes a result: what it imports, at any depth, decides the numbers
RESULT_WRITER = "vivsim.simulation.runner"


def _module_files(root: Path) -> dict[str, Path]:
    """vivsim's modules by dotted name -> file."""
    out = {}
    for path in root.rglob("*.py"):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _tree(path: Path, trees: dict):
    """The syntax tree of `path`, parsed once per revision (`trees` holds them)."""
    import ast

    if path not in trees:
        trees[path] = ast.parse(path.read_text(encoding="utf-8"))
    return trees[path]


def _imports(name: str, path: Path, modules: dict[str, Path], trees: dict) -> set[str]:
    """The vivsim modules `name` imports anywhere (function-level included), names as
    strings (the registries' MODULES), and the packages above each."""
    import ast

    tree = _tree(path, trees)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, *([node.module] if node.module else [])])
            found.add(base)
            found.update(f"{base}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            found.add(node.value)
    out = set()
    for m in found & set(modules):
        parts = m.split(".")
        out.update(".".join(parts[:k]) for k in range(1, len(parts) + 1))
    return out & set(modules)


def result_sources(root: Path | None = None, trees: dict | None = None) -> list[Path]:
    """The source files a result depends on: every module reachable from RESULT_WRITER by
    imports or registry entries, derived from the code (nothing is listed by hand).
    `trees` keeps the files' syntax trees for the caller."""
    root = Path(__file__).resolve().parents[1] if root is None else Path(root)
    modules, trees = _module_files(root), {} if trees is None else trees
    seen, todo = set(), [RESULT_WRITER]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        todo.extend(_imports(name, modules[name], modules, trees) - seen)
    return sorted(modules[m] for m in seen)


def result_data(root: Path | None = None) -> list[Path]:
    """The package's data files (reference values, calibrations, packaged scenarios)."""
    root = Path(__file__).resolve().parents[1] if root is None else Path(root)
    return sorted(p for p in (root / "data").rglob("*") if p.is_file())


def solver_revision(root: Path | None = None) -> str:
    """Hash of what determines a run's numbers: the sources of `result_sources` (their
    syntax trees: comments and formatting do not count, code and docstrings do) and the
    bytes of the data files. Results cached by `vivsim sweep` and `vivsim report` are
    reused only while it holds."""
    if root is None:
        with _LOCK:  # once per process; Python 3.11's ast is not safe in parallel threads
            if "revision" not in _CACHE:
                _CACHE["revision"] = _stored_revision(Path(__file__).resolve().parents[1])
            return _CACHE["revision"]
    return _revision(Path(root))


#: revisions already computed, by the hash of every byte they could depend on
REVISIONS_FILE = "solver-revisions.json"


def _revisions_file() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "vivsim" / REVISIONS_FILE


def _stored_revision(base: Path) -> str:
    """`_revision(base)`, looked up by the hash of the bytes of every source and data file
    of the package (parsing the sources takes ~1 s a process): a changed byte anywhere is
    a new key, so a stored revision is never stale. The store is best effort."""
    import hashlib
    import json

    from vivsim._version import __version__

    h = hashlib.sha256(__version__.encode())
    for path in [*sorted(base.rglob("*.py")), *result_data(base)]:
        h.update(str(path.relative_to(base)).encode() + b"\0" + path.read_bytes() + b"\0")
    key, store = h.hexdigest(), _revisions_file()
    try:
        known = json.loads(store.read_text())
    except (OSError, ValueError):
        known = {}
    known = known if isinstance(known, dict) else {}
    if isinstance(known.get(key), str):
        return known[key]
    revision = _revision(base)
    try:  # the newest 64 kept; written whole, then renamed over the old
        known = {**dict(list(known.items())[-63:]), key: revision}
        store.parent.mkdir(parents=True, exist_ok=True)
        tmp = store.with_name(f"{store.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(known))
        os.replace(tmp, store)
    except OSError:
        pass
    return revision


def _revision(base: Path) -> str:
    import ast
    import hashlib

    from vivsim._version import __version__

    h, trees = hashlib.sha256(__version__.encode()), {}
    for path in result_sources(base, trees):
        h.update(str(path.relative_to(base)).encode())
        h.update(ast.dump(_tree(path, trees)).encode())
    for path in result_data(base):
        h.update(str(path.relative_to(base)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]
