"""Prescribed motion (`structure.motion`, vivsim.motion): the exact kinematics and its
ramp, the scenario rules (one line, exit 2), the time loop recording the prescribed
motion, and a forced case against the published spread (Guilmineau & Queutey 2002)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vivsim.body.motion import PrescribedMotion, Sinusoid, smoothstep, williamson_strouhal
from vivsim.cli import app
from vivsim.common.reference import load_reference
from vivsim.scenario import load_text
from vivsim.simulation.loop import Simulation

pytestmark = pytest.mark.validation

FORCED = """\
name: forced
flow: {{reynolds: {re}}}
fluid: {{model: {model}{grid}}}
structure: {{motion: {motion}}}
time: {{end: {end}, sample_every: 0.05}}
output: {{fields_every: 0, checkpoint_every: 0}}
"""


def forced(motion: str, end: float = 20.0, model: str = "wake-oscillator", grid: str = "",
           re: float = 150.0) -> str:
    return FORCED.format(motion=motion, end=end, model=model, grid=grid, re=re)


def test_ramp_is_c2_and_the_derivatives_are_exact():
    m = PrescribedMotion(None, Sinusoid(0.3, 2 * math.pi * 0.2, 0.4), start=2.0, ramp=10.0)
    t = np.linspace(0.0, 25.0, 25001)
    q = np.array([m.state(s)[0] for s in t])
    a = np.array([m.state(s)[2] for s in t])
    h = t[1] - t[0]
    assert np.max(np.abs(np.gradient(q[:, 1], h) - q[:, 3])[1:-1]) < 1e-5
    assert np.max(np.abs(np.gradient(q[:, 3], h) - a)[1:-1]) < 1e-5
    assert np.all(q[t <= 2.0] == 0.0) and np.all(a[t <= 2.0] == 0.0)  # at rest before start
    assert np.max(np.abs(np.diff(a))) < 1e-3  # no jump in the acceleration (C2 ramp)
    late = t >= 12.0  # a pure sinusoid after the ramp
    expected = 0.3 * np.sin(2 * math.pi * 0.2 * (t[late] - 2.0) + 0.4)
    assert np.max(np.abs(q[late, 1] - expected)) < 1e-12
    assert smoothstep(5.0, 10.0)[0] == pytest.approx(0.5)


def test_frequency_ratio_uses_the_given_or_williamsons_strouhal():
    fit = load_reference()["strouhal_fit"]["coefficients"]
    assert williamson_strouhal(100.0) == pytest.approx(fit[0] / 100 + fit[1] + fit[2] * 100)
    sim = Simulation(load_text(forced("{y: {amplitude: 0.2, frequency_ratio: 1.0}}")))
    assert sim.body.y_motion.omega == pytest.approx(2 * math.pi * williamson_strouhal(150.0))
    sim = Simulation(load_text(forced("{y: {amplitude: 0.2, frequency_ratio: 0.8}, "
                                      "strouhal: 0.2, ramp_periods: 2}")))  # fmt: skip
    assert sim.body.y_motion.omega == pytest.approx(2 * math.pi * 0.16)
    assert sim.body.steady_from == pytest.approx(2 / 0.16)


def test_the_run_records_the_prescribed_motion_and_the_forces():
    sim = Simulation(load_text(forced("{y: {amplitude: 0.3, frequency: 0.15}, "
                                      "x: {amplitude: 0.05, frequency: 0.3}, ramp_periods: 1}",
                                      end=30.0)))  # fmt: skip
    sim.run()
    ts = sim.timeseries()
    for k, t in enumerate(ts["t"]):
        q, ax, ay = sim.body.state(t)
        got = (ts["x"][k], ts["y"][k], ts["vx"][k], ts["vy"][k], ts["ax"][k], ts["ay"][k])
        assert got == pytest.approx((*q, ax, ay), rel=1e-12, abs=1e-15)  # t: k dt, rounded
    assert np.std(ts["cl"]) > 0 and np.all(np.isfinite(ts["cd"]))
    s = sim.summary()
    assert s["y_max"] == pytest.approx(0.3, rel=1e-6) and s["x_amplitude"] == pytest.approx(0.05)
    assert s["cl_rms"] > 0 and math.isnan(s["f_y/f_n"])


BAD = [
    ("dof with motion", "{dof: [y], motion: {y: {amplitude: 0.2, frequency: 0.2}}}",
     "structure.motion: prescribes the motion, so dof must be [] or absent"),
    ("spring key with motion", "{mass_ratio: 2, motion: {y: {amplitude: 0.2, frequency: 0.2}}}",
     "remove 'mass_ratio'"),
    ("no axis", "{motion: {start: 1}}", "give 'y' and/or 'x'"),
    ("two frequencies", "{motion: {y: {amplitude: 0.2, frequency: 0.2, frequency_ratio: 1}}}",
     "give one of 'frequency'"),
    ("no frequency", "{motion: {y: {amplitude: 0.2}}}", "give one of 'frequency'"),
    ("start after end", "{motion: {y: {amplitude: 0.2, frequency: 0.2}, start: 50}}",
     "structure.motion.start"),
]  # fmt: skip


@pytest.mark.parametrize("label,structure,needle", BAD, ids=[b[0] for b in BAD])
def test_conflicting_motion_keys_exit_2_with_one_line(runner, write_scenario, tmp_path, label,
                                                      structure, needle):
    text = forced("X").replace("{motion: X}", structure)
    result = runner.invoke(app, ["run", str(write_scenario(text)), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2, result.output
    assert len(result.output.strip().splitlines()) == 1 and needle in result.output, result.output


@pytest.mark.parametrize("part", ["controller: {kind: smc}", "uncertainty: {start: 1.0}"])
def test_no_controller_or_uncertainty_with_motion(runner, write_scenario, tmp_path, part):
    text = forced("{y: {amplitude: 0.2, frequency: 0.2}}") + part + "\n"
    result = runner.invoke(app, ["run", str(write_scenario(text)), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "not allowed with structure.motion" in result.output


def test_forced_oscillation_at_re185_lies_in_the_published_spread():
    """Re 185, A/D = 0.2, f/f_0 = 0.8 (Guilmineau & Queutey 2002; bands and their
    definitions in vivsim/data/reference.yaml 'forced'): mean C_D and C_L rms inside the
    published (approximate, wide) bands, and the wake locked on: the lift's frequency
    within 2 % of the forcing's. Coarse grid 96 x 64, r_outer 20 D, 80 s (measured
    ~13 s wall on a quiet core): its fixed-cylinder C_D at Re 185 is 1.33, the fine-grid
    value's, so no extra coarse-grid allowance is added to the bands."""
    ref = load_reference()["forced"]["guilmineau2002"]
    case = next(c for c in ref["cases"] if c["frequency_ratio"] == 0.8)
    motion = (f"{{y: {{amplitude: {ref['amplitude']}, frequency_ratio: 0.8}}, "
              f"strouhal: {ref['strouhal_fixed']}}}")  # fmt: skip
    sim = Simulation(load_text(forced(motion, end=80.0, model="navier-stokes", re=ref["reynolds"],
                                      grid=", grid: {n_theta: 96, n_r: 64, r_outer: 20}")))
    sim.run()
    s = sim.summary()
    lo, hi = case["cd_mean"]
    assert lo <= s["cd_mean"] <= hi, s
    lo, hi = case["cl_rms"]
    assert lo <= s["cl_rms"] <= hi, s
    assert s["strouhal"] == pytest.approx(0.8 * ref["strouhal_fixed"], rel=0.02)
