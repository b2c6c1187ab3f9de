"""Section 15's sentences (vivsim.report.sections_map) are decided by the rows they cite:
the counts at 98 %, composite against SMC, and the spot checks' side of the contour."""

from __future__ import annotations

import math

from vivsim.report.sections_map import attach_map, summary_sentences


def _row(name, a, b, smc, simple, composite, model="wake-oscillator"):
    row = {"map": name, "a": a, "b": b, "model": model, "omega": a, "omega_n": 1.25,
           "actuator_fraction": b, "mass_ratio": a, "ur": b}  # fmt: skip
    for kind, s in (("smc", smc), ("nn-simple", simple), ("nn-composite", composite)):
        row.update({f"{kind}_suppression": s, f"{kind}_y_max": 1.0 - s / 100,
                    f"{kind}_rms": (1.0 - s / 100) / 2})  # fmt: skip
    return row


ROWS = [_row("disturbance", 0.5, -0.3, 96.0, 98.5, 99.5),
        _row("disturbance", 8.0, -0.7, 90.0, 92.0, 95.0),
        _row("plant", 1.0, 8.0, 97.0, 98.0, 98.9),
        _row("plant", 10.0, 3.0, 99.0, 99.0, 98.0)]  # fmt: skip


def test_counts_worst_point_and_beats_follow_the_rows():
    lines = summary_sentences(ROWS, [])
    assert len(lines) == 3
    assert ("2 points, suppression reaches 98 % with SMC on 0, simple learning on 1, "
            "composite learning on 1" in lines[0])  # fmt: skip
    assert "worst point is 95.00 % (omega 8 rad/s = 6.40 omega_n, actuator -0.7)" in lines[0]
    assert "SMC on 1, simple learning on 2, composite learning on 2" in lines[1]
    assert "worst point is 98.00 % (m* 10, Ur 3)" in lines[1]
    assert "beats SMC in both controlled y_max and RMS on 3 of 4 map points" in lines[2]


def test_spot_checks_are_judged_against_the_map_at_their_point():
    spots = attach_map(ROWS, [_row("disturbance", 0.5, -0.3, 97.0, 97.9, 99.0, "navier-stokes"),
                              _row("plant", 2.0, 5.0, 99.0, 99.0, 99.0, "navier-stokes")])
    assert spots[0]["map_nn-simple"] == 98.5 and spots[1]["map_smc"] is None  # not on the map
    last = summary_sentences(ROWS, spots)[-1]
    # SMC 97 / 96 both below, simple 97.9 / 98.5 on opposite sides, composite both above
    assert "same side of 98 % as the map in 2 of 3 (point, controller) pairs" in last
    assert "largest difference in suppression is 1.00 points" in last
    assert not math.isnan(spots[0]["map_smc"])
