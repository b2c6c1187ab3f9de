"""Wake-oscillator model: fixed-cylinder limit cycle, lock-in band, frequency lock-in."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vivsim.scenario import load_text, with_overrides
from vivsim.simulation.loop import Simulation

pytestmark = pytest.mark.validation

BASE = """\
name: lockin
flow: {reynolds: 150}
fluid: {model: wake-oscillator}
structure: {dof: [y], mass_ratio: 2.0, reduced_velocity: 5.0}
time: {end: 250.0, sample_every: 0.1}
output: {fields_every: 0, checkpoint_every: 0}
"""


def run(**overrides):
    sim = Simulation(with_overrides(load_text(BASE), **overrides))
    sim.run()
    return sim.summary()


def test_fixed_cylinder_limit_cycle():
    """Uncoupled van der Pol: q -> 2 cos(Omega_f t), so Cl amplitude = C_L0 and St as set
    (Facchinetti et al. 2004, section 2)."""
    s = run(**{"structure.dof": [], "time.end": 100.0})
    assert s["cl_amplitude"] == pytest.approx(0.3, rel=0.02)
    assert s["strouhal"] == pytest.approx(0.2, rel=0.01)
    assert s["cd_mean"] == pytest.approx(1.32, rel=1e-6)


def test_lock_in_band_at_mass_ratio_two():
    """Peak y_max/D over Ur = 3..12 lies at Ur 4-7 and is several times the Ur = 12 value;
    inside the band the body oscillates near its natural frequency (frequency lock-in)."""
    urs = [3.0, 4.0, 5.0, 6.0, 7.0, 9.0, 12.0]
    results = {ur: run(**{"structure.reduced_velocity": ur}) for ur in urs}
    amplitudes = {ur: r["y_max"] for ur, r in results.items()}
    peak = max(amplitudes, key=amplitudes.get)
    assert 4.0 <= peak <= 7.0, amplitudes
    assert amplitudes[peak] > 3.0 * amplitudes[12.0], amplitudes
    # Frequency lock-in: f_y within 20 % of f_n in the band, while outside it the wake's
    # own Strouhal frequency dominates (f_y / f_n = St Ur).
    for ur in (5.0, 6.0):
        assert results[ur]["f_y/f_n"] == pytest.approx(1.0, abs=0.2)
    assert results[12.0]["f_y/f_n"] == pytest.approx(0.2 * 12.0, rel=0.15)


def test_added_mass_frequency_in_still_fluid():
    """With no wake forcing (C_L0 -> 0) a displaced cylinder oscillates at
    f_n sqrt(m / (m + C_M m_d)) = f_n sqrt(2/3) at m* = 2, C_M = 1."""
    s = run(
        **{
            "fluid.wake.cl0": 1e-9,
            "structure.initial.y": 0.1,
            "time.end": 100.0,
            "fluid.wake.stall": 0.0,
        }
    )
    assert s["f_y/f_n"] == pytest.approx(math.sqrt(2 / 3), rel=0.01)


def _y_history(dt: float, mass_ratio: float, end: float = 30.0):
    text = BASE.replace("{model: wake-oscillator}", f"{{model: wake-oscillator, dt: {dt}}}")
    text = text.replace("dof: [y], mass_ratio: 2.0", f"dof: [x, y], mass_ratio: {mass_ratio}")
    text = text.replace("sample_every: 0.1", "sample_every: 0.08")
    sim = Simulation(
        with_overrides(load_text(text), **{"time.end": end, "structure.initial.y": 0.1})
    )
    sim.run()
    return sim.timeseries()["y"]


def test_coupled_time_step_convergence_is_second_order():
    """Staggered wake/structure coupling with extrapolated body motion and a linear force
    over the step: observed order >= 1.8 in dt for y(t) over 30 s (six periods), m* = 1."""
    y1, y2, y3 = (_y_history(dt, 1.0) for dt in (0.04, 0.02, 0.01))
    order = math.log2(np.max(np.abs(y1 - y2)) / np.max(np.abs(y2 - y3)))
    assert order >= 1.8, order


def test_stable_at_low_mass_ratio():
    """Implicit added mass: m* = 0.25 (C_M / m* = 4, where an explicit exchange diverges)
    runs and saturates at a bounded amplitude."""
    y = _y_history(0.02, 0.25, end=150.0)
    assert np.all(np.isfinite(y)) and 0.05 < np.max(np.abs(y)) < 2.0
