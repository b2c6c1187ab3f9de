"""A policy learned on the Navier-Stokes solver itself: the paper's cylinder at Ur 5, actuated
by rotation.

    pip install -e ".[rl]" stable-baselines3 "torch==2.13.0"   # torch: CPU build
    python examples/learn_rotation.py [--algo sac|ppo] [--minutes 60] [--envs 1]
                                      [--out results/learn-rotation]

1. Trains stable-baselines3's SAC (default: off-policy, every solver sample is replayed many
   times, which is what a solver that costs 0.07 s a decision needs) or PPO on
   `vivsim/VIV-v0` with scenario paper-smc-uncertain
   (Re 150, m = 1.571 kg, Ur 5, 2-DOF, the paper's uncertainty on at 105 s) and
   `actuator.kind: rotation`: the action is alpha = Omega R / U in [-ALPHA, ALPHA], held
   for CONTROL_EVERY s; the observation is [y, y', f_L] / OBS_SCALE; the reward
   -|y|/D - 0.01 (alpha/ALPHA)^2 (the env's default -(y/D)^2 gives little signal once the
   amplitude is small: at 3 % of D it weighs no more than the command's cost). Episodes of
   EPISODE s start from the saturated
   free vibration at 100 s (computed once per environment). Training runs on the coarser
   TRAIN_GRID (about 7x cheaper per simulated second than the default grid at alpha 2);
   --envs > 1 steps that many environments in worker processes (SubprocVecEnv).
   Training stops after --steps decisions or --minutes of wall time, whichever is first;
   the model is saved every --save-every decisions, so a stopped run keeps its policy.
2. Exports the actor's deterministic network to `policy.npz` (vivsim.control.policy's
   format: PPO's Gaussian mean, linear output; SAC's squashed mean, `output: tanh`).
3. Evaluates it on the *default* grid (the transfer from the training grid) and on the
   training grid: the paper's case to --eval-end with `controller.kind: policy`, against
   the free vibration, y_max and y_rms over the last 20 s. The suppression is 1 - y_max
   (controlled) / y_max (free).
Writes --out/training.json (training wall time, decisions, evaluation) and prints it.
"""

from __future__ import annotations

import argparse
import json
import time
from functools import partial
from pathlib import Path

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from train_ppo import export  # examples/: PPO's export is shared with the wake example

import vivsim
import vivsim.env  # noqa: F401 - registers vivsim/VIV-v0
from vivsim.common.units import DIAMETER

SCENARIO = "paper-smc-uncertain"
ALPHA = 2.0  # the rotation rate's bound: past the end of shedding at Re 100
TRAIN_GRID = {"n_theta": 128, "n_r": 88}
#: observation scales: y (m), y' (m/s), lift (N/m)
OBS_SCALE = np.array([0.5, 0.5, 1.0])
EPISODE = 40.0  # s of control per training episode (8 natural periods)
CONTROL_EVERY = 0.25  # s between decisions (about 20 per vortex-shedding period)
START = 100.0  # the scenario's controller.start: the saturated free vibration


def reward(y: float, vy: float, lift: float, alpha: float, bound: float = ALPHA) -> float:
    """-|y|/D - 0.01 (alpha/bound)^2, averaged by the env over each decision's fluid steps."""
    return -abs(y) / DIAMETER - 0.01 * (alpha / bound) ** 2


def scenario_keys(grid: dict | None, end: float) -> dict:
    keys = {"actuator.kind": "rotation", "actuator.limit": ALPHA, "time.end": end,
            "fluid.threads": 1}  # fmt: skip
    if grid:
        keys["fluid.grid"] = grid
    return keys


def decision_interval(grid: dict | None) -> float:
    """CONTROL_EVERY rounded to a whole number of the grid's fluid steps."""
    from vivsim.scenario import load, with_overrides
    from vivsim.scenario.packaged import resolve
    from vivsim.simulation.loop import Simulation

    s = with_overrides(load(resolve(SCENARIO)), **scenario_keys(grid, START + EPISODE),
                       **{"controller.kind": "external"})  # fmt: skip
    dt = Simulation(s).dt
    return max(1, round(CONTROL_EVERY / dt)) * dt


def make_env(every: float):
    # bound here, in the parent: a worker process (forkserver) sees the module's default ALPHA
    keys, cost = scenario_keys(TRAIN_GRID, START + EPISODE), partial(reward, bound=ALPHA)

    def build():
        env = gym.make("vivsim/VIV-v0", scenario=SCENARIO, control_every=every, reward=cost,
                       overrides=keys)  # fmt: skip
        env = gym.wrappers.RescaleAction(env, -1.0, 1.0)
        space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float64)
        return gym.wrappers.TransformObservation(env, lambda o: o / OBS_SCALE, space)

    return build


