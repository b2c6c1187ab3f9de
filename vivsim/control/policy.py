"""`kind: policy`: a learned feedback policy, evaluated with numpy (no torch at run time).

The policy file (`controller.policy.file`, an .npz written by examples/train_ppo.py or
any tool) holds a multilayer perceptron: `W0, b0, W1, b1, ...` (observation -> action
mean), `activation` ('tanh' or 'relu', between hidden layers; the last layer is linear),
optionally `output` ('linear', the default, or 'tanh': the last layer's value squashed, as
SAC's actors are), `obs_scale` (3 values: the observation [y, y', f_L] is divided by it),
`action_scale` (the command is action_scale * clip(mean, -1, 1), N/m) and `control_every` (s: the
decision interval the policy was trained with; the command is held between decisions,
as vivsim.env.VIVEnv holds it). It sees the measurements only: y, y' and the lift.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from pydantic import Field

from vivsim.common.parameters import Strict, file_digest
from vivsim.control.base import ControllerEntry
from vivsim.control.external import ExternalController


class Policy(Strict):
    """`controller.policy`: a learned policy evaluated with numpy (vivsim.control.policy)."""

    file: str | None = Field(
        None, description="the policy .npz (examples/train_ppo.py writes one; kind policy)"
    )


ACTIVATIONS = {"tanh": np.tanh, "relu": lambda v: np.maximum(v, 0.0)}
#: the last layer's map to the action: PPO's Gaussian mean is linear, SAC's squashed
OUTPUTS = {"linear": lambda v: v, "tanh": np.tanh}


def load_policy(path: str | Path) -> dict:
    """The policy's arrays; ValueError (one line) if the file is not a policy."""
    import zipfile

    where = f"controller.policy.file: '{path}'"
    if not Path(path).exists():
        raise ValueError(f"{where} does not exist")
    if Path(path).is_dir():
        raise ValueError(f"{where} is a directory; give the policy's .npz file")
    if Path(path).is_file() and not zipfile.is_zipfile(path):
        # np.load reads any other bytes as a pickle and says so: not the user's problem
        raise ValueError(f"{where} is not a policy .npz (not a NumPy .npz archive; write "
                         "one with numpy.savez or vivsim's training example)")  # fmt: skip
    try:
        with np.load(Path(path), allow_pickle=False) as f:
            data = {k: f[k] for k in f.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        why = " ".join(str(exc).split())[:100]
        raise ValueError(f"{where} is not a policy .npz ({why})") from None
    layers = sorted(int(k[1:]) for k in data if k.startswith("W") and k[1:].isdigit())
    missing = [k for k in ("obs_scale", "action_scale", "control_every", "activation")
               if k not in data]  # fmt: skip
    if not layers or missing or layers != list(range(len(layers))):
        raise ValueError(f"controller.policy.file: '{path}' needs W0, b0, ... and "
                         f"{', '.join(missing) or 'consecutive layers'}")  # fmt: skip
    activation = str(data["activation"])
    if activation not in ACTIVATIONS:
        raise ValueError(f"controller.policy.file: activation {activation!r}; allowed: "
                         f"{', '.join(ACTIVATIONS)}")  # fmt: skip
    output = str(data.get("output", "linear"))
    if output not in OUTPUTS:
        raise ValueError(f"controller.policy.file: output {output!r}; allowed: "
                         f"{', '.join(OUTPUTS)}")  # fmt: skip
    data["output"] = output
    data["layers"] = [(data[f"W{i}"], data[f"b{i}"]) for i in layers]
    return data


def policy_action(layers, activation: str, observation: np.ndarray,
                  output: str = "linear") -> float:  # fmt: skip
    """The network's deterministic action (its mean) for one scaled observation."""
    h = observation
    for i, (w, b) in enumerate(layers):
        h = w @ h + b
        if i < len(layers) - 1:
            h = ACTIVATIONS[activation](h)
    return float(OUTPUTS[output](h[0]))


class PolicyController(ExternalController):
    """The external controller's held, saturated command, set by the policy itself."""

    kind = "policy"
    compiled_law = True

    def __init__(self, plant, *, start: float, file: str, max_force: float | None = None,
                 **_unused):  # fmt: skip
        super().__init__(plant, start=start, max_force=max_force)
        p = load_policy(file)
        self.layers, self.activation = p["layers"], str(p["activation"])
        self.output = p["output"]
        self.obs_scale = np.asarray(p["obs_scale"], dtype=float)
        self.action_scale = float(p["action_scale"])
        self.every = float(p["control_every"])
        self.next_decision = -math.inf

    @classmethod
    def from_parameters(cls, c, plant) -> PolicyController:
        return cls(plant, start=c.start, max_force=c.max_force, **c.policy.model_dump())

    def begin_step(self, t, y, vy, lift, z) -> None:
        if t + 1e-9 < self.next_decision:  # held between decisions
            return
        obs = np.array([y, vy, lift]) / self.obs_scale
        mean = policy_action(self.layers, self.activation, obs, self.output)
        self.command = self.action_scale * min(max(mean, -1.0), 1.0)
        self.next_decision = t + self.every

    def state(self) -> dict[str, np.ndarray]:
        return {"command": np.array([self.command, self.next_decision])}

    def restore(self, state: dict[str, np.ndarray]) -> None:
        self.command, self.next_decision = (float(v) for v in state["command"])


def check_policy(c) -> None:
    """A policy file is required and must be one (a bad file is one line before the run)."""
    if c.policy.file is None:
        raise ValueError("controller.policy.file: required for kind 'policy'")
    load_policy(c.policy.file)


def policy_inputs(c) -> dict[str, str]:
    """The policy file's content digest (scenario.files.scenario_inputs)."""
    return {"policy.file": file_digest(c.policy.file)} if c.policy.file is not None else {}


ENTRIES = (
    ControllerEntry(kind="policy", build=PolicyController.from_parameters, check=check_policy,
                    inputs=policy_inputs, actuators=("force", "rotation", "jets"),
                    keys={"policy": (Policy, Field(default_factory=Policy,
                                                   description="learned policy (kind policy)"))}),
)  # fmt: skip
