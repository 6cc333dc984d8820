"""PPO training of one run: its folder, logs, checkpoints, evaluations and interruption (continuing a run: gaitlab.resume)."""

from __future__ import annotations

import functools
import importlib.util
import io
import math
import sys
import traceback
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.logger import KVWriter, Logger

import gaitlab
from gaitlab import config as config_module
from gaitlab import curriculum
from gaitlab.callbacks import (Checkpointer, Clock, EpisodeLogger, FollowSamples, PeriodicEvaluation, StatusUpdater,
                               StopFlag, StopOnSignal, TorchSettings)
from gaitlab.errors import ConfigError, Interrupted, RunFailed, first_line
from gaitlab.normalization import ObservationNormalizer, UpdateObservationStatistics
# HalvingRate and KLAdaptiveRate also for the checkpoints that pickled them as gaitlab.train.* (gaitlab.schedules).
from gaitlab.schedules import ActionStdBounds, HalvingRate, KLAdaptiveLearningRate, KLAdaptiveRate, learning_rate  # noqa: F401
from gaitlab.progress import Progress
from gaitlab.rules import ACTIVATIONS, trained_samples
from gaitlab.runs import (COMPLETED, FAILED, INTERRUPTED, RUNNING, CsvLog, RunPaths, checkpoint_path,
                          append_history, checkpoints, command_line, evaluated_checkpoints, create_run_folder,
                          new_run_name, write_atomic, write_status)
from gaitlab.schema import Config

EPISODE_COLUMNS = ["timesteps", "wall_s", "survival_steps", "imitation_nominal", "imitation", "performance",
                   "return", "terminated", "truncated", "termination"]
PROGRESS_COLUMNS = ["time/total_timesteps", "time/iterations", "time/fps", "time/time_elapsed",
                    "rollout/ep_len_mean", "rollout/ep_rew_mean", "train/n_updates", "train/learning_rate",
                    "train/loss", "train/policy_gradient_loss", "train/value_loss", "train/entropy_loss",
                    "train/approx_kl", "train/clip_fraction", "train/clip_range", "train/explained_variance",
                    "train/std"]
CHECKPOINTS_KEPT = 3
TENSORBOARD_FOLDER = "tensorboard"
# torch's fused CPU kernel for Adam: the same update as SB3's default, about 20% faster (docs/performance.md).
ADAM_KERNEL = {"fused": True}


def train(cfg: Config) -> RunPaths:
    """Trains a new run and returns its folder (under `run.root`).

    The env is built before the folder is created, so a config or model problem leaves nothing behind.
    """
    check_can_train(cfg)
    venv = gaitlab.make_vec_env(cfg)
    run = create_run_folder(Path(cfg.run.root), cfg.run.name or run_name(cfg), unique=cfg.run.name is None)
    config_module.save(cfg, run.config)
    write_atomic(run.root / "command.txt", command_line() + "\n")
    append_history(run, "train", timesteps=0)
    model = build_ppo(cfg, venv)
    return learn(cfg, run, model, wall_offset=0.0)


def run_name(cfg: Config) -> str:
    """<style>-<command>-<ablation>[-ppo_<ppo>][-sim_<sim>][-robot_<robot>][-dynamics_<dynamics>]-seed<k>
    [-<key><value>...]-<timestamp>: what the run is; those options only when they are not the defaults,
    then the KEY=VALUE overrides."""
    defaults = config_module.compose([])
    compared = config_module.experiment(cfg, seed=False)
    changed = {key: value for key, value in config_module.overrides_of(cfg).items() if key in compared}
    short = [f"{key.rsplit('.', 1)[-1]}{_short_value(value)}".replace("/", "_").replace(" ", "")
             for key, value in changed.items()]
    options = [f"{group}_{getattr(cfg, group).name}" for group in ("ppo", "sim", "robot", "dynamics")
               if getattr(cfg, group).name != getattr(defaults, group).name]
    return new_run_name([cfg.style.name, cfg.command.name, cfg.ablation.name, *options, f"seed{cfg.train.seed}", *short])


def _short_value(value) -> str:
    """A value as a run name shows it: a range [0.1, 0.18] as 0.1to0.18 (no brackets to quote in a shell)."""
    return "to".join(f"{v:g}" for v in value) if isinstance(value, (list, tuple)) else str(value)


def build_ppo(cfg: Config, venv) -> PPO:
    """SB3 PPO with the config's keyword arguments (the paper's: conf/ppo/paper.yaml)."""
    return PPO("MlpPolicy", venv, learning_rate=learning_rate(cfg), policy_kwargs=policy_kwargs(cfg),
               seed=cfg.train.seed, device=cfg.train.device, verbose=0, **algorithm_settings(cfg))


