"""validation/robustness.py's wide distribution (the plant-range issue): the draws cover
the stated ranges from the fixed seed, the cylinder's mass follows m*, and the summary's
sentence on the predicted-reachable draws is decided by the numbers it cites."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "validation"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import robustness  # noqa: E402


def test_the_wide_draws_cover_their_ranges_from_the_seed():
    rng = np.random.default_rng(robustness.SEED)
    draws = [robustness.draw(rng, "wide") for _ in range(200)]
    again = robustness.draw(np.random.default_rng(robustness.SEED), "wide")
    assert again == draws[0]
    for key, (lo, hi) in robustness.DISTRIBUTIONS["wide"].items():
        values = [d[key] for d in draws]
        assert lo <= min(values) and max(values) <= hi
        assert max(values) - min(values) > 0.9 * (hi - lo), key  # spread over the range
    d = draws[0]
    assert math.isclose(robustness.mass_of(d), d["mass_ratio"] * math.pi / 4)
    assert robustness.mass_of({"ur": 5.0}) == robustness.PAPER_MASS  # the default's


def test_the_reachable_sentence_follows_its_numbers():
    rows = [{"nn-composite_predicted": p, "nn-composite_suppression": m}
            for p, m in ((99.0, 99.5), (98.5, 98.2), (90.0, 95.0))]  # fmt: skip
    assert "on 2 of 3 draws" in robustness.reachable_sentence(rows)
    assert "meeting the target" in robustness.reachable_sentence(rows)
    rows[1]["nn-composite_suppression"] = 97.0
    text = robustness.reachable_sentence(rows)
    assert "on 1 of them" in text and "short of the target" in text and "97" in text
