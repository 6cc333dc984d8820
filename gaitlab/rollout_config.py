"""The config of a trained policy's rollouts (gaitlab eval, --grid, render, the robustness report and
the evaluations during training): which overrides they take, and what they always run on."""

from __future__ import annotations

import dataclasses

from gaitlab.config import override_key
from gaitlab.curriculum import FOLLOWED_SPANS
from gaitlab.errors import ConfigError
from gaitlab.schema import Config

# Sections that a rollout does not read (but train.device: where the policy runs).
TRAINING_ONLY_SECTIONS = ("ppo", "train", "run")
# Keys of the other sections that only the training envs follow, as the samples grow.
TRAINING_ONLY_KEYS = tuple(key for key in FOLLOWED_SPANS if key.split(".")[0] not in TRAINING_ONLY_SECTIONS)


def check_overrides(overrides: list[str] | tuple[str, ...]) -> None:
    """Refuses an override of a rollout that would change nothing in it, rather than recording it as if
    it had."""
    for override in overrides:
        key = override_key(override)
        if (key.split(".")[0] in TRAINING_ONLY_SECTIONS and key != "train.device") or key in TRAINING_ONLY_KEYS:
            used = ", ".join(f.name for f in dataclasses.fields(Config) if f.name not in TRAINING_ONLY_SECTIONS)
            raise ConfigError(f"{override}: a training setting, which a trained policy's rollouts do not use; "
                              f"evaluate with overrides of {used} (but {', '.join(TRAINING_ONLY_KEYS)}), "
                              "or train.device")


def as_deployed(overrides: list[str] | tuple[str, ...]) -> list[str]:
    """The overrides of a trained run's rollouts: on the nominal model unless they choose a `dynamics=`
    option (a `dynamics.KEY=VALUE` changes the nominal model), and with no foot-height ramp. A rollout's
    env measures h_foot where `robot.foot_height_at` says whatever the config's ramp (only training
    follows it); the null keeps the rollout's recorded config true to that, and valid where an override
    moves `robot.foot_height_at` off the sole."""
    chosen = any(override_key(override) == "dynamics" for override in overrides)
    return [*([] if chosen else ["dynamics=nominal"]), "robot.foot_height_ramp=null", *overrides]
