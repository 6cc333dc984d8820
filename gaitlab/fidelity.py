"""How far a physics preset drifts from the paper's 2 kHz under the same action sequence."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd

from gaitlab.envs.biped import SineGaitEnv
from gaitlab.schema import Config


def rollout_states(cfg: Config, actions: np.ndarray, seed: int = 0) -> np.ndarray:
    """Pelvis [x, y, z] and foot heights [left, right] (m) after each action, replayed open loop."""
    env = SineGaitEnv(cfg)
    env.reset(seed=seed)
    states = []
    for action in actions:
        _, _, terminated, _, _ = env.step(action)
        states.append(np.r_[env.pelvis_position(), env.foot_heights()])
        if terminated:
            break
    return np.array(states)


def policy_actions(run: Path | str, cfg: Config, steps: int, seed: int = 0) -> np.ndarray:
    """The actions a run's deterministic policy takes under `cfg`'s physics, to replay elsewhere."""
    from gaitlab.policies import load

    policy, _ = load(run)
    env = SineGaitEnv(cfg)
    obs, _ = env.reset(seed=seed)
    actions = []
    for _ in range(steps):
        action, _ = policy.predict(obs, deterministic=True)
        actions.append(action)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    return np.array(actions)


def smooth_random_actions(steps: int, seed: int = 0) -> np.ndarray:
    """Low-pass filtered random PD offsets (rad): gait-like, not the violent noise of a fresh policy."""
    rng = np.random.default_rng(seed)
    noise = rng.normal(0.0, 0.3, (steps, 10))
    actions = np.zeros_like(noise)
    for k in range(1, steps):
        actions[k] = 0.8 * actions[k - 1] + 0.2 * noise[k]
    return np.clip(actions, -1, 1)


def divergence(reference: Config, candidate: Config, actions: np.ndarray, seed: int = 0) -> pd.DataFrame:
    """Per control step: |pelvis position difference| and max |foot height difference| (m)."""
    a, b = rollout_states(reference, actions, seed), rollout_states(candidate, actions, seed)
    steps = min(len(a), len(b))
    control_period = reference.sim.control_period
    return pd.DataFrame({
        "t": (np.arange(steps) + 1) * control_period,
        "pelvis_error": np.linalg.norm(a[:steps, :3] - b[:steps, :3], axis=1),
        "pelvis_height_error": np.abs(a[:steps, 2] - b[:steps, 2]),
        "foot_height_error": np.abs(a[:steps, 3:] - b[:steps, 3:]).max(axis=1),
    })


def worst_divergence(candidate: Config, run: Path | str | None = None, seconds: float = 1.8,
                     seeds: int = 3) -> pd.DataFrame:
    """`divergence` of `candidate`'s physics from the paper's 2 kHz, the worst over `seeds` action
    sequences of `seconds`, indexed by time (s): smooth random actions, or those of `run`'s policy
    taken at 2 kHz."""
    reference = paper_physics(candidate)
    steps = round(seconds / candidate.sim.control_period)
    worst = None
    for seed in range(seeds):
        actions = policy_actions(run, reference, steps, seed) if run is not None else smooth_random_actions(steps, seed)
        table = divergence(reference, candidate, actions, seed).set_index("t")
        worst = table if worst is None else worst.combine(table, np.fmax)
    return worst


def paper_physics(cfg: Config) -> Config:
    """`cfg` with sim=paper (2 kHz) physics, the reference every preset is compared with."""
    from gaitlab.config import compose

    return dataclasses.replace(cfg, sim=compose(["sim=paper"]).sim)