def algorithm_settings(cfg: Config) -> dict[str, Any]:
    """PPO's settings from the config but for its learning rate, policy and seed: what a loaded checkpoint
    must be given again (SB3's load keeps the saved ones), so that a branch trains with its own."""
    ppo = cfg.ppo
    return dict(n_steps=ppo.n_steps, batch_size=ppo.batch_size, n_epochs=ppo.n_epochs, gamma=ppo.gamma,
                gae_lambda=ppo.gae_lambda, clip_range=ppo.clip_range, ent_coef=ppo.ent_coef, vf_coef=ppo.vf_coef,
                max_grad_norm=ppo.max_grad_norm, target_kl=ppo.target_kl)


def seed_from(cfg: Config, timesteps: int) -> int:
    """The seed of training from `timesteps` samples on: train.seed from the start; for a resume one of
    its own, the same for every resume from there, so that its envs' episodes and the policy's action
    noise do not replay the run's first ones."""
    if not timesteps:
        return cfg.train.seed
    return int(np.random.SeedSequence([cfg.train.seed, timesteps]).generate_state(1)[0]) % 2**31


def policy_kwargs(cfg: Config) -> dict[str, Any]:
    """SB3 policy keyword arguments from the config."""
    kwargs = cfg.ppo.policy_kwargs
    normalizer = dict(features_extractor_class=ObservationNormalizer) if cfg.ppo.normalize_observations else {}
    return dict(
        net_arch=dict(pi=list(kwargs.net_arch.pi), vf=list(kwargs.net_arch.vf)),
        activation_fn=getattr(torch.nn, ACTIVATIONS[kwargs.activation_fn]),
        log_std_init=kwargs.log_std_init,
        optimizer_kwargs=dict(eps=1e-5, **ADAM_KERNEL),  # eps: SB3's default for Adam
        **normalizer,
    )


def save_model(model: PPO, path: Path) -> None:
    """Saves an SB3 model atomically."""
    buffer = io.BytesIO()
    model.save(buffer)
    write_atomic(path, buffer.getvalue())


# --- internals ----------------------------------------------------------------------------------


def learn(cfg: Config, run: RunPaths, model: PPO, wall_offset: float) -> RunPaths:
    episodes = CsvLog(run.episodes, EPISODE_COLUMNS)
    progress_csv = CsvLog(run.progress, PROGRESS_COLUMNS)
    model.set_logger(Logger(folder=str(run.root), output_formats=[ProgressWriter(progress_csv),
                                                                  *_tensorboard_writer(cfg, run)]))
    stop = StopFlag()
    clock = Clock(wall_offset)
    # At once, before the first progress line (a minute later in a log file): what is being trained.
    end = trained_samples(cfg, model.num_timesteps)
    progress = Progress(end, start=model.num_timesteps)  # to the last whole rollout, where PPO stops
    whole = (f" (PPO learns in rollouts of {cfg.ppo.n_steps * cfg.train.n_envs} samples: it stops at most at "
             f"{end})" if end > cfg.train.total_timesteps else "")
    print(f"gaitlab: {'resuming' if model.num_timesteps else 'training'} {run.root} at {model.num_timesteps} of "
          f"{cfg.train.total_timesteps} samples{whole}", file=sys.stderr, flush=True)
    followers = _followers(cfg, progress)
    for follower in followers:
        follower.follow(model.get_env(), model.num_timesteps)
    callbacks = CallbackList([
        EpisodeLogger(episodes, clock, progress),
        # Before the checkpointer and the evaluation: both see the statistics of every rollout learned from.
        *([UpdateObservationStatistics()] if cfg.ppo.normalize_observations else []),
        *([ActionStdBounds(math.exp(cfg.ppo.policy_kwargs.log_std_init), cfg.ppo.std_half_life, cfg.ppo.std_floor)]
          if cfg.ppo.std_half_life or cfg.ppo.std_floor else []),
        *followers,
        # Before the checkpointer: a checkpoint holds the rate adapted to the update before it.
        *([KLAdaptiveLearningRate(cfg.ppo.desired_kl)] if cfg.ppo.desired_kl else []),
        Checkpointer(lambda: _save_checkpoint(run, model, clock), cfg.train.checkpoint_every),
        *([PeriodicEvaluation(cfg, run, clock, progress, stop)] if cfg.train.eval_every else []),
        StatusUpdater(run, clock),
        StopOnSignal(stop),
        TorchSettings(cfg),
    ])
    remaining = cfg.train.total_timesteps - model.num_timesteps
    write_status(run, RUNNING, timesteps=model.num_timesteps, total_timesteps=cfg.train.total_timesteps,
                 wall_s=clock.now())
    try:
        with stop.installed():
            model.learn(remaining, callback=callbacks, reset_num_timesteps=model.num_timesteps == 0,
                        progress_bar=False)
            if stop.signal_name:
                raise KeyboardInterrupt
    except KeyboardInterrupt:
        _save_checkpoint(run, model, clock)
        write_status(run, INTERRUPTED, timesteps=model.num_timesteps, wall_s=clock.now(),
                     signal=stop.signal_name or "SIGINT")
        raise Interrupted(f"interrupted at {model.num_timesteps} samples; checkpoint saved; "
                          f"continue with: gaitlab train resume={run.root}") from None
    except Exception as error:
        write_atomic(run.error_log, traceback.format_exc())
        write_status(run, FAILED, timesteps=model.num_timesteps, wall_s=clock.now(), error=str(error)[:500])
        raise RunFailed(f"training failed ({type(error).__name__}: {first_line(error)}); "
                        f"traceback in {run.error_log}") from None
    finally:
        progress.close()
        episodes.close()
        progress_csv.close()
        model.get_env().close()
    save_model(model, run.model)
    _save_checkpoint(run, model, clock)
    stopped_early = model.num_timesteps < cfg.train.total_timesteps
    write_status(run, COMPLETED, timesteps=model.num_timesteps, wall_s=clock.now(),
                 **({"stopped": f"walked in style in {cfg.train.stop_after_in_style} evaluations in a row"} if stopped_early else {}))
    if cfg.train.eval_episodes:
        from gaitlab.evaluate import evaluate

        evaluate(run.root, episodes=cfg.train.eval_episodes)
    return run


