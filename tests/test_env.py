"""The Gymnasium environment vivsim.env.VIVEnv (issue 16) on the wake oscillator: the
checker passes, reset(seed) reproduces episodes (domain randomisation included), the
physics is vivsim's own (zero action = the free vibration), vector envs step."""

import subprocess
import sys
import warnings

import gymnasium as gym  # the rl extra, in dev: installed by make test (fail, never skip)
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env  # noqa: E402

from vivsim.control.base import PAPER_PLANT  # noqa: E402
from vivsim.control.classical import lqr_gain  # noqa: E402
from vivsim.env import VIVEnv  # noqa: E402
from vivsim.scenario import load, with_overrides  # noqa: E402
from vivsim.simulation.loop import Simulation  # noqa: E402

SHORT = {"controller.start": 30.0, "time.end": 40.0}
RANDOM = {"stiffness_fraction": (-0.3, 0.0), "actuator_fraction": (-0.3, 0.0),
          "disturbance.amplitude": (0.0, 0.5)}  # fmt: skip


def make(**kw):
    return VIVEnv("wake/wake-smc", overrides=SHORT, **kw)


def _rollout(env, seed, policy, n=40):
    obs, _ = env.reset(seed=seed)
    rows = [obs]
    for _ in range(n):
        obs, r, term, trunc, _ = env.step(policy(obs))
        rows.append(np.r_[obs, r])
        if term or trunc:
            break
    return rows


def test_check_env_passes_and_spaces_are_documented():
    env = make(max_force=2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gymnasium's advice on unbounded / unnormalised boxes
        check_env(env, skip_render_check=True)
    assert env.action_space.shape == (1,) and env.action_space.high[0] == 2.0
    assert env.observation_space.shape == (3,)
    # default decision interval: the whole number of fluid steps nearest sample_every
    assert env.steps_per_action == max(1, round(0.05 / env.dt))
    assert env.control_every == pytest.approx(env.steps_per_action * env.dt)
    env.reset(seed=0)
    # the episode starts at the step nearest controller.start (dt need not divide it)
    assert abs(env.sim.t - 30.0) <= 0.5 * env.dt + 1e-12
    assert env.sim.controller.kind == "external"

@pytest.mark.slow

def test_reset_with_a_seed_reproduces_a_randomised_episode():
    rng = np.random.default_rng(5)
    actions = [rng.uniform(-1, 1, 1).astype(np.float32) for _ in range(40)]
    it = iter(actions * 2)
    a, b = make(randomize=RANDOM), make(randomize=RANDOM)
    ra, rb = _rollout(a, 7, lambda o: next(it)), _rollout(b, 7, lambda o: next(it))
    np.testing.assert_array_equal(np.array(ra[1:]), np.array(rb[1:]))
    drawn = a.sim.scenario.uncertainty
    assert -0.3 <= drawn.stiffness_fraction <= 0.0
    assert drawn.start == a._parent.t  # from the episode's first step, the fork
    one = make(randomize={"actuator_fraction": (-0.3, 0.0)})
    one.reset(seed=0)  # wake-smc has no uncertainty: the keys not drawn are zero
    u = one.sim.scenario.uncertainty
    assert u.stiffness_fraction == 0.0 and u.disturbance.amplitude == 0.0 and u.actuator_fraction < 0
    a.reset(seed=8)
    assert a.sim.scenario.uncertainty.stiffness_fraction != drawn.stiffness_fraction


def test_zero_action_is_the_free_vibration_and_feedback_suppresses_it():
    env = make()
    n = round((SHORT["time.end"] - SHORT["controller.start"]) / env.control_every)
    rows = _rollout(env, 0, lambda o: np.zeros(1, np.float32), n=n)
    free = Simulation(with_overrides(load("scenarios/wake/wake-free.yaml"), **{"time.end": 40.0}))
    free.run(end=env.sim.t)  # the episode's last step (dt need not divide 10 s)
    np.testing.assert_allclose(free.state.y, rows[-1][0], rtol=0, atol=1e-12)
    k = lqr_gain(PAPER_PLANT)[0]
    env = make()
    controlled = _rollout(env, 0, lambda o: (-k @ o[:2]).astype(np.float32).reshape(1), n=n)
    tail = lambda rows: np.max(np.abs(np.array(rows[-120:])[:, 0]))  # noqa: E731
    assert tail(controlled) < 0.1 * tail(rows)
    assert np.mean(np.array(controlled[1:])[:, 3]) > np.mean(np.array(rows[1:])[:, 3])


def test_gym_make_and_the_decision_interval_is_whole_steps():
    env = gym.make("vivsim/VIV-v0", scenario="wake/wake-smc", overrides=SHORT)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3,)
    with pytest.raises(ValueError, match="whole number of fluid steps"):
        make(control_every=0.021)
    with pytest.raises(ValueError, match="cannot randomize"):
        make(randomize={"mass": (1, 2)})

@pytest.mark.slow

def test_vector_envs_step():
    envs = gym.vector.SyncVectorEnv([make, make])
    obs, _ = envs.reset(seed=[1, 2])
    obs, reward, term, trunc, _ = envs.step(np.zeros((2, 1), np.float32))
    assert obs.shape == (2, 3) and reward.shape == (2,) and not term.any()
    envs.close()
    envs = gym.vector.AsyncVectorEnv([make, make])
    try:
        obs, _ = envs.reset(seed=[1, 2])
        obs, reward, _, _, _ = envs.step(np.zeros((2, 1), np.float32))
        assert obs.shape == (2, 3) and np.all(np.isfinite(reward))
    finally:
        envs.close()


def test_a_few_steps_on_the_navier_stokes_model():
    keys = {"fluid.grid": {"n_theta": 32, "n_r": 16, "r_outer": 10}, "controller.start": 0.2,
            "uncertainty.start": 0.3, "time.end": 0.5, "time.sample_every": 0.1}  # fmt: skip
    env = VIVEnv("ns-demo", overrides=keys, max_force=1.0)
    obs, _ = env.reset(seed=0)
    assert env.sim.t == pytest.approx(0.2, abs=env.dt) and np.all(np.isfinite(obs))
    obs, reward, term, trunc, info = env.step(np.array([5.0], np.float32))
    assert info["u"] == 1.0 and np.isfinite(reward) and not term  # clipped at max_force
    while not (term or trunc):
        obs, reward, term, trunc, info = env.step(np.array([0.5], np.float32))
    assert trunc and info["t"] == pytest.approx(0.5, abs=env.control_every)
    assert np.all(np.isfinite(obs))


def test_import_vivsim_does_not_import_gymnasium():
    code = "import sys, vivsim, vivsim.simulation; assert 'gymnasium' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
