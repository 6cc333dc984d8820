"""The step-size schedules of training: the learning rate (constant, halving, or adapted to each
update's KL) and the ceiling and floor of the action std.

The rates are SB3 schedules, pickled into checkpoints by their module path: checkpoints saved before
this module existed name gaitlab.train.HalvingRate, gaitlab.train.KLAdaptiveRate and
gaitlab.callbacks.KLAdaptiveRate, which those modules keep importable.
"""

from __future__ import annotations

import math

import torch
from stable_baselines3.common.callbacks import BaseCallback

from gaitlab.schema import Config


def learning_rate(cfg: Config) -> "float | KLAdaptiveRate | HalvingRate":
    """The paper's constant rate; one that follows each update's KL when `ppo.desired_kl` is set; one
    that halves every `ppo.learning_rate_half_life` samples when that is set."""
    ppo = cfg.ppo
    if ppo.desired_kl:
        return KLAdaptiveRate(ppo.learning_rate)
    if ppo.learning_rate_half_life:
        return HalvingRate(ppo.learning_rate, ppo.learning_rate_half_life, cfg.train.total_timesteps)
    return ppo.learning_rate


class HalvingRate:
    """A learning rate that halves every `half_life` samples, as an SB3 schedule.

    SB3 passes the share of training still to go, 1 - samples / total_timesteps, so the samples so
    far follow from the run's total; a resume builds it anew from the config's total.
    """

    def __init__(self, initial: float, half_life: int, total_timesteps: int):
        self.initial, self.half_life, self.total_timesteps = initial, half_life, total_timesteps

    def __call__(self, progress_remaining: float) -> float:
        samples = (1.0 - progress_remaining) * self.total_timesteps
        return self.initial * 0.5 ** (samples / self.half_life)


class KLAdaptiveRate:
    """A learning rate (an SB3 schedule) that `KLAdaptiveLearningRate` changes between updates.

    It is the model's `learning_rate`, so checkpoints keep its current value.
    """

    def __init__(self, value: float):
        self.value = value

    def __call__(self, progress_remaining: float) -> float:
        return self.value


class KLAdaptiveLearningRate(BaseCallback):
    """rsl_rl's KL-adaptive step size, applied once per update (`ppo.desired_kl`, off in the paper).

    After each update, the learning rate shrinks by 1.5x when the update's mean approx_kl exceeded
    twice `desired_kl` and grows by 1.5x when it stayed under half of it, within [1e-5, 1e-2].
    """

    FACTOR, BOUNDS = 1.5, (1e-5, 1e-2)

    def __init__(self, desired_kl: float):
        super().__init__()
        self.desired_kl = desired_kl

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        kl = self.model.logger.name_to_value.get("train/approx_kl")
        rate = self.model.learning_rate
        if kl is None or not isinstance(rate, KLAdaptiveRate):
            return
        if kl > 2 * self.desired_kl:
            rate.value = max(self.BOUNDS[0], rate.value / self.FACTOR)
        elif kl < self.desired_kl / 2:
            rate.value = min(self.BOUNDS[1], rate.value * self.FACTOR)


class ActionStdBounds(BaseCallback):
    """Keeps the policy's action std within bounds after each update (`ppo.std_half_life`, `ppo.std_floor`).

    The ceiling starts at the initial std, exp(log_std_init), and halves every `half_life` samples;
    the floor stays. Early on a wide std explores into the reference's gait, later a narrow one lets
    the gait settle: a learned std left to itself falls by only ~0.1 per million samples here
    (docs/research/recipe.md, "The first screening"). Applied before each rollout, so a rollout and
    the update that learns from it see the same std.
    """

    def __init__(self, initial_std: float, half_life: int | None, floor: float | None):
        super().__init__()
        self.initial_std, self.half_life, self.floor = initial_std, half_life, floor

    def ceiling(self, samples: int) -> float:
        return math.inf if self.half_life is None else self.initial_std * 0.5 ** (samples / self.half_life)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        self._bound()

    def _on_training_end(self) -> None:
        self._bound()  # the saved model, too, within its bounds

    def _bound(self) -> None:
        low = math.log(self.floor) if self.floor else -math.inf
        high = max(low, math.log(self.ceiling(self.num_timesteps)))
        with torch.no_grad():
            self.model.policy.log_std.clamp_(low, high)