def export_sac(model, path: Path, control_every: float) -> Path:
    """SAC's actor (ReLU hidden layers, tanh-squashed mean) as vivsim.control.policy's .npz."""
    import torch

    from vivsim.control.policy import load_policy, policy_action

    layers = [m for m in model.actor.latent_pi if isinstance(m, torch.nn.Linear)]
    layers.append(model.actor.mu)
    arrays = {}
    for i, layer in enumerate(layers):
        arrays[f"W{i}"] = layer.weight.detach().numpy().astype(float)
        arrays[f"b{i}"] = layer.bias.detach().numpy().astype(float)
    np.savez(path, **arrays, activation=np.array("relu"), output=np.array("tanh"),
             obs_scale=OBS_SCALE, action_scale=np.array(ALPHA),
             control_every=np.array(control_every))  # fmt: skip
    policy = load_policy(path)
    for obs in np.random.default_rng(0).normal(size=(20, 3)):
        with torch.no_grad():
            act = model.actor(torch.as_tensor(obs[None], dtype=torch.float32), deterministic=True)
        mine = policy_action(policy["layers"], "relu", obs, "tanh")
        assert abs(mine - float(act[0, 0])) < 1e-5
    return path


def export_policy(model, algo: str, path: Path, control_every: float) -> Path:
    """The trained actor as vivsim.control.policy's .npz (PPO's or SAC's export)."""
    if algo == "ppo":
        return export(model, path, control_every, OBS_SCALE, ALPHA)
    return export_sac(model, path, control_every)


def evaluate(policy: Path, out: Path, end: float, grid: dict | None, label: str) -> dict:
    """The paper's case on `grid` (None: the default): free, and with the policy from 100 s."""
    rows = {}
    for run, kind in (("free", "none"), ("policy", "policy")):
        keys = {**scenario_keys(grid, end), "controller.kind": kind,
                "output.checkpoint_every": 0.0}  # fmt: skip
        if kind == "policy":
            keys["controller.policy.file"] = str(policy)
        start = time.perf_counter()
        res = vivsim.run(SCENARIO, out / f"ns-{label}-{run}.h5", overrides=keys)
        t, y = np.asarray(res.timeseries["t"]), np.asarray(res.timeseries["y"])
        w = t >= end - 20.0
        rows[run] = {"y_rms_last20s": float(np.sqrt(np.mean(y[w] ** 2))),
                     "y_max_last20s": float(np.max(np.abs(y[w]))),
                     "wall_s": round(time.perf_counter() - start, 1)}  # fmt: skip
        if kind == "policy":
            cmd = np.asarray(res.timeseries["command"])[t >= START]
            rows[run]["alpha_rms"] = float(np.sqrt(np.mean(cmd**2)))
            rows[run]["power_mean"] = res.summary.get("power_mean")
        print(f"  {label} {run}: {rows[run]}", flush=True)
    rows["suppression_percent"] = 100 * (1 - rows["policy"]["y_max_last20s"]
                                         / rows["free"]["y_max_last20s"])  # fmt: skip
    return rows


class Budget(BaseCallback):
    """Stops learn() after `minutes` of wall time; saves the model every `every` decisions;
    prints each finished episode's return (progress on a terminal and in a log)."""

    def __init__(self, minutes: float, every: int, out: Path):
        super().__init__()
        self.minutes, self.every, self.out = minutes, every, out

    def _on_training_start(self) -> None:
        self.t0, self.next_save, self.returns = time.perf_counter(), self.every, {}
        self.curve = []  # [minutes, decisions, return] per finished episode

    def _on_step(self) -> bool:
        for i, (r, done) in enumerate(zip(self.locals["rewards"], self.locals["dones"])):
            self.returns[i] = self.returns.get(i, 0.0) + float(r)
            if done:
                row = [round((time.perf_counter() - self.t0) / 60, 2), self.num_timesteps,
                       round(self.returns.pop(i), 3)]  # fmt: skip
                self.curve.append(row)
                print(f"[{row[0]:6.1f} min] decisions {row[1]:7d}  episode return {row[2]:8.2f}",
                      flush=True)  # fmt: skip
        if self.num_timesteps >= self.next_save:
            self.model.save(self.out / "model")
            self.next_save += self.every
        return time.perf_counter() - self.t0 < 60.0 * self.minutes


