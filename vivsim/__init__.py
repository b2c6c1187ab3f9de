"""vivsim: vortex-induced vibration of a spring-mounted cylinder and its active control.

Reproduces Ilbeigi, Bagherzadeh & Sharifi (2025), Physics of Fluids 37, 017150.
"""

__version__ = "0.1.0"

from .kernel_cache import key_numba_cache as _key_numba_cache  # noqa: E402

_key_numba_cache()  # before any kernel module imports numba


#: the modules whose code determines a run's numbers (solver_revision hashes them)
NUMERICS = (
    "fluid",
    "control",
    "structure.py",
    "simulation.py",
    "scenario",
    "parameters.py",
    "motion.py",
    "sampling.py",
    "continuation.py",
    "analysis.py",
    "units.py",
)


def solver_revision() -> str:
    """Hash of the code that determines a run's numbers: results cached by `vivsim sweep`
    and `vivsim report` are reused only while it holds. It hashes the syntax tree, so
    comments and formatting do not count, code and docstrings do."""
    import ast
    import hashlib
    from pathlib import Path

    root = Path(__file__).parent
    h = hashlib.sha256(__version__.encode())
    for name in NUMERICS:
        for path in (
            sorted((root / name).rglob("*.py")) if (root / name).is_dir() else [root / name]
        ):
            h.update(str(path.relative_to(root)).encode())
            h.update(ast.dump(ast.parse(path.read_text(encoding="utf-8"))).encode())
    return h.hexdigest()[:16]


def run(scenario, out=None, **kwargs):
    """Run a scenario (path, packaged name, LoadedScenario or dict) and return its
    `vivsim.io.Result`; overrides as `time__end=50` or `overrides={"time.end": 50}`.
    See vivsim.api.run."""
    from .api import run as _run

    return _run(scenario, out, **kwargs)


def load(path):
    """A result file as an xarray DataTree (needs `pip install "vivsim[xarray]"`).
    See vivsim.api.load."""
    from .api import load as _load

    return _load(path)
