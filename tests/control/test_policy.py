"""`controller.kind: policy`: a numpy MLP policy file (vivsim.control.policy)."""

from __future__ import annotations

import numpy as np
import pytest

from vivsim.common.errors import ScenarioError
from vivsim.control.policy import load_policy, policy_action
from vivsim.scenario import load_text, with_overrides
from vivsim.simulation.loop import Simulation

BASE = """\
name: policy
flow: {reynolds: 150}
fluid: {model: wake-oscillator}
structure: {dof: [y], mass: 1.571, stiffness: 2.48}
controller: {kind: none, start: 40.0, max_force: 2.0}
time: {end: 100.0, sample_every: 0.05}
output: {fields_every: 0, checkpoint_every: 0}
"""


def damper(path, gain: float, every: float = 0.05):
    """A one-hidden-layer tanh network that is, for small inputs, u ~ -gain y' (a damper):
    tanh(0.01 v) / 0.01 = v to 1e-4 for |v| < 1."""
    np.savez(path, W0=np.array([[0.0, 0.01, 0.0]]), b0=np.zeros(1),
             W1=np.array([[-gain / 0.01 / 2.0]]), b1=np.zeros(1), activation=np.array("tanh"),
             obs_scale=np.ones(3), action_scale=np.array(2.0),
             control_every=np.array(every))  # fmt: skip
    return path


def test_policy_action_is_the_network(tmp_path):
    p = load_policy(damper(tmp_path / "d.npz", 1.0))
    obs = np.array([0.3, 0.2, -0.5])
    expected = -1.0 / 0.01 / 2.0 * np.tanh(0.01 * 0.2)
    assert policy_action(p["layers"], "tanh", obs) == pytest.approx(expected, rel=1e-12)


def test_policy_damper_is_the_structural_damper(tmp_path):
    """u = -c y' from a policy file (decided every step) is structural damping c: the
    response matches the uncontrolled run with damping_ratio c / (2 sqrt(K m)) to 1 %
    (the command is held over each step, the damping acts at every RK stage)."""
    c = 1.0
    zeta = float(c / (2 * np.sqrt(2.48 * 1.571)))
    damped = Simulation(with_overrides(load_text(BASE), **{"structure.damping_ratio": zeta}))
    damped.run()
    path = damper(tmp_path / "d.npz", c, every=1e-9)
    loaded = with_overrides(load_text(BASE), **{"controller.kind": "policy",
                                                "controller.start": 0.0,
                                                "controller.policy.file": str(path)})  # fmt: skip
    sim = Simulation(loaded)
    sim.run()
    ts, ds = sim.timeseries(), damped.timeseries()
    late = np.asarray(ts["t"]) >= 60.0
    y_policy = np.max(np.abs(np.asarray(ts["y"])[late]))
    y_damped = np.max(np.abs(np.asarray(ds["y"])[late]))
    assert y_policy == pytest.approx(y_damped, rel=0.01)
    free = Simulation(load_text(BASE))
    free.run()
    fs = free.timeseries()
    assert y_damped < 0.5 * np.max(np.abs(np.asarray(fs["y"])[np.asarray(fs["t"]) >= 60.0]))
    assert np.max(np.abs(np.asarray(ts["u"]))) <= 2.0 + 1e-12


@pytest.mark.parametrize("content, message", [
    (None, "does not exist"), ("no-layers", "needs W0"), ("text", "not a NumPy .npz"),
    ("folder", "is a directory")])  # fmt: skip
def test_bad_policy_file_is_one_line(tmp_path, content, message):
    path = tmp_path / "p.npz"
    if content == "no-layers":
        np.savez(path, obs_scale=np.ones(3))
    elif content == "text":
        path.write_text("W0: [1, 2]\n")
    elif content == "folder":
        path.mkdir()
    text = BASE.replace("kind: none", f"kind: policy, policy: {{file: '{path}'}}")
    with pytest.raises(ScenarioError, match=message) as err:
        load_text(text)
    assert "controller.policy.file" in str(err.value) and "\n" not in str(err.value)


def test_policy_needs_a_file():
    with pytest.raises(ScenarioError, match="controller.policy.file: required"):
        load_text(BASE.replace("kind: none", "kind: policy"))


def test_policy_tanh_output_squashes_the_last_layer(tmp_path):
    """`output: tanh` (SAC's actor) gives tanh of the linear last layer; a file without the
    key keeps the linear output; an unknown output is one line naming the allowed ones."""
    path = damper(tmp_path / "d.npz", 1.0)
    with np.load(path) as f:
        arrays = {k: f[k] for k in f.files}
    np.savez(tmp_path / "s.npz", **arrays, output=np.array("tanh"))
    linear, squashed = load_policy(path), load_policy(tmp_path / "s.npz")
    obs = np.array([0.0, 60.0, 0.0])  # the hidden unit near saturation: -50 tanh(0.6)
    a = policy_action(linear["layers"], "tanh", obs, linear["output"])
    assert linear["output"] == "linear" and a == pytest.approx(-50 * np.tanh(0.6))
    b = policy_action(squashed["layers"], "tanh", obs, squashed["output"])
    assert b == pytest.approx(np.tanh(a), rel=1e-12)
    np.savez(tmp_path / "bad.npz", **arrays, output=np.array("sigmoid"))
    with pytest.raises(ValueError, match="output 'sigmoid'; allowed: linear, tanh"):
        load_policy(tmp_path / "bad.npz")
