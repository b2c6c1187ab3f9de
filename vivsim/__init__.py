"""vivsim: vortex-induced vibration of a spring-mounted cylinder and its active control.

Reproduces Ilbeigi, Bagherzadeh & Sharifi (2025), Physics of Fluids 37, 017150.
"""

__version__ = "0.1.0"


def solver_revision() -> str:
    """Hash of the source that determines a run's numbers (everything but the CLI, plots and
    the report): results cached by `vivsim sweep`/`report` are reused only while it holds."""
    import hashlib
    from pathlib import Path

    root = Path(__file__).parent
    skip = {"cli.py", "plotting.py", "docs.py"}
    h = hashlib.sha256(__version__.encode())
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root)
        if rel.parts[0] == "report" or rel.name in skip:
            continue
        h.update(str(rel).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]
