"""The tutorials run: every page of docs/tutorials/ (but its index) is executed, its code
blocks in order, in one namespace per page, in a fresh temporary working directory, so
that nothing is written into the repository. The tutorials assert what they claim.

The convention (stated on docs/tutorials/index.md too), by the fence's info string:
- ```python            runs;
- ```python title="not run"   is shown, never run;
- ```python title="FILE" or ```yaml title="FILE" (FILE a file name, no spaces) is written
  to FILE in the working directory when the page reaches it (a module, a scenario file);
- anything else (sh, text, toml, yaml without a title) never runs.
"""

from __future__ import annotations

import linecache
import os
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TUTORIALS = sorted(p for p in (ROOT / "docs" / "tutorials").glob("*.md") if p.name != "index.md")
FENCE = re.compile(r"^```([^\n]*)\n(.*?)^```[ \t]*$", re.S | re.M)
TITLE = re.compile(r'title="([^"]*)"')


def blocks(text: str) -> list[tuple[str, str, str]]:
    """(action, target, code) of each block in order: ('run', '', code) or ('write', FILE,
    code); blocks that never run are left out."""
    out = []
    for info, code in FENCE.findall(text):
        words = info.strip().split(None, 1)
        lang = words[0] if words else ""
        title = TITLE.search(info)
        name = title.group(1) if title else None
        if lang == "python" and name is None:
            out.append(("run", "", code))
        elif lang in ("python", "yaml") and name and re.fullmatch(r"[\w.-]+\.\w+", name):
            out.append(("write", name, code))
    return out


def test_the_convention_finds_code_on_every_page():
    assert len(TUTORIALS) >= 4
    for page in TUTORIALS:
        assert any(a == "run" for a, _, _ in blocks(page.read_text(encoding="utf-8"))), page
    sample = ('```python\nx = 1\n```\n```python title="not run"\ny\n```\n'
              '```yaml title="a.yaml"\nk: 1\n```\n```sh\nls\n```\n')
    assert blocks(sample) == [("run", "", "x = 1\n"), ("write", "a.yaml", "k: 1\n")]


@pytest.fixture
def isolated(tmp_path, monkeypatch):
    """cwd = tmp_path; afterwards sys.path as it was, and the modules that the tutorial
    wrote (a plug-in) forgotten, so that no other test sees them."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    path = list(sys.path)
    yield tmp_path
    sys.path[:] = path
    for name, module in list(sys.modules.items()):
        if str(getattr(module, "__file__", None) or "").startswith(str(tmp_path)):
            del sys.modules[name]


@pytest.mark.parametrize(
    "page",
    # each page runs whole simulations, seconds to tens of seconds on a busy machine: slow
    # (part of make test, not of make test-fast)
    [pytest.param(p, id=p.stem, marks=pytest.mark.slow) for p in TUTORIALS],
)
def test_tutorial_runs(page, isolated):
    namespace = {"__name__": f"tutorial_{page.stem.replace('-', '_')}"}
    for i, (action, target, code) in enumerate(blocks(page.read_text(encoding="utf-8"))):
        if action == "write":
            (isolated / target).write_text(code, encoding="utf-8")
            continue
        name = f"{page.relative_to(ROOT)} block {i + 1}"
        linecache.cache[name] = (len(code), None, code.splitlines(True), name)  # tracebacks
        compiled = compile(code, name, "exec")
        exec(compiled, namespace)  # noqa: S102 - the tutorial's own code, asserting itself
    assert not any(Path(ROOT, name).exists() for name in ("runs", "sweep", "policy.npz")), (
        "a tutorial wrote into the repository")
    assert os.getcwd() == str(isolated)
