"""Long horizons and saturation on the wake-oscillator model (scenarios/wake/).

- The paper's uncertain cases run to 3000 s: no burst (max |y| over 300-3000 s at most 3x
  its value over 150-300 s, max |u| at most 2x) and W_hat bounded (its norm over the last
  half at most 1.5x its largest value before). The paper's literal laws, without
  e-modification, burst on this case near t = 1600 s (vivsim 0.1: |u| 1.17 -> 8.1 N/m).
- Nominal plant with |u| <= 2x the free run's peak lift: composite learning keeps >= 99 %.
The variants and why: docs/models/controllers.md.
"""

import numpy as np
import pytest

from vivsim.post.metrics import controlled_metrics, free_vibration_metrics
from vivsim.scenario import load, with_overrides
from vivsim.simulation.loop import Simulation

pytestmark = pytest.mark.slow


def _wake(name: str, **changes) -> Simulation:
    loaded = load(f"scenarios/wake/wake-{name}.yaml")
    sim = Simulation(with_overrides(loaded, **{"output.checkpoint_every": 0.0}, **changes))
    sim.run()
    return sim


def _peak(t, x, start, end):
    w = (t >= start) & (t <= end)
    return float(np.max(np.abs(x[w])))


@pytest.mark.parametrize("kind", ["nn-simple", "nn-composite"])
def test_no_burst_and_bounded_weights_over_3000_s(kind):
    # fluid.dt 0.04 s (~120 steps a shedding period, RK4 far inside its stability limit)
    # instead of auto (250 a period): the horizon, not the time step, is what is tested
    sim = _wake(f"{kind}-uncertain", **{"time.end": 3000.0, "time.sample_every": 0.1,
                                        "fluid.dt": 0.04})  # fmt: skip
    ts = sim.timeseries()
    t, end = ts["t"], ts["t"][-1]
    assert end == pytest.approx(3000.0)
    for key, factor in (("y", 3.0), ("u", 2.0)):
        early, late = _peak(t, ts[key], 150.0, 300.0), _peak(t, ts[key], 300.0, end)
        assert late <= factor * early, (key, early, late)
    w_norm = np.linalg.norm(np.array(sim.sampler.states["w_hat"]), axis=1)
    on = t >= sim.controller.start
    half = t >= 0.5 * (sim.controller.start + end)
    assert np.max(w_norm[half]) <= 1.5 * np.max(w_norm[on & ~half])
    assert np.all(np.isfinite(w_norm)) and np.max(w_norm) > 0.0  # it learned something


def test_composite_keeps_99_percent_with_u_limited_to_twice_the_peak_lift():
    free = _wake("free")
    ts = free.timeseries()
    ref = free_vibration_metrics(ts, free.derived.natural_frequency, ts["t"][-1])
    lift_peak = _peak(ts["t"], ts["fy"], ref["saturation_time"], ts["t"][-1])
    sim = _wake("nn-composite", **{"controller.max_force": 2.0 * lift_peak})
    assert np.max(np.abs(sim.timeseries()["u"])) == pytest.approx(2.0 * lift_peak)  # it acts
    m = controlled_metrics(sim.timeseries(), sim.controller.start, ref["y_max"])
    assert m["suppression_percent"] >= 99.0, m
