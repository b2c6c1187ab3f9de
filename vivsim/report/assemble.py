"""REPORT.md from its sections: provenance lines, caption numbers, partial regeneration,
the Methods appendix.

Every section ends with the line that says when, by which vivsim and at which solver
revision it was generated (`section_stamp`). `vivsim report --sections 2,11` regenerates
only those sections and splices them into the existing REPORT.md (`splice`); the other
sections keep their text and their own provenance line, so a report whose sections come
from different solver revisions says so section by section. Table and figure numbers are
counted over the whole document afterwards (`renumber`).

After the last section comes the Methods appendix (`METHODS_HEADING`): the definitions of
the whole report, then one subsection per section ('### Methods of section 2: ...') with
what its captions leave out. A section and its subsection are written together, so a
partial regeneration replaces both and keeps both of every other section
(`splice_methods`); a section of a report older than the appendix has no subsection.
"""

from __future__ import annotations

import itertools
import re

#: the heading of a section: '## 12. Fixed cylinder ...' -> 12
_HEADING = re.compile(r"^## (\d+)\. ", flags=re.M)
_GENERATED = re.compile(r"^Generated (\d{4}-\d\d-\d\d \d\d:\d\d) by vivsim", flags=re.M)
#: the appendix's heading, and its subsections' ('### Methods of section 12: ...' -> 12)
METHODS_HEADING = "## Methods"
_APPENDIX = re.compile(r"^## Methods\s*$", flags=re.M)
_METHODS_OF = re.compile(r"^### Methods of section (\d+)\b", flags=re.M)
GENERAL_METHODS = "### Methods of the whole report"
PROVENANCE_PREFIX = "*Section generated "
KEPT_PREFIX = "*Section kept from the report generated "


def section_stamp(when: str, version: str, revision: str) -> str:
    return f"{PROVENANCE_PREFIX}{when} by vivsim {version}, solver revision `{revision}`.*\n"


def parse_sections(text: str) -> tuple[str, dict[int, str]]:
    """(header, {number: section text}) of a REPORT.md (the Methods appendix left out)."""
    text = split_appendix(text)[0]
    return _split(text, _HEADING)


def _split(text: str, heading: re.Pattern) -> tuple[str, dict[int, str]]:
    """(text before the first heading, {number: text from its heading to the next})."""
    starts = [(m.start(), int(m.group(1))) for m in heading.finditer(text)]
    head = text[: starts[0][0]] if starts else text
    parts = {}
    for (pos, number), nxt in zip(starts, [*starts[1:], (len(text), None)]):
        parts[number] = text[pos : nxt[0]].rstrip("\n") + "\n"
    return head, parts


def split_appendix(text: str) -> tuple[str, str]:
    """(the report up to the Methods appendix, the appendix; '' when it has none)."""
    m = _APPENDIX.search(text)
    return (text, "") if m is None else (text[: m.start()], text[m.start() :])


def parse_methods(text: str) -> dict[int, str]:
    """{section number: its Methods subsection, heading included} of a REPORT.md."""
    return _split(split_appendix(text)[1], _METHODS_OF)[1]


def methods_block(number: int, title: str, text: str) -> str:
    """A section's Methods subsection ('' when the section has nothing for it)."""
    if not text.strip():
        return ""
    return f"### Methods of section {number}: {title}\n\n{text.strip()}\n"


def splice_methods(old: str, new: dict[int, str]) -> dict[int, str]:
    """The old report's Methods subsections with those of the regenerated sections `new`
    put in (an empty one removes the old); in section order."""
    merged = {**parse_methods(old), **new}
    return {n: merged[n] for n in sorted(merged) if merged[n]}


def appendix(general: str, methods: dict[int, str]) -> str:
    """The Methods appendix: the whole report's definitions, then each section's."""
    parts = [f"{METHODS_HEADING}\n", f"{GENERAL_METHODS}\n\n{general.strip()}\n"]
    parts += [methods[n] for n in sorted(methods) if methods[n]]
    return "\n".join(parts)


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
