"""The report's convergence arithmetic (vivsim.report.metrics) on hand-computed cases: the
observed order and GCI, the flags that replace them, the fixed cylinder's saturated window,
and the figure's fitted line (none for flagged data)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vivsim.report.figures import fitted_curve
from vivsim.report.metrics import (
    FLAGS,
    ROUND_OFF,
    fixed_cylinder_window,
    grid_spacing,
    observed_order,
    saturated_fixed_metrics,
)

pytestmark = pytest.mark.verification


def assert_flagged(c, kind):
    assert c.kind == kind and c.flagged and kind in FLAGS
    assert math.isnan(c.order) and math.isnan(c.extrapolated)
    assert math.isnan(c.gci_fine_percent)


def test_monotone_second_order_data_gives_p_2_and_the_gci():
    # f = 1 + 0.01 h^2 on h = 1, 2, 4: e21 = 0.03, e32 = 0.12, p = log2(4) = 2, Richardson
    # (4 f1 - f2) / 3 = 1, GCI_fine = 1.25 * (0.03 / 1.01) / (2^2 - 1) = 1.2376 %
    c = observed_order(1.01, 1.04, 1.16, 1.0, 2.0, 4.0)
    assert c.kind == "monotone" and not c.flagged
    assert c.order == pytest.approx(2.0, rel=1e-12)
    assert c.extrapolated == pytest.approx(1.0, rel=1e-12)
    assert c.gci_fine_percent == pytest.approx(100 * 1.25 * 0.03 / 1.01 / 3, rel=1e-12)
    assert c.gci_fine_percent == pytest.approx(1.2376237624, rel=1e-9)


def test_unequal_refinement_ratios_recover_the_order():
    # f = 1 + h^2 on h = 1, 1.5, 2.4 (r21 = 1.5, r32 = 1.6): Celik's fixed point gives p = 2
    c = observed_order(*(1 + h**2 for h in (1.0, 1.5, 2.4)), 1.0, 1.5, 2.4)
    assert c.kind == "monotone"
    assert c.order == pytest.approx(2.0, rel=1e-8)
    assert c.extrapolated == pytest.approx(1.0, rel=1e-8)


def test_values_identical_to_round_off_are_flagged_without_gci():
    assert_flagged(observed_order(1.0, 1.0, 1.0, 1, 2, 4), "round-off")
    # differences of 1.6e-6 and 1.0e-6 of the value (below ROUND_OFF = 5e-6): noise
    assert_flagged(observed_order(1.3154836, 1.3154820, 1.3154830, 1, 1.5, 2.25), "round-off")
    assert ROUND_OFF == 5e-6


def test_a_difference_at_round_off_or_within_the_uncertainty_is_unresolved():
    # the regenerated report's mean C_D on 384x264, 256x176, 168x116: the fine and default
    # values agree to 1.3e-6, which made p = 14.89 and a GCI of 3.8e-7 % out of noise
    h = [grid_spacing(*g) for g in ((384, 264), (256, 176), (168, 116))]
    assert_flagged(observed_order(1.3154836703, 1.3154819971, 1.3146251960, *h), "unresolved")
    # an order-2 sequence whose fine difference (0.03) is within a window uncertainty of 0.05
    assert_flagged(observed_order(1.01, 1.04, 1.16, 1, 2, 4, uncertainty=0.05), "unresolved")
    assert observed_order(1.01, 1.04, 1.16, 1, 2, 4, uncertainty=0.02).kind == "monotone"


def test_oscillatory_and_diverging_data_are_flagged():
    # e21 = +0.02, e32 = -0.01: the sign changes
    assert_flagged(observed_order(1.00, 1.02, 1.01, 1, 2, 4), "oscillatory")
    assert_flagged(observed_order(1.0, 1.1, 1.0, 1, 2, 4), "oscillatory")
    # e21 = 1.0 > e32 = 0.5: the differences grow as the grid is refined
    assert_flagged(observed_order(1.0, 2.0, 2.5, 1, 2, 4), "diverging")


def test_p_of_14_9_and_p_below_half_are_not_asymptotic():
    # e32 / e21 = 1.5^14.9 with r = 1.5: p = 14.9 > 2 x the formal order 2
    e21 = 1e-3
    c = observed_order(1.0, 1.0 + e21, 1.0 + e21 + e21 * 1.5**14.9, 1.0, 1.5, 2.25)
    assert_flagged(c, "not asymptotic")
    assert c.raw_order == pytest.approx(14.9, rel=1e-9)
    # e32 / e21 = 1.1 with r = 2: p = log2(1.1) = 0.1375 < 0.5
    c = observed_order(1.0, 1.1, 1.21, 1, 2, 4)
    assert_flagged(c, "not asymptotic")
    assert c.raw_order == pytest.approx(math.log2(1.1), rel=1e-9)
    # the band's ends are kept: p = 4 (e32 / e21 = 16) still gets an order
    assert observed_order(1.0, 1.01, 1.17, 1, 2, 4).order == pytest.approx(4.0, rel=1e-9)


def test_the_fitted_line_is_drawn_only_where_an_order_is_reported():
    h, f = np.array([1.0, 2.0, 4.0]), np.array([1.01, 1.04, 1.16])
    hs, fs = fitted_curve(h, f, observed_order(*f, *h))
    assert hs[0] == 0.0 and fs[0] == pytest.approx(1.0)  # the Richardson value at h = 0
    assert np.interp([1.0, 2.0, 4.0], hs, fs) == pytest.approx(f, abs=2e-4)  # on the data
    # unequal ratios: the fit of Celik's p still runs through all three points
    h, f = np.array([1.0, 1.5, 2.4]), 1 + 0.3 * np.array([1.0, 1.5, 2.4]) ** 1.7
    hs, fs = fitted_curve(h, f, observed_order(*f, *h), points=2)
    assert fs[-1] == pytest.approx(f[-1], rel=1e-9)
    for flagged in ((1.0, 1.0, 1.0), (1.0, 1.1, 1.0), (1.0, 1.001, 1.4216)):
        assert fitted_curve(h, np.array(flagged), observed_order(*flagged, 1, 1.5, 2.25)) is None


def shedding(growth_time: float, end: float = 200.0):
    """Lift 0.5 (1 - exp(-t / growth_time)) sin(2 pi 0.2 t) (|C_L| peaks at t = 1.25 + 2.5 k),
    a constant drag 1.3, sampled every 0.05 s."""
    t = np.arange(0.0, end + 1e-9, 0.05)
    amp = 0.5 * (1 - np.exp(-t / growth_time)) if growth_time > 0 else np.full_like(t, 0.5)
    return {"t": t, "cl": amp * np.sin(2 * np.pi * 0.2 * t), "cd": np.full_like(t, 1.3)}


def test_fixed_cylinder_window_starts_after_the_lift_has_saturated():
    # growth time 10 s: 99 % of the final amplitude at t = 10 ln 100 = 46.05 s, after the
    # first fifth (40 s); the first |C_L| peak from there is at t = 46.25 s
    ts = shedding(10.0)
    start, end = fixed_cylinder_window(ts["t"], ts["cl"])
    assert start == pytest.approx(46.25, abs=0.051) and end == pytest.approx(200.0)
    # saturated from the start: never before the first fifth (the first peak after 40 s)
    ts = shedding(0.0)
    start, _ = fixed_cylinder_window(ts["t"], ts["cl"])
    assert start == pytest.approx(41.25, abs=0.051)


def test_saturated_fixed_metrics_values_and_window_uncertainty():
    ts = shedding(10.0)
    m = saturated_fixed_metrics(ts)
    assert m["window"][0] == pytest.approx(46.25, abs=0.051)
    assert m["values"]["cd_mean"] == pytest.approx(1.3, rel=1e-12)
    # the mean peak of 0.5 (1 - exp(-t/10)) over [46.25, 200]: 0.5 (1 - 10 e^-4.625 / 153.75)
    expected_amplitude = 0.5 * (1 - 10 * math.exp(-4.625) / 153.75)
    assert m["values"]["cl_amplitude"] == pytest.approx(expected_amplitude, rel=1e-4)
    assert m["values"]["strouhal"] == pytest.approx(0.2, rel=1e-3)
    assert m["uncertainty"]["cd_mean"] == pytest.approx(0.0, abs=1e-12)
    assert m["uncertainty"]["cl_amplitude"] < 1e-4  # stationary after saturation
    # a 0.4 % drift of the drag over the window shows up as its uncertainty
    drifting = dict(ts, cd=1.3 * (1 + 0.004 * ts["t"] / 200.0))
    u = saturated_fixed_metrics(drifting)["uncertainty"]["cd_mean"]
    start = m["window"][0]
    expected = 1.3 * 0.004 * (0.5 * (0.5 * (start + 200) + 200) - 0.5 * (start + 200)) / 200
    assert u == pytest.approx(expected, rel=1e-2)
