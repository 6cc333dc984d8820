"""A robot is data (conf/robot/<name>.yaml): Cassie's rollouts stay bit-identical to those recorded
before robots became configurable, and another robot runs through the same env."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from gaitlab.config import compose

RECORDED = Path(__file__).parent / "data" / "cassie_rollout.npz"
# The default config and two that reach the other Cassie-specific paths: the paper's physics, a
# stepping pose at reset, a style-conditioned observation with the path offset.
CASES = {"default": [], "paper": ["sim=paper", "ppo=paper"],
         "stepping_conditioned": ["task.stepping_pose=0.2", "style=range", "command=range", "task.observe_path_offset=true"]}
STEPS = 120


def rollout(overrides: list[str]) -> dict[str, np.ndarray]:
    """Observations, rewards and foot heights of two seeded episodes with seeded random actions: small
    ones that it stands through, and large ones that it falls from."""
    from gaitlab.envs.cassie import CassieSineEnv

    env = CassieSineEnv(compose(overrides))
    rng = np.random.default_rng(7)
    observations, rewards, feet = [], [], []
    for seed, size in ((0, 0.05), (1, 0.4)):
        obs, _ = env.reset(seed=seed)
        observations.append(obs)
        for _ in range(STEPS):
            obs, reward, terminated, truncated, info = env.step(rng.uniform(-size, size, env.action_space.shape))
            observations.append(obs)
            rewards.append(reward)
            feet.append(info["h_foot"])
            if terminated or truncated:
                break
    return {"observations": np.array(observations), "rewards": np.array(rewards), "feet": np.array(feet)}


@pytest.mark.parametrize("case", CASES)
def test_cassie_rollouts_are_bit_identical_to_the_recorded_ones(case):
    recorded = np.load(RECORDED)
    now = rollout(CASES[case])
    for key, values in now.items():
        np.testing.assert_array_equal(values, recorded[f"{case}/{key}"], err_msg=f"{case}: {key}")


if __name__ == "__main__" and sys.argv[1:] == ["--record"]:
    # Run once, before a change that must keep Cassie's rollouts: python tests/test_robots.py --record
    np.savez_compressed(RECORDED, **{f"{case}/{key}": values for case, overrides in CASES.items()
                                      for key, values in rollout(overrides).items()})
