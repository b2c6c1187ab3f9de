"""`vivsim identify`: a step in a flow actuator's command on a tiny grid gives the lift's
gain (the rotation's Magnus lift is negative for counter-clockwise spin) and a lag."""

from __future__ import annotations

import re

import pytest
import yaml

from vivsim.cli import app

TINY = """\
name: tiny-rotation
flow: {reynolds: 40}
fluid: {model: navier-stokes, grid: {n_theta: 32, n_r: 16, r_outer: 8}}
structure: {dof: []}
actuator: {kind: rotation, command: {mean: 0.0}}
time: {end: 16.0, sample_every: 0.05}
output: {fields_every: 0, checkpoint_every: 0}
"""


def test_identify_fits_a_negative_magnus_gain_and_writes_the_key(runner, write_scenario,
                                                                    tmp_path):
    out = tmp_path / "gain.yaml"
    result = runner.invoke(app, ["identify", str(write_scenario(TINY)), "--step", "0.5",
                                 "--at", "8", "--out", str(out)])
    assert result.exit_code == 0, result.output
    gain = float(re.search(r"actuator.gain (\S+)", result.output).group(1))
    assert gain < 0  # counter-clockwise spin, flow in +x: lift towards -y (Magnus)
    written = yaml.safe_load(out.read_text())  # the keys a scenario merges, as numbers
    assert written["actuator"]["gain"] == pytest.approx(gain, rel=1e-3)
    assert written["controller"]["lqr"]["lag"] > 0


def test_identify_refuses_a_scenario_without_a_flow_actuator(runner, write_scenario):
    text = TINY.replace("actuator: {kind: rotation, command: {mean: 0.0}}\n", "")
    result = runner.invoke(app, ["identify", str(write_scenario(text)), "--step", "0.5"])
    assert result.exit_code == 2 and "rotation or jets" in result.output
