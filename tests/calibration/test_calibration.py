"""`vivsim calibrate` and the calibrated wake oscillator (issue 16).

- the fit's kernel integrates the same equations as the simulation loop;
- a calibration file fills the coefficients a scenario leaves unset, and bad files are
  one-line errors;
- the fit reproduces a response it is given (synthetic targets from known coefficients),
  and the amplitude-matched coupling table (stage 2) meets its targets and interpolates;
- the packaged calibration against the Navier-Stokes data it records: y_max/D within 10 %
  at its fitted Ur (the sweep, refined at the lock-in edges) and at the hold-out Ur (but
  one inside the 1/128-Ur bracket of a located jump, if any), band edges within 0.5 Ur;
- `--refine`: midpoints where neighbours differ by more than the tolerance, round by
  round, and the intervals it leaves unresolved; then those changing by more than 30 %
  bisected while a half still does: a jump down to the edge spacing, a smooth rise
  after one or two midpoints;
- the command runs end to end on a coarse grid and never overwrites its output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from vivsim.calibration import fit as calibration_fit
from vivsim.calibration.fit import (
    AMPLITUDE_TOLERANCE,
    BAND_TOLERANCE,
    EDGE_SPACING,
    Targets,
    band_check,
    coupling_table,
    evaluate,
    fit,
    jump_candidates,
    leave_one_out,
    lock_in_band,
    model_response,
    refinement_points,
    steep_halves,
    unresolved_intervals,
)
from vivsim.calibration.runs import jumps
from vivsim.cli import app
from vivsim.common.errors import ScenarioError
from vivsim.fluid.wake_oscillator.calibration_files import read_calibration
from vivsim.fluid.wake_oscillator.parameters import WakeOscillatorParameters
from vivsim.scenario import load_text, with_overrides
from vivsim.simulation.loop import Simulation

pytestmark = [pytest.mark.validation, pytest.mark.slow]

COEFFICIENTS = dict(epsilon=0.19, A=11.0, cl0=0.32, strouhal=0.2, stall=0.49, A_exponent=0.57,
                    epsilon_exponent=2.1, cd0=1.315)  # fmt: skip

WAKE = """\
name: wake-cal
flow: {reynolds: 150}
fluid: {model: wake-oscillator}
structure: {dof: [x, y], mass_ratio: 2.56, reduced_velocity: 5.0}
time: {end: 250.0, sample_every: 0.05}
output: {fields_every: 0, checkpoint_every: 0}
"""


@pytest.mark.parametrize("ur", [4.0, 6.5])
def test_kernel_is_the_simulations_model(ur):
    """y_max and f_y/f_n of the fit's RK4 kernel and of the full loop (staggered
    coupling) agree to 0.5 %: both are second order in dt at 250 steps a period."""
    loaded = with_overrides(load_text(WAKE), **{"fluid.wake": COEFFICIENTS,
                                                "structure.reduced_velocity": ur})  # fmt: skip
    sim = Simulation(loaded)
    sim.run()
    s = sim.summary()
    y, _, f = model_response(COEFFICIENTS, 2.56, 0.0, ("x", "y"), [ur])
    assert y[0] == pytest.approx(s["y_max"], rel=5e-3)
    assert f[0] == pytest.approx(s["f_y/f_n"], rel=5e-3)


def test_calibration_fills_unset_coefficients(tmp_path):
    path = tmp_path / "cal.yaml"
    path.write_text(yaml.safe_dump({"coefficients": {"A": 7.0, "epsilon": 0.2}}))
    text = WAKE.replace("{model: wake-oscillator}",
                        f"{{model: wake-oscillator, wake: {{calibration: '{path}', A: 9.0}}}}")
    wake = load_text(text).scenario.fluid.wake
    assert (wake.A, wake.epsilon, wake.cl0) == (9.0, 0.2, 0.3)  # scenario > file > default


@pytest.mark.parametrize(
    "content, message",
    [(None, "cannot be read"), ("a: [", "is not YAML"), ("coefficients: 3", "no 'coefficients'"),
     ("coefficients: {mass: 2}", "unknown coefficient 'mass'"),
     ("coefficients: {A: abc}", "'A' is not a number"),
     ("coefficients: {coupling_by_ur: 3}", "'coupling_by_ur' is not a table"),
     ("coefficients: {coupling_by_ur: {ur: [4, 5], A: [1, x]}}", "is not a table"),
     ("coefficients: {coupling_by_ur: {ur: [5, 4], A: [1, 2]}}", "ur must increase"),
     ("coefficients: {coupling_by_ur: {ur: [4, 5, 6], A: [1, 2]}}", "one A per Ur")],
)  # fmt: skip
def test_bad_calibration_is_one_line(tmp_path, content, message):
    path = tmp_path / "cal.yaml"
    if content is not None:
        path.write_text(content)
    text = WAKE.replace("{model: wake-oscillator}",
                        f"{{model: wake-oscillator, wake: {{calibration: '{path}'}}}}")
    with pytest.raises(ScenarioError, match=message) as err:
        load_text(text)
    assert "fluid.wake" in str(err.value) and "\n" not in str(err.value)


def test_lock_in_band_interpolates_half_peak():
    assert lock_in_band([3, 4, 5, 6], [0.0, 1.0, 1.0, 0.0]) == pytest.approx((3.5, 5.5))


def test_fit_reproduces_a_known_response():
    """Targets made by the model itself at 7 Ur: the fitted model reproduces them within
    2 % (the coefficients need not be unique; the response must be)."""
    urs = [3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    y, x, f = model_response(COEFFICIENTS, 2.56, 0.0, ("x", "y"), urs)
    # the fixed cylinder's St and C_L amplitude are the model's (C_L0, St are taken from it)
    targets = Targets(150.0, 2.56, 0.0, ("x", "y"), 1.315, 0.2, 0.32, tuple(urs), tuple(y),
                      tuple(f), tuple(x))  # fmt: skip
    fitted = fit(targets, starts=1, coupling="power")
    assert "coupling_by_ur" not in fitted
    assert (fitted["cl0"], fitted["strouhal"], fitted["cd0"]) == (0.32, 0.2, 1.315)
    assert evaluate(fitted, targets)["max_abs_error"] < 0.02


def test_coupling_table_matches_its_targets_and_interpolates():
    """Stage 2 from wrong starting coefficients (A a third too low, no exponent): the
    solved A at each Ur brings y_max to targets made by the model with known coefficients
    (within 0.5 %), and between two points the table's A is their geometric mean."""
    urs = [4.0, 5.0, 6.0, 7.0]
    y, x, f = model_response(COEFFICIENTS, 2.56, 0.0, ("x", "y"), urs)
    # the fixed cylinder's St and C_L amplitude are the model's (C_L0, St are taken from it)
    targets = Targets(150.0, 2.56, 0.0, ("x", "y"), 1.315, 0.2, 0.32, tuple(urs), tuple(y),
                      tuple(f), tuple(x))  # fmt: skip
    start = {**COEFFICIENTS, "A": COEFFICIENTS["A"] * 0.67, "A_exponent": 0.0}
    table = coupling_table(start, targets)
    matched = {**start, "coupling_by_ur": table}
    assert evaluate(matched, targets)["max_abs_error"] < 5e-3
    p = WakeOscillatorParameters(**matched)
    a4, a5 = table["A"][:2]
    assert p.at_reduced_velocity(4.5)[0] == pytest.approx(math.sqrt(a4 * a5), rel=1e-12)
    assert p.at_reduced_velocity(2.0)[0] == pytest.approx(a4)  # held beyond the ends
    assert p.at_reduced_velocity(4.5)[1] == pytest.approx(WakeOscillatorParameters(
        **start).at_reduced_velocity(4.5)[1])  # epsilon keeps its power law
    cv = leave_one_out(matched, targets)
    assert cv["ur"] == [5.0, 6.0] and len(cv["error"]) == 2