def plot(record: dict, out: Path) -> Path:
    """out/learning.png (and .pdf): the episode returns against the training wall time, and
    y(t) on the default grid, free and with the policy from START."""
    import h5py

    from vivsim.post import style
    from vivsim.scenario import load
    from vivsim.scenario.packaged import resolve

    with style.styled():
        fig, (top, bottom) = style.figure(4.2, 2, 1)
        curve = np.asarray(record.get("episode_returns") or np.zeros((0, 3)), dtype=float)
        if len(curve):
            top.plot(curve[:, 0], curve[:, 2], ".", ms=2, color="0.6", label="episode")
            k = min(10, len(curve))
            mean = np.convolve(curve[:, 2], np.ones(k) / k, mode="valid")
            top.plot(curve[k - 1 :, 0], mean, color="C0", label=f"mean of {k}")
        top.set(xlabel="training wall time (min)", ylabel="episode return",
                title=f"{record.get('algorithm', '').upper()} on the training grid")  # fmt: skip
        for run, colour in (("free", "0.5"), ("policy", "C3")):
            with h5py.File(out / f"ns-default-{run}.h5", "r") as f:
                t, y = f["timeseries/t"][:], f["timeseries/y"][:]
            bottom.plot(t, y / DIAMETER, color=colour, lw=0.6,
                        label="free" if run == "free" else "rotation policy")  # fmt: skip
        uncertainty = load(resolve(SCENARIO)).scenario.uncertainty.start
        style.mark_switches(bottom, {"controller on": START, "uncertainty on": uncertainty})
        bottom.set(xlabel="t (s)", ylabel="y / D", title="paper's case on the default grid")
        style.legend_below(fig, ncols=3)
        return style.save(fig, out / "learning.png")


def main() -> None:
    global ALPHA
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--algo", choices=("sac", "ppo"), default="sac")
    ap.add_argument("--steps", type=int, default=200_000, help="decisions at most")
    ap.add_argument("--minutes", type=float, default=180.0, help="training wall time at most")
    ap.add_argument("--envs", type=int, default=1, help="environments (worker processes if > 1)")
    ap.add_argument("--alpha", type=float, default=ALPHA,
                    help=f"bound on |alpha| (default {ALPHA}; a larger bound buys authority)")
    ap.add_argument("--save-every", type=int, default=2048)
    ap.add_argument("--out", type=Path, default=Path("results/learn-rotation"))
    ap.add_argument("--eval-end", type=float, default=200.0, help="time.end of the evaluation")
    ap.add_argument("--eval-only", action="store_true",
                    help="evaluate --out/policy.npz (exported first from --out/model.zip, "
                    "the last save of a stopped run, where it is missing)")
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw --out/learning.png from --out's record and runs")  # fmt: skip
    a = ap.parse_args()
    ALPHA = a.alpha  # read by scenario_keys, make_env and the export
    a.out.mkdir(parents=True, exist_ok=True)
    if a.plot_only:
        print(f"figure: {plot(json.loads((a.out / 'training.json').read_text()), a.out)}")
        return
    torch.set_num_threads(1)
    every = decision_interval(TRAIN_GRID)
    report = {"scenario": SCENARIO, "actuator": "rotation", "alpha_limit": ALPHA,
              "train_grid": TRAIN_GRID, "control_every_s": every}  # fmt: skip
    policy = a.out / "policy.npz"
    if a.eval_only and not policy.is_file() and (a.out / "model.zip").is_file():
        # a run stopped before its end has saved its model but not exported its policy
        export_policy((PPO if a.algo == "ppo" else SAC).load(a.out / "model.zip"), a.algo,
                      policy, every)  # fmt: skip
    if not a.eval_only:
        vec = SubprocVecEnv if a.envs > 1 else DummyVecEnv
        env = vec([make_env(every) for _ in range(a.envs)])
        if a.algo == "ppo":
            model = PPO("MlpPolicy", env, n_steps=1024 // a.envs, batch_size=128, gamma=0.99,
                        learning_rate=3e-4, seed=0, verbose=0,
                        policy_kwargs={"net_arch": [64, 64]})  # fmt: skip
        else:  # SB3's defaults but a smaller network and a shorter random start
            model = SAC("MlpPolicy", env, learning_starts=1000, batch_size=256, gamma=0.99,
                        learning_rate=3e-4, seed=0, verbose=0,
                        policy_kwargs={"net_arch": [128, 128]})  # fmt: skip
        start = time.perf_counter()
        budget = Budget(a.minutes, a.save_every, a.out)
        model.learn(total_timesteps=a.steps, callback=budget)
        wall = time.perf_counter() - start
        model.save(a.out / "model")
        env.close()
        export_policy(model, a.algo, policy, every)
        report |= {"algorithm": a.algo, "training_decisions": int(model.num_timesteps),
                   "training_wall_s": round(wall, 1), "envs": a.envs,
                   "episode_returns": budget.curve}  # fmt: skip
        print(f"trained {model.num_timesteps} decisions in {wall / 60:.1f} min; {policy}",
              flush=True)  # fmt: skip
    report["evaluation"] = {
        "default_grid": evaluate(policy, a.out, a.eval_end, None, "default"),
        "train_grid": evaluate(policy, a.out, a.eval_end, TRAIN_GRID, "train"),
    }
    record = a.out / "training.json"
    if a.eval_only and record.exists():  # keep the training's record
        report = {**json.loads(record.read_text()), "evaluation": report["evaluation"]}
    tmp = record.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(report, indent=1))
    tmp.replace(record)
    print(json.dumps(report, indent=1))
    print(f"figure: {plot(report, a.out)}")


if __name__ == "__main__":
    main()
