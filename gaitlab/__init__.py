"""gaitlab: learn bipedal gaits with custom styles from sine-wave foot-height references.

Importing gaitlab registers the Gymnasium environment ``gaitlab/SineGait-v0``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import gymnasium

if TYPE_CHECKING:
    from stable_baselines3.common.policies import ActorCriticPolicy

    from gaitlab.envs.biped import SineGaitEnv
    from gaitlab.schema import Config
    from gaitlab.vec_env import ThreadedVecEnv

__version__ = "0.1.0"
ENV_ID = "gaitlab/SineGait-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="gaitlab.envs.biped:SineGaitEnv")


def make_env(cfg: "Config", render_mode: str | None = None) -> "SineGaitEnv":
    """The Gymnasium environment for a composed config."""
    from gaitlab.envs.biped import SineGaitEnv

    return SineGaitEnv(cfg, render_mode=render_mode)


def load_policy(path: str | Path, device: str = "cpu") -> "ActorCriticPolicy":
    """The policy of a run folder, its best/ folder, a shipped policy (assets/policies/NAME) or a model
    file, as an SB3 policy: ``predict(obs, deterministic=True)`` on `make_env`'s raw observations."""
    from gaitlab.policies import load

    return load(path, device)[0]


def make_vec_env(cfg: "Config", n_envs: int | None = None, threads: int | None = None) -> "ThreadedVecEnv":
    """An SB3 VecEnv of `n_envs` (default train.n_envs) envs stepped in a thread pool (default train.threads)."""
    from gaitlab.vec_env import ThreadedVecEnv

    return ThreadedVecEnv.from_config(cfg, n_envs or cfg.train.n_envs, threads or cfg.train.threads)