def test_scenario_coupling_keeps_the_calibration_table_out(tmp_path):
    path = tmp_path / "cal.yaml"
    path.write_text(yaml.safe_dump({"coefficients": {
        "A": 7.0, "coupling_by_ur": {"ur": [4.0, 6.0], "A": [5.0, 9.0]}}}))
    wake = load_text(WAKE.replace("{model: wake-oscillator}", f"{{model: wake-oscillator, "
                                  f"wake: {{calibration: '{path}'}}}}")).scenario.fluid.wake
    assert wake.coupling_by_ur.A == [5.0, 9.0]
    own = load_text(WAKE.replace("{model: wake-oscillator}", f"{{model: wake-oscillator, "
                                 f"wake: {{calibration: '{path}', A: 8.0}}}}")).scenario.fluid.wake
    assert own.coupling_by_ur is None and own.A == 8.0


def test_refinement_bisects_only_steep_neighbours():
    """Midpoints where neighbouring amplitudes differ by more than the tolerance (relative
    to the smaller, either direction), none where the halves would be below min_spacing."""
    urs = [3.0, 4.0, 5.0, 6.0, 7.0, 8.0]
    y = [0.10, 0.60, 0.62, 0.64, 0.30, 0.29]  # steep 3-4 and 6-7, flat (< 5 %) elsewhere
    assert refinement_points(urs, y, 0.10, min_spacing=0.25) == [3.5, 6.5]
    assert refinement_points(urs[::-1], y[::-1], 0.10, min_spacing=0.25) == [3.5, 6.5]
    assert refinement_points(urs, y, 0.01, min_spacing=0.25) == [3.5, 4.5, 5.5, 6.5, 7.5]
    assert refinement_points(urs, y, 0.10, min_spacing=0.6) == []
    gaps = unresolved_intervals(urs, y, 0.10, min_spacing=0.6)  # where refinement stopped
    assert [(a, b) for a, b, _ in gaps] == [(3.0, 4.0), (6.0, 7.0)]
    assert gaps[0][2] == pytest.approx(5.0) and unresolved_intervals(urs, y, 0.1, 0.25) == []


