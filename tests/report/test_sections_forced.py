"""Report section 11's OpenFOAM table (vivsim.report.sections_validation) on synthetic
forced runs: what agrees is decided by the numbers, over OpenFOAM's window."""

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
from vivsim.report.sections_validation import (
    _forced_against_openfoam,
    forced_case,
    forced_window_stats,
)

T = np.arange(0.0, 150.0, 0.02)
F0 = 0.195


def forced_ts(ratio: float, cl_amplitude: float = 0.6, late_change: float = 0.0) -> dict:
    """A lift locked on at f = ratio f_0, its amplitude changed by late_change after t = 75."""
    amp = cl_amplitude * np.where(T >= 75.0, 1.0 + late_change, 1.0)
    return {"t": T, "cl": 0.05 + amp * np.sin(2 * math.pi * ratio * F0 * T + 0.3),
            "cd": 1.3 + 0.1 * np.cos(4 * math.pi * ratio * F0 * T)}


def context(tmp_path, openfoam: dict) -> Context:
    path = tmp_path / "of.json"
    path.write_text(json.dumps(openfoam))
    return Context(out=tmp_path, plan=Plan(mode=Mode()), runs={}, mode=Mode(),
                   ref=load_reference(), openfoam_actuation=path)


def test_window_stats_recover_the_locked_lift():
    s = forced_window_stats(forced_ts(1.2), 75.0, 150.0, 1.2 * F0)
    assert s["C_L amplitude at f"] == pytest.approx(0.6, rel=1e-3)
    assert s["C_L rms"] == pytest.approx(0.6 / math.sqrt(2), rel=1e-2)
    assert s["f_L / f"] == pytest.approx(1.0, abs=0.02)
    assert s["mean C_D"] == pytest.approx(1.3, abs=2e-3)


def test_the_comparison_is_over_openfoams_window_and_counts_what_agrees(tmp_path):
    # the lift grows 10 % after t = 75: over OpenFOAM's window [75, 150] the two agree;
    # over the whole run they would not
    run = SimpleNamespace(result=SimpleNamespace(timeseries=forced_ts(1.0, late_change=0.1)))
    mine = forced_window_stats(run.result.timeseries, 75.0, 150.0, F0)
    entry = {"case": forced_case(1.0), "window": [75.0, 150.0],
             "mean_Cd": mine["mean C_D"] * 1.05, "Cl_rms": mine["C_L rms"],
             "Cl_at_f_amplitude": mine["C_L amplitude at f"] * 1.01,
             "lift_dominant_frequency_over_f": mine["f_L / f"]}
    text = _forced_against_openfoam(context(tmp_path, {forced_case(1.0): entry}),
                                    {1.0: run, 0.8: run}, F0)  # fmt: skip
    assert "3 of 4 values agree within 3 %" in text
    assert "OpenFOAM has not been run at f/f_0 = 0.8" in text


def test_without_openfoam_runs_it_says_so(tmp_path):
    run = SimpleNamespace(result=SimpleNamespace(timeseries=forced_ts(1.0)))
    text = _forced_against_openfoam(context(tmp_path, {}), {1.0: run}, F0)
    assert "No OpenFOAM run of the forced cases has been analysed yet" in text


def test_a_window_whose_halves_differ_is_named_with_both_codes_values(tmp_path):
    # vivsim's lift grows 10 % at t = 75, the middle of the window [0, 150]; OpenFOAM's
    # halves agree within 1 %: only vivsim is named, with the change it shows
    run = SimpleNamespace(result=SimpleNamespace(timeseries=forced_ts(1.0, late_change=0.1)))
    mine = forced_window_stats(run.result.timeseries, 0.0, 150.0, F0)
    entry = {"case": forced_case(1.0), "window": [0.0, 150.0], "mean_Cd": mine["mean C_D"],
             "Cl_rms": mine["C_L rms"],
             "halves": {"mean_Cd": [1.3, 1.3], "Cl_rms": [0.42, 0.424]}}
    text = _forced_against_openfoam(context(tmp_path, {forced_case(1.0): entry}), {1.0: run}, F0)
    assert "C_L rms still changes by more than 3 %" in text
    assert "f/f_0 1 (vivsim 0.42" in text  # the lift grows: a positive change
    assert "OpenFOAM 0.42" not in text
    entry["halves"]["Cl_rms"] = [0.42, 0.44]  # now OpenFOAM drifts too (+4.5 %)
    text = _forced_against_openfoam(context(tmp_path, {forced_case(1.0): entry}), {1.0: run}, F0)
    assert "OpenFOAM 0.42 then 0.44, +5 %" in text


def test_settled_halves_add_no_sentence(tmp_path):
    run = SimpleNamespace(result=SimpleNamespace(timeseries=forced_ts(1.0)))
    mine = forced_window_stats(run.result.timeseries, 0.0, 150.0, F0)
    entry = {"case": forced_case(1.0), "window": [0.0, 150.0], "Cl_rms": mine["C_L rms"],
             "halves": {"mean_Cd": [1.3, 1.3], "Cl_rms": [0.424, 0.424]}}
    text = _forced_against_openfoam(context(tmp_path, {forced_case(1.0): entry}), {1.0: run}, F0)
    assert "still changes" not in text


def test_a_run_that_ends_before_openfoams_window_is_compared_over_its_own_end(tmp_path):
    # OpenFOAM's window [200, 260] lies past the run's end (150): vivsim's values come from
    # its last 60 time units, the sentence says so, and no value is lost to an empty window
    run = SimpleNamespace(result=SimpleNamespace(timeseries=forced_ts(1.0)))
    mine = forced_window_stats(run.result.timeseries, T[-1] - 60.0, T[-1], F0)
    entry = {"case": forced_case(1.0), "window": [200.0, 260.0], "mean_Cd": mine["mean C_D"],
             "Cl_rms": mine["C_L rms"] * 1.1,
             "halves": {"mean_Cd": [1.3, 1.3], "Cl_rms": [0.42, 0.424]}}
    ctx = context(tmp_path, {forced_case(1.0): entry})
    text = _forced_against_openfoam(ctx, {1.0: run}, F0)
    assert "1 of 2 values agree within 3 %" in text
    assert "1 of 1 vivsim runs end before OpenFOAM's window" in text
    assert "still changes" not in text  # vivsim's halves are not over OpenFOAM's window
    assert "t = 90-150 (OpenFOAM's 200-260)" in " ".join(ctx.methods)
