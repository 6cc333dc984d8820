"""An SB3 VecEnv that steps its envs' MjData in a thread pool.

Each thread owns a fixed, contiguous slice of envs: it steps their physics (`mj_step` releases the
GIL), then computes their termination, reward and observation in one numpy pass (`finish_steps`)
and resets the ones that ended, so one thread's Python runs while another's physics does. No
env's result depends on another's, so for a given seed the results equal stepping the envs one by
one.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import Any, Sequence

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from gaitlab.config import default_threads
from gaitlab.envs.biped import SineGaitEnv, finish_steps
from gaitlab.envs.robot import build_model
from gaitlab.schema import Config


class ThreadedVecEnv(VecEnv):
    """Auto-resetting vector of `SineGaitEnv` with SB3's `terminal_observation` and
    `TimeLimit.truncated` info semantics."""

    def __init__(self, envs: Sequence[SineGaitEnv], threads: int | None = None):
        self.envs = list(envs)
        if any(env.config != self.envs[0].config for env in self.envs):
            raise ValueError("a ThreadedVecEnv steps envs of one config (finish_steps)")
        super().__init__(len(self.envs), self.envs[0].observation_space, self.envs[0].action_space)
        self.threads = max(1, min(threads or default_threads(), self.num_envs))
        bounds = np.linspace(0, self.num_envs, self.threads + 1).round().astype(int)
        self._slices = [slice(start, stop) for start, stop in zip(bounds[:-1], bounds[1:])]
        self._pool = ThreadPoolExecutor(self.threads, thread_name_prefix="gaitlab-physics") if self.threads > 1 else None
        self._obs = np.zeros((self.num_envs, *self.observation_space.shape), dtype=np.float32)
        self._rewards = np.zeros(self.num_envs, dtype=np.float32)
        self._dones = np.zeros(self.num_envs, dtype=bool)
        self._infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        self._actions = np.zeros((self.num_envs, *self.action_space.shape), dtype=np.float32)

    @classmethod
    def from_config(cls, cfg: Config, n_envs: int, threads: int | None = None) -> "ThreadedVecEnv":
        """`n_envs` envs sharing one compiled model (each its own copy where the dynamics draw the model's)."""
        model = build_model(cfg.robot, cfg.sim)
        return cls([SineGaitEnv(cfg, model=model) for _ in range(n_envs)], threads)

    # --- VecEnv API -----------------------------------------------------------------------------

    def reset(self) -> np.ndarray:
        for i, env in enumerate(self.envs):
            self.reset_infos[i] = env.reset_into(self._obs[i], seed=self._seeds[i])
        self._reset_seeds()
        self._reset_options()
        return self._obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions[:] = actions

    def step_wait(self):
        if self._pool is None:
            infos = self._step_slice(slice(0, self.num_envs))
        else:
            parts = [self._pool.submit(self._step_slice, part) for part in self._slices]
            infos = [info for part in parts for info in part.result()]
        self._infos = infos
        # SB3 keeps the previous observation while the next is written, so hand out a copy.
        return self._obs.copy(), self._rewards.copy(), self._dones.copy(), list(self._infos)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
        for env in self.envs:
            env.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.envs[i], attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        for i in self._get_indices(indices):
            setattr(self.envs[i], attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        return [getattr(self.envs[i], method_name)(*method_args, **method_kwargs) for i in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [env.render() for env in self.envs]

    # --- the hot path ---------------------------------------------------------------------------

    def _step_slice(self, part: slice) -> list[dict[str, Any]]:
        """One control step of a slice of envs, with auto-reset; fills that slice of the step's arrays."""
        envs, obs = self.envs[part], self._obs[part]
        for env, action in zip(envs, self._actions[part]):
            env.advance(action)
        rewards, terminated, truncated, infos = finish_steps(envs, obs)
        self._rewards[part] = rewards
        dones = self._dones[part]
        dones[:] = terminated | truncated
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = obs[i].copy()
            self.reset_infos[part.start + i] = envs[i].reset_into(obs[i])
        for info, end in zip(infos, truncated & ~terminated):
            info["TimeLimit.truncated"] = bool(end)
        return infos