def fake_solver(monkeypatch, response) -> list:
    """calibration_runs.run_all replaced by y_max = response(Ur); returns the list of the
    Ur it is asked to run."""
    from vivsim.batch.sweep import PointResult
    from vivsim.calibration import runs as calibration_runs

    ran = []

    def fake_run_all(loaded, runs_dir, jobs, reuse, progress=None):
        urs = [item.scenario.structure.reduced_velocity for item in loaded]
        ran.extend(urs)
        return [PointResult(f"p{u}", "", True, {"y_max": response(u)}) for u in urs]

    monkeypatch.setattr(calibration_runs, "run_all", fake_run_all)
    return ran


def test_refine_sweep_bisects_round_by_round(monkeypatch, tmp_path):
    """`vivsim calibrate --refine`: rounds of midpoints until every neighbouring pair is
    within the tolerance or min_spacing apart; a hold-out it needs is fitted, not rerun."""
    from vivsim.batch.sweep import PointResult
    from vivsim.calibration import runs as calibration_runs
    from vivsim.scenario import load
    from vivsim.scenario.packaged import path_of

    def response(ur):  # a lock-in edge: y_max rises sixfold around Ur 4.3
        return 0.1 + 0.5 / (1 + math.exp(-8 * (ur - 4.3)))

    ran = fake_solver(monkeypatch, response)
    fitted = {u: PointResult(f"p{u}", "", True, {"y_max": response(u)}) for u in (3.0, 5.0, 7.0)}
    held = {4.0: PointResult("p4", "", True, {"y_max": response(4.0)}),
            6.5: PointResult("p6.5", "", True, {"y_max": response(6.5)})}  # fmt: skip
    added = calibration_runs.refine_sweep(fitted, held, load(path_of("validation-sweep-base")),
                                          tmp_path, 0.1, 0.25)  # fmt: skip
    assert 4.0 in fitted and 4.0 not in ran and list(held) == [6.5]
    assert sorted(added) == sorted(set(fitted) - {3.0, 5.0, 7.0})
    u = sorted(fitted)
    y = [response(v) for v in u]
    for a, b, ya, yb in zip(u, u[1:], y, y[1:]):
        assert abs(math.log(yb / ya)) <= math.log1p(0.1) or b - a < 0.5 - 1e-9, (a, b)
    assert min(np.diff(u)) >= 0.25 - 1e-9 and 4.25 in fitted and 6.0 not in fitted


def test_steep_halves_and_jump_candidates():
    """The halves still changing by more than JUMP_CHANGE (either direction) are bisected
    on: a jump keeps its change in one half, a log-linear rise halves it."""
    assert steep_halves((1.0, 1.5, 2.0), (0.40, 0.39, 0.20)) == [(1.5, 2.0)]
    assert steep_halves((1.0, 1.5, 2.0), (0.10, 0.40, 0.41)) == [(1.0, 1.5)]
    assert steep_halves((1.0, 1.5, 2.0), (0.10, 0.15, 0.225)) == [(1.0, 1.5), (1.5, 2.0)]
    assert steep_halves((1.0, 1.5, 2.0), (0.10, 0.12, 0.144)) == []  # 20 % a half: done
    assert jump_candidates([1.0, 1.1, 1.2, 1.3], [0.1, 0.12, 0.3, 0.31], 0.1) == [(1.1, 1.2)]
    assert jump_candidates([1.0, 1.1, 1.2, 1.3], [0.1, 0.12, 0.3, 0.31], 0.05) == []


