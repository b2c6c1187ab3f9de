"""Report section 16 (vivsim.report.sections_actuation) on synthetic runs: where the sweep
says shedding stops, and what it says of the OpenFOAM comparison, follow the numbers."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from vivsim.common.reference import load_reference
from vivsim.report.context import Context
from vivsim.report.mode import Mode
from vivsim.report.runs import Plan
from vivsim.report.sections_actuation import section16, window_stats

T = np.arange(0.0, 200.0, 0.05)


def fake_run(mean_cl, amplitude, decay=0.0, st=0.165):
    envelope = amplitude * np.exp(-decay * T)
    ts = {"t": T, "cl": mean_cl + envelope * np.sin(2 * math.pi * st * T),
          "cd": np.full_like(T, 1.1), "cm": np.full_like(T, -0.1 * mean_cl),
          "actuator_power": np.full_like(T, 0.2)}
    return SimpleNamespace(ok=True, result=SimpleNamespace(timeseries=ts))


def context(tmp_path, rotation: dict, openfoam: dict | None = None):
    plan = Plan(mode=Mode())
    runs = {}
    for alpha, run in rotation.items():
        plan.rotation[alpha] = f"a{alpha}"
        runs[f"a{alpha}"] = run
    path = tmp_path / "of.json"
    if openfoam is not None:
        path.write_text(json.dumps(openfoam))
    return Context(out=tmp_path, plan=plan, runs=runs, mode=Mode(), ref=load_reference(),
                   openfoam_actuation=path)


def test_window_stats_see_steady_decaying_and_sustained_lift():
    assert window_stats(fake_run(-5.0, 0.0))["steady"]
    decaying = window_stats(fake_run(-5.0, 0.3, decay=0.02))
    assert not decaying["steady"] and decaying["decaying"]
    shedding = window_stats(fake_run(-2.5, 0.35))
    assert not shedding["decaying"] and shedding["St"] == pytest.approx(0.165, abs=0.002)


@pytest.mark.parametrize("stops,verdict", [(1.9, "consistent"), (1.5, "not consistent")])
def test_the_sweep_says_where_shedding_stops_by_its_numbers(tmp_path, stops, verdict):
    rates = (0.5, 1.0, 1.5, 1.8, 1.9, 2.0)
    rotation = {a: fake_run(-2.5 * a, 0.0 if a >= stops else 0.3) for a in rates}
    text = section16(context(tmp_path, rotation))
    assert f"none sustained from alpha {stops:g}: {verdict} with the literature" in text


def test_a_sweep_that_never_stops_shedding_locates_nothing(tmp_path):
    text = section16(context(tmp_path, {a: fake_run(-2.5 * a, 0.3) for a in (0.5, 1.0)}))
    assert "does not locate where shedding stops" in text and "consistent" not in text


def test_the_openfoam_comparison_counts_what_agrees_within_3_percent(tmp_path):
    run = fake_run(-2.5, 0.35)
    mine = window_stats(run)
    entry = {"case": "rotatingRe100_a1.0", "mean_Cd": mine["mean_Cd"] * 1.02,
             "mean_Cl": mine["mean_Cl"] * 1.05, "Cl_rms": mine["Cl_rms"],
             "St_fft": mine["St"], "mean_Cm": mine["mean_Cm"]}
    text = section16(context(tmp_path, {1.0: run}, {"rotatingRe100_a1.0": entry}))
    assert "4 of 5 values agree with OpenFOAM within 3 %" in text


def test_both_codes_are_compared_over_openfoams_window_where_vivsims_run_spans_it(tmp_path):
    """A lift still decaying: over OpenFOAM's window 40-110 vivsim's C_L rms is the
    window's, not its last 100 time units' (which would differ by far more than 3 %),
    and both halves of that window are named as unsettled."""
    run = fake_run(-2.5, 0.35, decay=0.01)
    mine, last = window_stats(run, (40.0, 110.0)), window_stats(run)
    assert abs(mine["Cl_rms"] / last["Cl_rms"] - 1.0) > 0.3
    entry = {"case": "rotatingRe100_a1.0", "window": [40.0, 110.0], "Cl_rms": mine["Cl_rms"],
             "halves": {"Cl_rms": [0.3, 0.2]}}
    ctx = context(tmp_path, {1.0: run}, {"rotatingRe100_a1.0": entry})
    text = section16(ctx)
    assert "1 of 1 values agree with OpenFOAM within 3 %" in text
    assert "vivsim's the same." in ctx.take_methods()
    assert "OpenFOAM 0.3 then 0.2, -33 %" in text
    assert "vivsim " in text.split("still changes")[1]  # vivsim's own halves decay too
    entry["window"] = [150.0, 250.0]  # beyond vivsim's run: its own last 100 time units
    ctx = context(tmp_path, {1.0: run}, {"rotatingRe100_a1.0": entry})
    text = section16(ctx)
    assert "0 of 1 values agree" in text and "except rotatingRe100_a1.0" in ctx.take_methods()


def test_halves_change_is_relative_to_the_first_half_and_blind_near_zero():
    from vivsim.report.sections_actuation import halves_change, unsettled

    assert halves_change(0.5, 0.4) == pytest.approx(-20.0)
    assert math.isnan(halves_change(0.01, 0.02))  # both below NEAR_ZERO: no percentage
    assert unsettled({"a": {"OpenFOAM": (0.01, 0.02)}, "b": {"OpenFOAM": (0.4, 0.41)}}) == ""
    text = unsettled({"rotary": {"OpenFOAM": (0.5, 0.4)}})
    assert "rotary (OpenFOAM 0.5 then 0.4, -20 %)" in text


@pytest.mark.parametrize("fine_amplitude,resolved", [(0.355, True), (0.30, False)])
def test_the_resolution_check_says_whether_vivsims_own_value_is_resolved(tmp_path,
                                                                       fine_amplitude,
                                                                       resolved):
    """The rotary case on the fine grid and at a smaller dt: C_L rms 1.4 % off the default
    is resolved (within 3 %), 14 % off is not; the table lists each run's change."""
    ctx = context(tmp_path, {1.0: fake_run(-2.5, 0.35)})
    ctx.plan.actuation["rotary"] = "rotary"
    ctx.plan.actuation_checks["rotary"] = {"fine": "rotary-fine", "cfl0.25": "rotary-cfl"}
    ctx.runs.update({"rotary": fake_run(0.0, 0.35), "rotary-fine": fake_run(0.0, fine_amplitude),
                     "rotary-cfl": fake_run(0.0, 0.35)})
    text = section16(ctx)
    if resolved:
        assert "change by at most 1.4 %" in text and "vivsim's own values are resolved" in text
    else:
        assert "change by up to 14 %" in text and "not resolved" in text
    rows = (tmp_path / "table16_resolution.csv").read_text().splitlines()
    assert len(rows) == 1 + 3 * 3 and any("rotary-fine" in r for r in rows)