class ProgressWriter(KVWriter):
    """SB3's logger output as append-only rows of progress.csv."""

    def __init__(self, log: CsvLog):
        self.log = log

    def write(self, key_values: dict[str, Any], key_excluded: dict[str, tuple[str, ...]], step: int = 0) -> None:
        self.log.append({key: _plain(value) for key, value in key_values.items()})

    def close(self) -> None:
        pass



def _followers(cfg: Config, progress: Progress) -> list[FollowSamples]:
    """What the training envs follow as the samples grow: the style curriculum, the foot-height ramp and the
    dynamics ramp (the ramps' shares on the progress line until they are whole, rounded down so that a
    share short of whole never reads 100%)."""
    followers = []
    if cfg.ppo.style_curriculum:
        first = config_module.style_option(config_module.CURRICULUM_FIRST_STYLE, cfg.robot.leg_scale)
        start, end = cfg.ppo.style_curriculum
        followers.append(FollowSamples("follow_style", functools.partial(
            curriculum.style_at, first=first, asked=cfg.style, start=start, end=end)))
    for method, span, shown in (("follow_sole_share", cfg.robot.foot_height_ramp, "foot height {}% at the sole"),
                                ("follow_dynamics_strength", cfg.dynamics.ramp, "randomization at {}%")):
        if span:
            followers.append(FollowSamples(method, functools.partial(curriculum.fraction, start=span[0], end=span[1]),
                                           progress, lambda share, shown=shown: shown.format(min(round(share * 100), 99)) if share < 1 else ""))
    return followers


def _plain(value: Any) -> Any:
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def check_can_train(cfg: Config) -> None:
    """What training needs beyond a valid config, checked before anything is created or changed."""
    rollout = cfg.ppo.n_steps * cfg.train.n_envs
    if cfg.ppo.batch_size > rollout:  # SB3 would learn from whole rollouts, with a warning
        raise ConfigError(f"ppo.batch_size={cfg.ppo.batch_size}: must be at most one rollout (ppo.n_steps x "
                          f"train.n_envs = {rollout} samples)")
    if cfg.train.tensorboard and importlib.util.find_spec("tensorboard") is None:
        raise ConfigError("train.tensorboard=true needs the tensorboard package: pip install tensorboard "
                          "(in a checkout: pip install -e '.[tensorboard]')")
    if cfg.train.device.startswith("cuda") and not torch.cuda.is_available():
        raise ConfigError(f"train.device={cfg.train.device}: this torch ({torch.__version__}) sees no CUDA device; "
                          "use train.device=cpu (the default)")
    try:
        torch.empty(0, device=cfg.train.device)
    except (RuntimeError, AssertionError) as error:  # not a device name, or one this torch cannot use
        raise ConfigError(f"train.device={cfg.train.device}: not a device this torch can use ({first_line(error)}); "
                          "use train.device=cpu (the default)") from None


def _tensorboard_writer(cfg: Config, run: RunPaths) -> list:
    """SB3's TensorBoard writer into RUN/tensorboard where `train.tensorboard` asks for it."""
    if not cfg.train.tensorboard:
        return []
    from stable_baselines3.common.logger import TensorBoardOutputFormat

    return [TensorBoardOutputFormat(str(run.root / TENSORBOARD_FOLDER))]


def _save_checkpoint(run: RunPaths, model: PPO, clock: Clock) -> None:
    timesteps = model.num_timesteps
    save_model(model, checkpoint_path(run, timesteps))
    evaluated = evaluated_checkpoints(run)
    for _, old in checkpoints(run)[:-CHECKPOINTS_KEPT]:
        if old.name not in evaluated:
            old.unlink(missing_ok=True)
    write_status(run, RUNNING, timesteps=timesteps, wall_s=clock.now(), checkpoint_wall_s=clock.now(),
                 checkpoint_timesteps=timesteps)