def test_locate_jumps_bisects_a_jump_to_the_edge_spacing(monkeypatch, tmp_path):
    """A response with a jump at Ur 7.83 and a smooth steep rise at Ur 3-3.5: the jump is
    bracketed within the edge spacing, around the true edge, after log2(width/spacing)
    rounds; the rise gets one midpoint and no more; a hold-out it needs is fitted."""
    from vivsim.batch.sweep import PointResult
    from vivsim.calibration import runs as calibration_runs
    from vivsim.scenario import load
    from vivsim.scenario.packaged import path_of

    def response(ur):  # log-linear rise to Ur 3.6, flat, then a drop by 70 % at Ur 7.83
        return 0.05 * math.exp(4.0 * (min(ur, 3.6) - 3.0)) * (1.0 if ur < 7.83 else 0.3)

    ran = fake_solver(monkeypatch, response)
    grid = [3.0, 3.125, 3.25, 3.375, 3.5, 4.0, 5.0, 7.5, 7.75, 7.875, 8.0]  # refined
    fitted = {u: PointResult(f"p{u}", "", True, {"y_max": response(u)}) for u in grid}
    held = {7.8125: PointResult("h", "", True, {"y_max": response(7.8125)})}
    added, jumps = calibration_runs.locate_jumps(
        fitted, held, load(path_of("validation-sweep-base")), tmp_path, 0.125, 1 / 64)
    assert held == {} and 7.8125 in fitted and 7.8125 not in ran
    rise = [3.0625, 3.1875, 3.3125, 3.4375]  # 65 % a step: bisected once, then left
    assert sorted(ran) == [*rise, 7.828125, 7.84375]  # 3 rounds at the jump
    assert sorted(added) == [*rise, 7.8125, 7.828125, 7.84375]
    assert len(jumps) == 1 and jumps[0][:2] == (7.828125, 7.84375)  # 1/64 wide, around 7.83
    assert jumps[0][2] == pytest.approx(1 / 0.3 - 1)


def test_packaged_calibration_meets_the_acceptance():
    """Issue 16 against the Navier-Stokes data the file records (m* = 2.56, Re 150, 2-DOF),
    recomputed here from the coefficients, not read back:
    - the fitted points, the report's sweep (Ur 3-9 step 0.5) and the points `--refine 0.1`
      added: within 10 %; the coupling table is solved there, so this checks that the
      table and the model agree;
    - the lock-in band (from all points) within 0.5 Ur of the solver's;
    - every hold-out point (run, never fitted) within 10 %, but one inside a jump's
      bracket (calibration_runs.locate_jumps: at most EDGE_SPACING wide), the only place
      where the model's jump and the solver's can lie on either side of a point. At least
      15 hold-outs are asserted, 3 of them within 0.1 Ur of the upper lock-in edge."""
    doc = read_calibration("paper-re150")
    targets = Targets.from_document(doc)
    coefficients = doc["coefficients"]
    assert set(3.0 + 0.5 * k for k in range(13)) <= set(targets.ur)
    assert doc["provenance"]["refinement"]["tolerance"] == AMPLITUDE_TOLERANCE
    assert evaluate(coefficients, targets)["max_abs_error"] <= AMPLITUDE_TOLERANCE
    hold = doc["holdout"]
    urs = np.array([*targets.ur, *hold["ur"]])
    y_ns = np.array([*targets.y_max, *hold["navier_stokes_y_max"]])
    order = np.argsort(urs)
    band = band_check(coefficients, targets, urs[order], y_ns[order])
    for model_edge, ns_edge in zip(band["model"], band["navier_stokes"]):
        assert abs(model_edge - ns_edge) <= BAND_TOLERANCE
    located = jumps(doc)
    assert located and all(b - a <= EDGE_SPACING + 1e-12 for a, b, _ in located)
    trusted = [(u, y) for u, y in zip(hold["ur"], hold["navier_stokes_y_max"])
               if not any(a < u < b for a, b, _ in located)]  # fmt: skip
    assert len(hold["ur"]) - len(trusted) <= 1
    check = evaluate(coefficients, targets, [u for u, _ in trusted], [y for _, y in trusted])
    assert len(trusted) >= 15 and check["max_abs_error"] <= AMPLITUDE_TOLERANCE, check["error"]
    edge = band["navier_stokes"][1]
    assert sum(abs(u - edge) < 0.1 for u, _ in trusted) >= 3


