"""The README and the documentation's own pages: a short README whose few numbers are
still those of the files they are copied from, links that lead somewhere, no dates (the
pages describe the code, not its history), and the layers contract shown as it is."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
#: the pages written by hand (the hook adds the generated ones from results/ at build time)
PAGES = sorted((ROOT / "docs").rglob("*.md"))
ISO_DATE = re.compile(r"\b20\d\d-\d\d-\d\d\b")


def test_readme_is_short_and_undated():
    assert len(README.splitlines()) <= 250
    assert not ISO_DATE.search(README), ISO_DATE.search(README).group(0)
    assert "make run" in README and "make test" in README


def test_readme_headline_numbers_are_in_their_sources():
    block = README[README.index("<!-- headline:begin -->"):README.index("<!-- headline:end -->")]
    rows = [line.split("|")[1:-1] for line in block.splitlines() if line.startswith("| ")]
    rows = [r for r in rows if r[0].strip() not in ("what", "---")]
    assert len(rows) >= 4
    for what, value, source in rows:
        path = ROOT / source.strip().strip("`")
        text = path.read_text(encoding="utf-8")
        for number in re.findall(r"\d[\d,]*(?:\.\d+)?", value):
            if number not in ("1", "2", "2013"):  # counts of cores, the reference's year
                assert number in text, f"README: {what.strip()}: {number} is not in {source}"


def test_readme_links_lead_to_files():
    for target in re.findall(r"\]\(([^)#\s]+)", README):
        if not target.startswith(("http://", "https://")):
            assert (ROOT / target).exists(), target


def test_pages_are_undated():
    assert len(PAGES) >= 20
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        found = ISO_DATE.search(text) or re.search(r"measured on|the previous session", text)
        assert not found, f"{page.relative_to(ROOT)}: {found.group(0)}"


def test_architecture_page_shows_the_contract_of_pyproject():
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    page = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    shown = re.search(r"```toml\n(\[tool\.importlinter\].*?)```", page, re.S).group(1)
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert tomllib.loads(shown)["tool"]["importlinter"] == project["tool"]["importlinter"]
