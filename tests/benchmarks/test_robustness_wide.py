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
    for r, steady in zip(rows, (99.4, 98.1, 96.0)):  # the steady window's, stated first
        r["nn-composite_steady_suppression"] = steady
    text = robustness.reachable_sentence(rows)
    steady, main = text.split("; ")[1:]
    assert steady.startswith("over the last 20 s of 90 s") and "on 2 of them" in steady
    assert "meeting the target" in steady and "short of the target" in main


def test_the_wide_runs_have_a_steady_window(monkeypatch):
    """A wide draw's runs go on past the main window, and the steady suppression is over
    the last STEADY_WINDOW s: the tiny grid's --quick times."""
    for name in ("CONTROLLED_TIME", "SETTLE", "FIXED_START", "GRID", "STEADY_CONTROL",
                 "STEADY_WINDOW"):  # fmt: skip
        monkeypatch.setattr(robustness, name, getattr(robustness, name))  # restored after
    robustness.quick_mode()
    rng = np.random.default_rng(robustness.SEED)
    d = robustness.quick_draw(robustness.draw(rng, "wide"))
    row = robustness.run_draw("navier-stokes", 0, d)
    for kind in robustness.CONTROLLERS:
        assert math.isfinite(row[f"{kind}_steady_suppression"])
        assert row[f"{kind}_steady_suppression"] <= 100.0
