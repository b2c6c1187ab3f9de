"""The `actuator` section: every bad input is one line naming the key, exit 2."""

from __future__ import annotations

import pytest
from conftest import WAKE_FREE

from vivsim.cli import app
from vivsim.scenario import load_text

NS_FIXED = """\
name: ns-actuated
flow: {reynolds: 100}
fluid: {model: navier-stokes, grid: {n_theta: 64, n_r: 48, r_outer: 15}}
structure: {dof: [y], mass_ratio: 2.0, reduced_velocity: 5.0}
time: {end: 2.0}
output: {fields_every: 0, checkpoint_every: 0}
"""

BAD = [
    ("weights that do not sum to zero", "actuator: {kind: jets, jets: {weights: [1, -0.5]}}",
     "actuator.jets.weights"),
    ("all weights zero", "actuator: {kind: jets, jets: {weights: [0, 0]}}", "actuator.jets.weights"),
    ("one weight per slot", "actuator: {kind: jets, jets: {weights: [1, -0.5, -0.5]}}",
     "actuator.jets.weights"),
    ("overlapping slots", "actuator: {kind: jets, jets: {angles: [90, 95], width: 10}}",
     "actuator.jets.angles"),
    ("overlap across 0 degrees", "actuator: {kind: jets, jets: {angles: [355, 3], width: 10}}",
     "actuator.jets.angles"),
    ("zero width", "actuator: {kind: jets, jets: {width: 0}}", "actuator.jets.width"),
    ("negative width", "actuator: {kind: jets, jets: {width: -5}}", "actuator.jets.width"),
    ("slots too wide", "actuator: {kind: jets, jets: {width: 200}}", "actuator.jets.width"),
    # 64 cells around, 5.625 degrees each: 5 degrees covers one cell of the slot at 90
    ("a slot of one cell", "actuator: {kind: jets, jets: {width: 5}}", "actuator.jets.width"),
    ("negative lqr lag", "actuator: {kind: rotation, gain: -1.2}\ncontroller: {kind: lqr, "
     "start: 1, lqr: {lag: -0.5}}", "controller.lqr.lag"),
    ("zero limit", "actuator: {kind: rotation, limit: 0}", "actuator.limit"),
    ("negative limit", "actuator: {kind: rotation, limit: -1}", "actuator.limit"),
    ("unknown kind", "actuator: {kind: plasma}", "actuator.kind"),
    ("unknown key", "actuator: {kind: rotation, speed: 1}", "actuator.speed"),
    ("negative amplitude", "actuator: {kind: rotation, command: {amplitude: -1}}",
     "actuator.command.amplitude"),
    ("gain of the force actuator", "actuator: {kind: force, gain: 2}", "actuator.gain"),
    ("sliding mode on rotation", "actuator: {kind: rotation}\ncontroller: {kind: smc, start: 1}",
     "actuator.kind"),
    ("nn-composite on jets", "actuator: {kind: jets}\ncontroller: {kind: nn-composite, start: 1}",
     "actuator.kind"),
    ("lqr on rotation without a gain", "actuator: {kind: rotation}\ncontroller: {kind: lqr, start: 1}",
     "actuator.gain"),
    # an external law's output is the command: a gain would silently divide (and flip) it
    ("a gain with a law that commands directly",
     "actuator: {kind: rotation, gain: -1.2}\ncontroller: {kind: external, start: 1}",
     "actuator.gain"),
    ("designed pid on rotation without a gain",
     "actuator: {kind: rotation}\ncontroller: {kind: pid, start: 1}", "actuator.gain"),
    ("max_force on a flow actuator",
     "actuator: {kind: rotation, gain: -1.2}\ncontroller: {kind: pid, start: 1, max_force: 1}",
     "controller.max_force"),
    ("two limits that disagree",
     "actuator: {kind: force, limit: 2}\ncontroller: {kind: pid, start: 1, max_force: 1}",
     "actuator.limit"),
    ("open loop and a controller",
     "actuator: {kind: rotation, gain: -1.2, command: {mean: 1}}\ncontroller: {kind: pid, start: 1}",
     "actuator.command"),
]  # fmt: skip


@pytest.mark.parametrize("label,extra,needle", BAD, ids=[b[0] for b in BAD])
def test_bad_actuator_exits_2_with_one_line(runner, write_scenario, tmp_path, label, extra,
                                            needle):
    result = runner.invoke(app, ["validate", str(write_scenario(NS_FIXED + extra + "\n"))])
    assert result.exit_code == 2, result.output
    message = result.output.strip()
    assert "Traceback" not in message and len(message.splitlines()) == 1, message
    assert needle in message, message


@pytest.mark.parametrize("kind", ["rotation", "jets"])
def test_the_wake_oscillator_refuses_a_flow_actuator(runner, write_scenario, kind):
    """The reduced model has no wall: one line that says which model can."""
    result = runner.invoke(app, ["validate", str(write_scenario(
        WAKE_FREE + f"actuator: {{kind: {kind}, command: {{mean: 1}}}}\n"))])
    assert result.exit_code == 2, result.output
    assert "fluid.model wake-oscillator" in result.output and "force" in result.output


def test_force_is_the_default_and_a_limit_is_the_controllers_saturation():
    """No actuator section: today's force actuator; actuator.limit bounds a force law's
    output as controller.max_force does (vivsim.simulation.build)."""
    from vivsim.simulation.build import parts

    s = load_text(NS_FIXED.replace("2.0}\n", "2.0}\n", 1)).scenario
    assert s.actuator.kind == "force" and not s.actuator.acts_on_flow
    limited = load_text(NS_FIXED + "actuator: {limit: 0.25}\ncontroller: {kind: smc, start: 1}\n")
    assert parts(limited.scenario).controller.max_force == 0.25


def test_pid_with_its_own_gains_drives_rotation_without_a_gain():
    """Gains in the command's units: the PID's output is the command itself."""
    s = load_text(NS_FIXED + "actuator: {kind: rotation, limit: 2}\ncontroller: {kind: pid, "
                  "start: 1, pid: {kp: 1, ki: 0, kd: 0.5, derivative_filter: 0.1}}\n").scenario
    assert s.actuator.gain is None and s.controller.kind == "pid"
