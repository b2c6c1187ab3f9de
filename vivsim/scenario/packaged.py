"""The example scenarios shipped inside the package (`vivsim scenarios`, `vivsim init`).

`vivsim/data/scenarios/` is a copy of the repository's `scenarios/` folder (the source;
`make scenarios` refreshes the copy and a test requires the two to be identical), so that
a plain `pip install vivsim` has the paper's cases, the validation sweep base and the demos.
A scenario argument of `run`, `validate` and `sweep --base` is a path, or, when no such
file exists, the name of a packaged scenario (`demo`, `paper-free`, `wake/wake-smc`, ...).
"""

from __future__ import annotations

import shutil
from pathlib import Path

from vivsim.common.errors import ScenarioError, one_line
from vivsim.common.paths import check_parents

#: the sweep's default base: the paper's FSI validation case (m* = 2.56, Re 150, 2-DOF)
SWEEP_BASE = "validation-sweep-base"


def directory() -> Path:
    """The packaged scenarios' folder (a real directory: the package is never zipped)."""
    return Path(__file__).resolve().parents[1] / "data" / "scenarios"


def names() -> list[str]:
    """Every packaged scenario as NAME (top level) or wake/NAME, sorted."""
    root = directory()
    return sorted(str(p.relative_to(root).with_suffix("")) for p in root.rglob("*.yaml"))


def path_of(name: str) -> Path:
    """The packaged file of `name` ('demo', 'demo.yaml', 'wake/wake-smc'); ScenarioError
    listing the names when there is none."""
    stem = name[:-5] if name.endswith(".yaml") else name
    if stem in names():
        return directory() / f"{stem}.yaml"
    raise ScenarioError(
        f"scenario file '{one_line(name)}' does not exist, and no packaged scenario has that "
        f"name (packaged: {', '.join(names())}; see 'vivsim scenarios')"
    )


def resolve(arg: str | Path) -> Path:
    """A scenario argument: an existing path as it is, else a packaged scenario's path."""
    p = Path(arg)
    if p.exists() or p.suffix not in ("", ".yaml") or len(p.parts) > 2:
        return p
    return path_of(str(arg))


def describe(name: str) -> str:
    """The scenario's `description`, or its first comment line."""
    import yaml

    text = path_of(name).read_text(encoding="utf-8")
    try:
        data = yaml.safe_load(text)
        if isinstance(data, dict) and data.get("description"):
            return str(data["description"])
    except yaml.YAMLError:
        pass
    comments = [ln.lstrip("# ").strip() for ln in text.splitlines() if ln.startswith("#")]
    return comments[0] if comments else ""


def copy_out(name: str, dest: Path, force: bool = False) -> Path:
    """Copy a packaged scenario to `dest` (a directory, or a .yaml file name); refuses to
    overwrite an existing file unless `force`."""
    src = path_of(name)
    dest = Path(dest)
    target = dest if dest.suffix in (".yaml", ".yml") else dest / src.name
    if dest.suffix not in (".yaml", ".yml") and dest.exists() and not dest.is_dir():
        raise ScenarioError(f"'{one_line(dest)}' is a file; give a folder or a .yaml file name")
    check_parents(target, "DIRECTORY")
    if target.is_dir():
        raise ScenarioError(f"'{one_line(target)}' is a directory")
    if target.exists() and not force:
        raise ScenarioError(f"'{one_line(target)}' already exists; give --force to replace it")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, target)
    except OSError as exc:
        from vivsim.common.errors import OutputError

        raise OutputError(f"cannot write {one_line(target)}: {exc.strerror or exc}") from None
    return target
