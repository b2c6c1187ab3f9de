"""validation/compare_controllers.py's flow-actuator pairs: a law designed in force units
(pid, lqr) commands its lift over the identified gain; a learned policy's action is the
actuator's command itself (its environment's action), so no gain comes between."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "validation"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import compare_controllers as compare  # noqa: E402

from vivsim.actuation.command import from_controller  # noqa: E402
from vivsim.actuation.parameters import ActuatorParameters  # noqa: E402

IDENTIFIED = {"rotation": {"gain": -1.2, "lag": 0.85}, "jets": {"gain": 3.0, "lag": 0.5}}


def test_a_policy_commands_the_actuator_directly_and_a_force_law_through_the_gain():
    pairs = compare.pairs(None, "policy.npz", IDENTIFIED)
    assert ("rotation", "policy") in [(a, n) for a, n, _ in pairs]
    force_law = ActuatorParameters(**compare.actuator_keys("rotation", IDENTIFIED, False))
    policy = ActuatorParameters(**compare.actuator_keys("rotation", IDENTIFIED, False, False))
    assert from_controller(force_law, 1.2) == -1.0  # a lift of 1.2 N/m: alpha -1
    assert from_controller(policy, 1.5) == 1.5  # the policy's alpha, as it learned it
    assert from_controller(policy, 3.0) == compare.FLOW_LIMITS["rotation"]  # still bounded
