"""Checks of the paths a user names (vivsim.common): each mistake is one ScenarioError line
(exit 2) that names the option, before anything is run or written."""

from __future__ import annotations

from pathlib import Path

from vivsim.common.errors import ScenarioError, one_line


def check_parents(path: Path, option: str) -> None:
    """ScenarioError if a regular file stands where a folder above `path` must be."""
    for parent in Path(path).parents:
        if parent.exists():
            if not parent.is_dir():
                raise ScenarioError(f"{option}: '{one_line(parent)}' is a file, which is not "
                                    f"allowed: {one_line(path)} needs a folder there")  # fmt: skip
            return


def check_folder(path: Path, option: str, needs: str) -> None:
    """`path` must be a folder or creatable as one (`needs` says what is written there)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ScenarioError(f"{option}: '{one_line(path)}' is a file, which is not allowed: "
                            f"{needs} a folder")  # fmt: skip
    check_parents(path, option)


def check_file(path: Path, option: str, suffixes: tuple[str, ...]) -> None:
    """`path` must name a file with one of `suffixes`, not a folder, under folders that are
    folders."""
    path = Path(path)
    if path.is_dir():
        raise ScenarioError(f"{option}: '{one_line(path)}' is a folder, which is not allowed: "
                            f"give a file name ending {' or '.join(suffixes)}")  # fmt: skip
    if path.suffix.lower() not in suffixes:
        raise ScenarioError(f"{option}: '{one_line(path)}' has the extension "
                            f"'{one_line(path.suffix)}', which is not allowed: allowed "
                            f"{', '.join(suffixes)}")  # fmt: skip
    check_parents(path, option)
