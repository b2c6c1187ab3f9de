"""The report's prose rules: short openings and captions, counted in sentences.

Every section opens with at most MAX_SENTENCES sentences saying what it shows, and every
table or figure caption (its bold or italic title included) has at most MAX_SENTENCES;
the procedure, definitions and logs go to the report's Methods appendix
(vivsim.report.assemble). `sentences` counts them the way a reader would: a full stop
inside a number ('0.5'), after an abbreviation ('e.g.', 'et al.', 'vs.', 'Fig. 2') or an
initial ('S. Ilbeigi'), or in a caption's label ('Table 3.') ends no sentence.
"""

from __future__ import annotations

import re

#: the most sentences of a section's opening and of a caption
MAX_SENTENCES = 3
#: words whose full stop ends no sentence (compared in lower case, without the stop)
ABBREVIATIONS = frozenset({"e.g", "i.e", "al", "vs", "cf", "fig", "figs", "eq", "eqs",
                           "approx", "ca", "resp", "ref", "refs", "viz", "incl", "vol", "pp"})
#: a caption's label: '**Table 3.', '*Figure 12.', 'Fig. 2' at the start of the text
_LABEL = re.compile(r"^\s*\**\s*(?:Table|Figure|Fig\.)\s+\d+\.")
#: a candidate end: '.', '!' or '?' (repeated), closing quotes, brackets or Markdown
#: emphasis, then white space or the end of the text
_END = re.compile(r"[.!?]+[\"'”’)\]*_`]*(?=\s|$)")
#: the word before a full stop (letters, digits and inner stops: 'e.g', 'al', 'Fig')
_WORD = re.compile(r"([A-Za-z][A-Za-z.]*)$")


def sentences(text: str) -> int:
    """The number of sentences in `text` (0 for text without a letter or a digit)."""
    text = _LABEL.sub("Label", text.strip())
    count, start = 0, 0
    for m in _END.finditer(text):
        if m.group().startswith(".") and not _ends_sentence(text, m.start()):
            continue
        if _has_words(text[start : m.start()]):
            count += 1
        start = m.end()
    return count + _has_words(text[start:])


def _ends_sentence(text: str, dot: int) -> bool:
    """Whether the full stop at `dot` ends a sentence (not an abbreviation or an initial)."""
    word = _WORD.search(text[:dot])
    if word is None:
        return True
    w = word.group(1)
    if w.lower() in ABBREVIATIONS:
        return False
    if "." in w and len(w.replace(".", "")) <= 3:  # 'e.g', 'i.e', 'U.S'
        return False
    return not _initial(text[: word.start()], w, text[dot + 1 :])


def _initial(before: str, word: str, after: str) -> bool:
    """'S.' of 'S. Ilbeigi, A. Bagherzadeh': one capital after the start, a comma, '&',
    'and' or another initial, before a name."""
    if len(word) != 1 or not word.isupper() or not re.match(r"\s+[A-Z][a-z]", after):
        return False
    return re.search(r"(^|,|&|\band|\b[A-Z]\.)\s*$", before) is not None


def _has_words(text: str) -> bool:
    return bool(re.search(r"[A-Za-z0-9]", text))


def and_join(items: list[str]) -> str:
    """'a', 'a and b', 'a, b and c'."""
    items = [str(i) for i in items]
    return " and ".join(items) if len(items) < 3 else f"{', '.join(items[:-1])} and {items[-1]}"


def lead(*parts: str) -> str:
    """A section's opening paragraph from its sentences (empty ones dropped)."""
    text = " ".join(p.strip() for p in parts if p and p.strip())
    return text + "\n" if text else ""
