"""The report's sentence counter (vivsim.report.prose): a full stop in a number, after an
abbreviation or an initial, or in a caption's label ends no sentence. The report itself is
checked against it in tests/report/test_report.py (openings and captions <= 3)."""

from __future__ import annotations

import pytest

from vivsim.report.prose import MAX_SENTENCES, lead, sentences


@pytest.mark.parametrize("text, count", [
    ("", 0),
    ("   ", 0),
    ("**[QUICK MODE, wake-oscillator model]**", 1),
    ("One sentence without a stop", 1),
    ("St is 0.1835 and C_D 1.315.", 1),
    ("y_max/D = 0.6241. The branch spans 4 <= Ur <= 7.5.", 2),
    ("It ends at Ur 5. Then another.", 2),
    ("Qu et al. (2013) give 1.3-1.33; Borazjani et al. 2008 agree.", 1),
    ("Qu et al.'s range holds. vivsim's too.", 2),
    ("See Fig. 2 vs. Fig. 3, e.g. the peak, i.e. Ur = 4.5, cf. the paper.", 1),
    ("S. Ilbeigi, A. Bagherzadeh, A. Sharifi, Applied control, Physics of Fluids 37.", 1),
    ("The coupling is A. The next sentence.", 2),
    ("It is in vivsim.post.metrics. And the yaml is vivsim/data/reference.yaml.", 2),
    ("Times are in D/U. Lengths in D.", 2),
    ("Is it? Yes! It is.", 3),
    ("(in brackets.) After.", 2),
    ("**Table 3. Amplitude response y_max/D against Ur (Re 150, m* = 2.56).** One. Two.", 3),
    ("*Figure 12. Calibrated wake oscillator.* y_max/D against Ur.", 2),
    ("**Table 1. Title.** **[QUICK MODE, wake-oscillator model]** One sentence.", 2),
])  # fmt: skip
def test_sentences_are_counted_as_a_reader_counts_them(text, count):
    assert sentences(text) == count


def test_lead_joins_the_sentences_it_is_given():
    assert lead("One.", "", "  Two.  ") == "One. Two.\n"
    assert lead("", "") == ""
    assert sentences(lead("A is 0.5.", "B is 2.", "C.")) == MAX_SENTENCES
