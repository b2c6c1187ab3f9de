
"""vivsim.analysis.local_maxima against scipy.signal.find_peaks, and the grid's stretching
ratio against scipy.optimize.brentq: the run path avoids both imports (memory), so the
replacements must return what the library would."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq
from scipy.signal import find_peaks

from vivsim.fluid.navier_stokes.grid import _stretching_ratio
from vivsim.post.metrics import local_maxima

pytestmark = pytest.mark.verification

# few distinct levels, so ties and flat tops (plateaus) are common
signals = st.lists(st.integers(0, 4), min_size=0, max_size=60).map(
    lambda v: np.array(v, dtype=float))


@settings(max_examples=300, deadline=None)
@given(signals)
def test_local_maxima_equal_find_peaks(x):
    assert np.array_equal(local_maxima(x), find_peaks(x)[0])


def test_local_maxima_of_a_sampled_sine():
    t = np.linspace(0.0, 10.0, 5001)
    x = np.abs(np.sin(2 * np.pi * 0.7 * t + 0.3))
    assert np.array_equal(local_maxima(x), find_peaks(x)[0])
    assert len(local_maxima(x)) == 14


@settings(max_examples=50, deadline=None)
@given(st.floats(1e-3, 0.05), st.integers(20, 400), st.floats(10.0, 100.0))
def test_stretching_ratio_equals_brentq(h0, n, length):
    if h0 * n >= length or h0 * (2.0**n - 1.0) < length:
        return  # no root in (1, 2]: the grid refuses such input before
    q = _stretching_ratio(h0, n, length)
    ref = brentq(lambda s: h0 * (s**n - 1.0) / (s - 1.0) - length, 1.0 + 1e-12, 2.0,
                 xtol=1e-15, rtol=1e-15)
    assert abs(q - ref) <= 1e-13 * ref
