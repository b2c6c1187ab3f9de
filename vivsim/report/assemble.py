"""REPORT.md from its sections: provenance lines, caption numbers, partial regeneration.

Every section ends with the line that says when, by which vivsim and at which solver
revision it was generated (`section_stamp`). `vivsim report --sections 2,11` regenerates
only those sections and splices them into the existing REPORT.md (`splice`); the other
sections keep their text and their own provenance line, so a report whose sections come
from different solver revisions says so section by section. Table and figure numbers are
counted over the whole document afterwards (`renumber`).
"""

from __future__ import annotations

import itertools
import re

#: the heading of a section: '## 12. Fixed cylinder ...' -> 12
_HEADING = re.compile(r"^## (\d+)\. ", flags=re.M)
_GENERATED = re.compile(r"^Generated (\d{4}-\d\d-\d\d \d\d:\d\d) by vivsim", flags=re.M)
PROVENANCE_PREFIX = "*Section generated "
KEPT_PREFIX = "*Section kept from the report generated "


def section_stamp(when: str, version: str, revision: str) -> str:
    return f"{PROVENANCE_PREFIX}{when} by vivsim {version}, solver revision `{revision}`.*\n"


def parse_sections(text: str) -> tuple[str, dict[int, str]]:
    """(header, {number: section text}) of a REPORT.md."""
    starts = [(m.start(), int(m.group(1))) for m in _HEADING.finditer(text)]
    header = text[: starts[0][0]] if starts else text
    sections = {}
    for (pos, number), nxt in zip(starts, [*starts[1:], (len(text), None)]):
        sections[number] = text[pos : nxt[0]].rstrip("\n") + "\n"
    return header, sections


def generated_at(header: str) -> str:
    """The date an existing report's header gives ('?' when it gives none)."""
    m = _GENERATED.search(header)
    return m.group(1) if m else "?"


def splice(old: str, new: dict[int, str]) -> tuple[dict[int, str], list[int]]:
    """The old report's sections with `new` put in (or added); returns the merged
    sections and the numbers kept from the old report. A kept section that predates
    provenance lines gets one naming the old report's date."""
    old_header, sections = parse_sections(old)
    kept = sorted(set(sections) - set(new))
    when = generated_at(old_header)
    for number in kept:
        if PROVENANCE_PREFIX not in sections[number] and KEPT_PREFIX not in sections[number]:
            sections[number] += (f"\n{KEPT_PREFIX}{when} (it predates the per-section "
                                 f"solver revision).*\n")  # fmt: skip
    sections.update(new)
    return dict(sorted(sections.items())), kept


def renumber(text: str) -> str:
    """Number the table and figure captions 1, 2, ... in document order."""
    for pattern, label in ((r"^\*\*Table \d+\.", "**Table"), (r"^\*Figure \d+\.", "*Figure")):
        text = _number(text, pattern, label)
    return text


def _number(text: str, pattern: str, label: str) -> str:
    counter = itertools.count(1)
    return re.sub(pattern, lambda _m: f"{label} {next(counter)}.", text, flags=re.M)
