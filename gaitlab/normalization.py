"""Observation normalization that lives inside the policy, so every saved model carries it.

The running statistics are buffers of the policy's features extractor: checkpoints, model.zip
and shipped policies hold them, and `predict` on raw observations applies them, so evaluation,
rendering, resumption and `gaitlab.load_policy` need nothing beside the model file. They are
updated between PPO updates only (`UpdateObservationStatistics`), never during a rollout or an
update, so each update sees the same normalization as the rollout it learns from.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

CLIP = 10.0  # normalized observations are clipped to ±CLIP standard deviations, as SB3's VecNormalize
EPSILON = 1e-8


class ObservationNormalizer(BaseFeaturesExtractor):
    """(obs − running mean) / running std, clipped to ±CLIP; mean 0 and variance 1 before the first
    update of its statistics (so then only the clip acts)."""

    def __init__(self, observation_space: gym.spaces.Box):
        size = int(np.prod(observation_space.shape))
        super().__init__(observation_space, features_dim=size)
        self.register_buffer("mean", torch.zeros(size, dtype=torch.float64))
        self.register_buffer("var", torch.ones(size, dtype=torch.float64))
        self.register_buffer("count", torch.zeros((), dtype=torch.float64))

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        flat = observations.flatten(1)
        scale = torch.sqrt(self.var + EPSILON).to(flat.dtype)
        return torch.clamp((flat - self.mean.to(flat.dtype)) / scale, -CLIP, CLIP)

    @torch.no_grad()
    def update(self, batch: np.ndarray) -> None:
        """Merges a batch of observations into the statistics (Chan et al.'s parallel variance)."""
        batch = torch.as_tensor(batch.reshape(len(batch), -1), dtype=torch.float64, device=self.mean.device)
        n = float(len(batch))
        if n == 0:
            return
        batch_mean, batch_var = batch.mean(0), batch.var(0, unbiased=False)
        if self.count == 0:
            self.mean.copy_(batch_mean)
            self.var.copy_(batch_var)
            self.count.fill_(n)
            return
        total = self.count + n
        delta = batch_mean - self.mean
        self.mean.add_(delta * n / total)
        self.var.copy_((self.var * self.count + batch_var * n + delta**2 * self.count * n / total) / total)
        self.count.copy_(total)


class UpdateObservationStatistics(BaseCallback):
    """After each PPO update, folds the observations of the rollout it learned from into the statistics.

    SB3 empties the rollout buffer before `_on_rollout_start`, so the rollout's observations are
    copied when it ends and merged when the next one starts, after the update.
    """

    def __init__(self):
        super().__init__()
        self._pending: np.ndarray | None = None

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        buffer = self.model.rollout_buffer
        self._pending = buffer.observations.reshape(-1, *buffer.obs_shape).copy()

    def _on_rollout_start(self) -> None:
        self._merge()

    def _on_training_end(self) -> None:
        # The final model then holds what the next rollout start would have merged, so that a resume
        # from it (with a raised budget) goes on as an uninterrupted run would.
        self._merge()

    def _merge(self) -> None:
        if self._pending is not None:
            self.model.policy.features_extractor.update(self._pending)
            self._pending = None
