"""PPO on the calibrated wake oscillator, exported to numpy, evaluated on Navier-Stokes.

    pip install -e ".[rl]" stable-baselines3 "torch==2.13.0"   # torch: CPU build
    python examples/train_ppo.py [--steps 60000] [--out results/ppo] [--eval-end 200]

1. Trains stable-baselines3's PPO on `vivsim/VIV-v0` (scenario wake/wake-smc-uncertain:
   the paper's cylinder on the calibrated wake oscillator), episodes of EPISODE s from the
   saturated free vibration, with Delta1-Delta3 drawn per episode (domain randomisation).
   Actions are scaled to [-1, 1] (x max_force), observations divided by OBS_SCALE.
2. Exports the actor's mean network (Linear-Tanh-Linear-Tanh-Linear) to `policy.npz` in
   the format of vivsim.control.policy, and checks that numpy and torch agree on it.
3. Runs the paper's uncertain case on the Navier-Stokes model with `controller.kind:
   policy` (no torch needed there) and prints the suppression against free vibration.
Prints the training wall time; the result file and policy are written to --out.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import vivsim
import vivsim.env  # noqa: F401 - registers vivsim/VIV-v0
from vivsim.control.policy import load_policy, policy_action

SCENARIO = "wake/wake-smc-uncertain"
#: observation scales: y (m), y' (m/s), lift (N/m)
OBS_SCALE = np.array([0.5, 0.5, 1.0])
EPISODE = 30.0  # s of control per training episode
MAX_FORCE = 2.0  # N/m
RANDOMIZE = {"stiffness_fraction": (-0.3, 0.1), "actuator_fraction": (-0.3, 0.1),
             "disturbance.amplitude": (0.0, 0.6)}  # fmt: skip


def make_env():
    env = gym.make("vivsim/VIV-v0", scenario=SCENARIO, max_force=MAX_FORCE,
                   randomize=RANDOMIZE, overrides={"time.end": 100.0 + EPISODE})  # fmt: skip
    env = gym.wrappers.RescaleAction(env, -1.0, 1.0)
    space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float64)
    return gym.wrappers.TransformObservation(env, lambda o: o / OBS_SCALE, space)


def export(model, path: Path, control_every: float, obs_scale=OBS_SCALE,
           action_scale: float = MAX_FORCE) -> Path:
    """The actor's mean network as vivsim.control.policy's .npz."""
    import torch

    layers = [m for m in model.policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    layers.append(model.policy.action_net)
    arrays = {}
    for i, layer in enumerate(layers):
        arrays[f"W{i}"] = layer.weight.detach().numpy().astype(float)
        arrays[f"b{i}"] = layer.bias.detach().numpy().astype(float)
    np.savez(path, **arrays, activation=np.array("tanh"),
             obs_scale=np.asarray(obs_scale), action_scale=np.array(action_scale),
             control_every=np.array(control_every))  # fmt: skip
    policy = load_policy(path)
    rng = np.random.default_rng(0)
    for obs in rng.normal(size=(20, 3)):
        with torch.no_grad():
            mean = model.policy.get_distribution(
                torch.as_tensor(obs[None], dtype=torch.float32)).distribution.mean  # fmt: skip
        assert abs(policy_action(policy["layers"], "tanh", obs) - float(mean[0, 0])) < 1e-4
    return path


def evaluate(policy: Path, out: Path, end: float) -> dict:
    """The paper's uncertain case on Navier-Stokes: free, and with the policy from t = 100."""
    rows = {}
    for label, kind in (("free", "none"), ("policy", "policy")):
        overrides = {"controller.kind": kind, "time.end": end, "controller.max_force": MAX_FORCE}
        if kind == "policy":
            overrides["controller.policy.file"] = str(policy)
        res = vivsim.run("paper-smc-uncertain", out / f"ns-{label}.h5", overrides=overrides)
        t, y = np.asarray(res.timeseries["t"]), np.asarray(res.timeseries["y"])
        w = t >= end - 20.0
        rows[label] = {"y_rms_last20s": float(np.sqrt(np.mean(y[w] ** 2))),
                       "y_max_last20s": float(np.max(np.abs(y[w])))}  # fmt: skip
    rows["suppression_percent"] = 100 * (1 - rows["policy"]["y_rms_last20s"]
                                         / rows["free"]["y_rms_last20s"])  # fmt: skip
    return rows


def main() -> None:
    from stable_baselines3 import PPO

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=60_000, help="PPO time steps (decisions)")
    ap.add_argument("--out", type=Path, default=Path("results/ppo"))
    ap.add_argument("--eval-end", type=float, default=200.0, help="time.end of the NS runs")
    ap.add_argument("--skip-eval", action="store_true")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    env = make_env()
    control_every = env.unwrapped.control_every
    model = PPO("MlpPolicy", env, n_steps=1200, batch_size=200, gamma=0.98, seed=0, verbose=0,
                policy_kwargs={"net_arch": [32, 32]})  # fmt: skip
    start = time.perf_counter()
    model.learn(total_timesteps=a.steps)
    wall = time.perf_counter() - start
    model.save(a.out / "ppo")
    policy = export(model, a.out / "policy.npz", control_every)
    report = {"training_steps": a.steps, "training_wall_s": round(wall, 1),
              "control_every_s": control_every, "policy": str(policy)}  # fmt: skip
    print(f"trained {a.steps} decisions in {wall:.0f} s; policy {policy}", flush=True)
    if not a.skip_eval:
        report["navier_stokes"] = evaluate(policy, a.out, a.eval_end)
    (a.out / "ppo.json").write_text(json.dumps(report, indent=1))
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