def test_packaged_calibration_keeps_the_fixed_cylinders_wake():
    """C_L0 and St are the fixed-cylinder run's (calibration stage 0): the calibrated model
    behind a cylinder held still, the state a controller drives to, gives the solver's lift
    amplitude within 2 % and Strouhal number within 1 % (the van der Pol limit cycle's
    amplitude and frequency depart from 2 and omega_f at O(epsilon^2))."""
    doc = read_calibration("paper-re150")
    assert doc["coefficients"]["cl0"] == doc["targets"]["cl_amplitude"]
    assert doc["coefficients"]["strouhal"] == doc["targets"]["strouhal"]
    fixed = WAKE.replace("{model: wake-oscillator}",
                         "{model: wake-oscillator, wake: {calibration: paper-re150}}")
    fixed = fixed.replace("{dof: [x, y], mass_ratio: 2.56, reduced_velocity: 5.0}", "{dof: []}")
    sim = Simulation(load_text(fixed))
    sim.run()
    s = sim.summary()
    assert s["cl_amplitude"] == pytest.approx(doc["targets"]["cl_amplitude"], rel=0.02)
    assert s["strouhal"] == pytest.approx(doc["targets"]["strouhal"], rel=0.01)


def test_calibrate_command_end_to_end(tmp_path, runner, monkeypatch):
    """Coarse grid, 12 s runs, 50 s model trials: the plumbing (runs, fit, file, figure,
    reuse, no overwrite, --refine); the numbers of so short a run are not a calibration."""
    monkeypatch.setattr(calibration_fit, "RESPONSE_TIME", 50.0)
    out = tmp_path / "cal.yaml"
    args = ["calibrate", "--ur", "4:6:1", "--end", "12", "--runs", str(tmp_path / "runs"),
            "--out", str(out), "--set", "fluid.grid.n_theta=32", "--set", "fluid.grid.n_r=16",
            "--set", "fluid.grid.r_outer=8", "--set", "output.fields_every=0", "--starts", "1",
            "--jobs", "1", "-q"]  # fmt: skip; in this process: a pool's start-up is most of it
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    doc = yaml.safe_load(out.read_text())
    assert doc["targets"]["ur"] == [4.0, 5.0, 6.0] and len(doc["fit"]["y_max"]) == 3
    assert doc["validity"]["reduced_velocity"] == [4.0, 6.0]  # where vivsim warns outside
    assert doc["validity"]["dof"] == ["x", "y"] and doc["validity"]["reynolds"] == [148.5, 151.5]
    assert out.with_suffix(".png").stat().st_size > 10_000
    loaded = load_text(WAKE.replace("{model: wake-oscillator}",
                                    f"{{model: wake-oscillator, wake: {{calibration: '{out}'}}}}"))
    assert loaded.scenario.fluid.wake.A == pytest.approx(doc["coefficients"]["A"])
    again = runner.invoke(app, args)
    assert again.exit_code == 2 and "exists" in again.output
    bad = runner.invoke(app, [*args, "--force", "--coupling", "spline"])
    assert bad.exit_code == 2 and "--coupling: 'spline' is not allowed" in bad.output
    refined = runner.invoke(app, [*args, "--force", "--refine", "0", "--min-spacing", "0.5",
                                  "--edge-spacing", "0.5"])  # fmt: skip
    assert refined.exit_code == 0, refined.output  # tolerance 0: every interval, once
    doc = yaml.safe_load(out.read_text())
    assert doc["targets"]["ur"] == [4.0, 4.5, 5.0, 5.5, 6.0]
    refinement = doc["provenance"]["refinement"]
    assert refinement["added_ur"] == [4.5, 5.5]  # the 0.5-wide intervals: no jump bisection
    assert refinement["edge_spacing"] == 0.5 and refinement["jumps"] == []
