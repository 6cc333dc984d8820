"""The threaded vector env equals stepping the envs one by one, with SB3's reset semantics."""

import numpy as np
import pytest

from gaitlab.config import compose
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.vec_env import ThreadedVecEnv


def _vec(model, n_envs, threads, overrides=()):
    cfg = compose(["sim=paper", *overrides])  # the `model` fixture is built at the paper's physics
    return ThreadedVecEnv([SineGaitEnv(cfg, model=model) for _ in range(n_envs)], threads)


def _rollout(venv, actions, seed=7):
    venv.seed(seed)
    observations = [venv.reset()]
    rewards, dones, infos = [], [], []
    for action in actions:
        obs, reward, done, info = venv.step(action)
        observations.append(obs)
        rewards.append(reward)
        dones.append(done)
        infos.append(info)
    return np.array(observations), np.array(rewards), np.array(dones), infos


@pytest.fixture
def actions():
    return np.random.default_rng(0).uniform(-1, 1, (40, 5, 10)).astype(np.float32)


def test_threads_give_the_same_results_as_one_by_one(model, actions):
    threaded = _rollout(_vec(model, 5, threads=2), actions)
    sequential = _rollout(_vec(model, 5, threads=1), actions)
    for a, b in zip(threaded[:3], sequential[:3]):
        np.testing.assert_array_equal(a, b)
    assert threaded[2].any(), "random actions should end some episodes within 40 steps"


def test_equals_independent_single_envs(model, actions):
    observations, rewards, dones, _ = _rollout(_vec(model, 5, threads=2), actions)
    for i in range(5):
        env = SineGaitEnv(compose(["sim=paper"]), model=model)
        obs, _ = env.reset(seed=7 + i)
        np.testing.assert_array_equal(observations[0, i], obs)
        for step, action in enumerate(actions[:, i]):
            obs, reward, terminated, truncated, _ = env.step(action)
            assert rewards[step, i] == pytest.approx(reward, rel=1e-6)
            assert dones[step, i] == (terminated or truncated)
            if dones[step, i]:
                break
            np.testing.assert_array_equal(observations[step + 1, i], obs)


def test_auto_reset_keeps_the_terminal_observation(model, actions):
    observations, _, dones, infos = _rollout(_vec(model, 5, threads=2), actions)
    step, env_index = map(int, np.argwhere(dones)[0])
    info = infos[step][env_index]
    assert info["TimeLimit.truncated"] is False
    assert "episode" in info
    terminal = info["terminal_observation"]
    # The returned observation is the first of the next episode: standing at 1.006 m, at rest.
    assert observations[step + 1, env_index, 0] == pytest.approx(1.0059, abs=1e-3)
    np.testing.assert_allclose(observations[step + 1, env_index, 19:25], 0.0)
    assert terminal[0] != pytest.approx(observations[step + 1, env_index, 0])


def test_truncation_is_flagged_for_sb3(model):
    venv = _vec(model, 2, threads=2, overrides=["task.episode_steps=3"])
    venv.seed(0)
    venv.reset()
    for _ in range(3):
        _, _, dones, infos = venv.step(np.zeros((2, 10), dtype=np.float32))
    assert dones.all()
    assert all(info["TimeLimit.truncated"] for info in infos)


def test_returned_arrays_are_not_reused_between_steps(model):
    venv = _vec(model, 2, threads=2)
    venv.seed(0)
    first = venv.reset()
    kept = first.copy()
    venv.step(np.zeros((2, 10), dtype=np.float32))
    np.testing.assert_array_equal(first, kept)


def test_envs_of_different_configs_are_refused(model):
    envs = [SineGaitEnv(compose(["sim=paper"]), model=model), SineGaitEnv(compose(["sim=paper", "command=lateral"]), model=model)]
    with pytest.raises(ValueError, match="steps envs of one config"):
        ThreadedVecEnv(envs, threads=1)
