"""PPO training of one run: run folder, logs, checkpoints, interruption and resumption."""

from __future__ import annotations

import importlib.util
import io
import math
import sys
import traceback
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.logger import KVWriter, Logger

import gaitlab
from gaitlab import config as config_module
from gaitlab.callbacks import (Checkpointer, Clock, EpisodeLogger, PeriodicEvaluation, StatusUpdater, StopFlag,
                               StopOnSignal, StyleCurriculum, TorchSettings, best_timesteps)
from gaitlab.config import override_key
from gaitlab.errors import ConfigError, Interrupted, RunFailed, RunFolderError, first_line
from gaitlab.normalization import ObservationNormalizer, UpdateObservationStatistics
# HalvingRate and KLAdaptiveRate also for the checkpoints that pickled them as gaitlab.train.* (gaitlab.schedules).
from gaitlab.schedules import ActionStdBounds, HalvingRate, KLAdaptiveLearningRate, KLAdaptiveRate, learning_rate  # noqa: F401
from gaitlab.progress import Progress
from gaitlab.runs import (COMPLETED, FAILED, INTERRUPTED, RUNNING, CsvLog, RunPaths, checkpoint_path,
                          append_history, checkpoint_timesteps, checkpoints, command_line, evaluated_checkpoints, being_trained, create_run_folder,
                          new_run_name, open_run, read_csv, read_status, truncate_csv, write_atomic, write_status)
from gaitlab.schema import GROUPS, Config

EPISODE_COLUMNS = ["timesteps", "wall_s", "survival_steps", "imitation_nominal", "imitation", "performance",
                   "return", "terminated", "truncated", "termination"]
PROGRESS_COLUMNS = ["time/total_timesteps", "time/iterations", "time/fps", "time/time_elapsed",
                    "rollout/ep_len_mean", "rollout/ep_rew_mean", "train/n_updates", "train/learning_rate",
                    "train/loss", "train/policy_gradient_loss", "train/value_loss", "train/entropy_loss",
                    "train/approx_kl", "train/clip_fraction", "train/clip_range", "train/explained_variance",
                    "train/std"]
CHECKPOINTS_KEPT = 3
TENSORBOARD_FOLDER = "tensorboard"
ACTIVATION_MODULES = {"relu": torch.nn.ReLU, "tanh": torch.nn.Tanh, "elu": torch.nn.ELU}  # gaitlab.rules.ACTIVATIONS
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
    return _learn(cfg, run, model, wall_offset=0.0)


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


def resume(path: Path | str, overrides: list[str] | tuple[str, ...] = ()) -> RunPaths:
    """Continues a run from its newest readable checkpoint to its total timesteps.

    Rows logged after that checkpoint are dropped first, so the logs hold each sample once.
    `overrides` (key=value) may change e.g. train.total_timesteps. A run stopped (by a signal or a
    crash) after its last sample but before it was marked completed is completed: its final model,
    evaluation and status, with nothing more trained.
    """
    run = open_run(path)
    _check_resume_groups(run, overrides)
    before = config_module.load(run.config)
    cfg = config_module.load(run.config, overrides, within_ranges=False)
    changed = config_module.changed_keys(before, cfg)
    _check_resume_changes(run, changed, overrides)
    check_can_train(cfg)
    status = read_status(run)
    if not status and run.status.is_file():
        raise RunFolderError(f"{run.status}: unreadable, so whether the run is complete is unknown and nothing was "
                             "changed; if it is not complete, delete that file and resume again")
    if being_trained(run):
        raise RunFolderError(f"{run.root} is still being trained by process {status['pid']}")
    venv = gaitlab.make_vec_env(cfg)
    try:
        model, timesteps, unreadable = _load_latest_checkpoint(run, cfg, venv)
        _check_can_go_on(run, status, timesteps, before, cfg, changed)
    except BaseException:
        venv.close()
        raise
    # Only now that the resume will happen is anything in the run changed.
    for path in unreadable:  # set aside (kept, renamed) so that pruning keeps the new checkpoints
        path.rename(path.with_name(path.name + ".unreadable"))
    discarded_best = _discard_later_best(run, timesteps)
    append_history(run, "resume", timesteps=timesteps, changed=changed,
                   **({"set_aside": [f"{p.name}.unreadable" for p in unreadable]} if unreadable else {}),
                   **({"best_set_aside": discarded_best} if discarded_best else {}))
    if changed:
        config_module.save(cfg, run.config)
    wall_offset = _wall_s_at(run, timesteps, status)
    truncate_csv(run.episodes, "timesteps", timesteps)
    truncate_csv(run.progress, "time/total_timesteps", timesteps)
    truncate_csv(run.eval_csv, "timesteps", timesteps)
    return _learn(cfg, run, model, wall_offset)


def _check_can_go_on(run: RunPaths, status: dict, timesteps: int, before: Config, cfg: Config, changed: dict) -> None:
    """Refuses a resume from `timesteps` (the newest readable checkpoint) that cannot continue the run:
    a budget lowered below its samples; a completed run at its budget; a completed run whose end no
    readable checkpoint holds (a finished run as the repository keeps it, or its final checkpoint
    torn: resuming would drop its logs after that checkpoint and replace its model); and one that its
    stopping rule ended, unless the rule is lifted or raised. A run stopped after its last sample,
    before it was marked completed, goes on (to be completed)."""
    complete, ended = status.get("state") == COMPLETED, int(status.get("timesteps", 0))
    if timesteps == 0 and not complete and _training_to_lose(run, status):
        raise RunFolderError(f"{run.root} keeps no checkpoint to continue from (a shipped policy, or a run as the "
                             "repository keeps it), and resuming would train it from scratch over its logs; "
                             "nothing was changed")
    if timesteps >= cfg.train.total_timesteps and (complete or "train.total_timesteps" in changed):
        done = "is complete" if complete else "has more samples than that"
        raise RunFolderError(f"{run.root} {done}, with {timesteps} of train.total_timesteps="
                             f"{cfg.train.total_timesteps}; raise train.total_timesteps to continue it")
    if complete and timesteps < ended:
        how = (f"its newest readable checkpoint is at {timesteps}: resuming would drop the samples after it; "
               f"start a new run from that checkpoint instead: gaitlab train resume={checkpoint_path(run, timesteps)}"
               if timesteps else "it keeps no readable checkpoint to continue from (its policy is in best/)")
        raise RunFolderError(f"{run.root} is complete at {ended} samples and {how}")
    rule, asked = before.train.stop_after_in_style, cfg.train.stop_after_in_style
    if complete and status.get("stopped") and not (asked is None or (rule is not None and asked > rule)):
        raise RunFolderError(f"{run.root} is complete: {status['stopped']}, at {ended} samples; to train it on, "
                             f"add train.stop_after_in_style=null (or a K above {rule})")


def branch(checkpoint: Path | str, overrides: list[str] | tuple[str, ...] = ()) -> RunPaths:
    """Starts a new run from another run's checkpoint, with `overrides`, and trains it on like `resume`.

    The new run (`run.name`, default "<source>-from-<timesteps>", under `run.root`) starts with the
    source's config and the overrides, the source's logs up to the checkpoint and a copy of the
    checkpoint, so its curves hold the whole history. The source run is only read.
    """
    checkpoint = Path(checkpoint)
    timesteps = checkpoint_timesteps(checkpoint)
    if timesteps is not None and checkpoint.parent.name == "checkpoints" and not checkpoint.is_file():
        raise RunFolderError(f"{checkpoint}: no such checkpoint")
    if timesteps is None or not checkpoint.is_file() or checkpoint.parent.name != "checkpoints":
        raise RunFolderError(f"{checkpoint}: not a checkpoint (RUN/checkpoints/step_<timesteps>.zip)")
    source = open_run(checkpoint.parent.parent)
    source_name = config_module.load(source.config).run.name
    # A new experiment: it may change a config group (style=...) and widen a range.
    cfg = config_module.load(source.config, overrides, allow_groups=True, within_ranges=False)
    if cfg.run.name == source_name:
        cfg.run.name = f"{source.root.name}-from-{timesteps}"
    if timesteps >= cfg.train.total_timesteps:
        raise RunFolderError(f"{checkpoint}: already has {timesteps} of train.total_timesteps="
                             f"{cfg.train.total_timesteps}; give the branch a larger train.total_timesteps")
    check_can_train(cfg)
    run = create_run_folder(Path(cfg.run.root), cfg.run.name)
    config_module.save(cfg, run.config)
    write_atomic(run.root / "command.txt", command_line() + "\n")
    append_history(run, "branch", timesteps=timesteps, branched_from=str(checkpoint),
                   changed=config_module.changed_keys(config_module.load(source.config), cfg))
    # eval.csv stays behind: its evaluations (and their walking streak) belong to the source's config.
    for log, column in ((run.episodes, "timesteps"), (run.progress, "time/total_timesteps")):
        source_log = source.root / log.name
        if source_log.is_file():
            write_atomic(log, source_log.read_bytes())
            truncate_csv(log, column, timesteps)
    run.checkpoints.mkdir()
    write_atomic(checkpoint_path(run, timesteps), checkpoint.read_bytes())
    episodes = read_csv(run.episodes) if run.episodes.is_file() else pd.DataFrame()
    wall_s = float(episodes["wall_s"].max()) if len(episodes) else 0.0  # the source's clock at the checkpoint
    write_status(run, INTERRUPTED, timesteps=timesteps, total_timesteps=cfg.train.total_timesteps, wall_s=wall_s,
                 checkpoint_wall_s=wall_s, checkpoint_timesteps=timesteps, branched_from=str(checkpoint))
    return resume(run.root)


def build_ppo(cfg: Config, venv) -> PPO:
    """SB3 PPO with the config's keyword arguments (the paper's: conf/ppo/paper.yaml)."""
    ppo = cfg.ppo
    return PPO(
        "MlpPolicy",
        venv,
        n_steps=ppo.n_steps,
        batch_size=ppo.batch_size,
        n_epochs=ppo.n_epochs,
        learning_rate=learning_rate(cfg),
        gamma=ppo.gamma,
        gae_lambda=ppo.gae_lambda,
        clip_range=ppo.clip_range,
        ent_coef=ppo.ent_coef,
        vf_coef=ppo.vf_coef,
        max_grad_norm=ppo.max_grad_norm,
        target_kl=ppo.target_kl,
        policy_kwargs=policy_kwargs(cfg),
        seed=cfg.train.seed,
        device=cfg.train.device,
        verbose=0,
    )


def policy_kwargs(cfg: Config) -> dict[str, Any]:
    """SB3 policy keyword arguments from the config."""
    kwargs = cfg.ppo.policy_kwargs
    normalizer = dict(features_extractor_class=ObservationNormalizer) if cfg.ppo.normalize_observations else {}
    return dict(
        net_arch=dict(pi=list(kwargs.net_arch.pi), vf=list(kwargs.net_arch.vf)),
        activation_fn=ACTIVATION_MODULES[kwargs.activation_fn],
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


def _learn(cfg: Config, run: RunPaths, model: PPO, wall_offset: float) -> RunPaths:
    episodes = CsvLog(run.episodes, EPISODE_COLUMNS)
    progress_csv = CsvLog(run.progress, PROGRESS_COLUMNS)
    model.set_logger(Logger(folder=str(run.root), output_formats=[ProgressWriter(progress_csv),
                                                                  *_tensorboard_writer(cfg, run)]))
    stop = StopFlag()
    clock = Clock(wall_offset)
    progress = Progress(cfg.train.total_timesteps, start=model.num_timesteps)
    # At once, before the first progress line (a minute later in a log file): what is being trained.
    end = config_module.trained_samples(cfg, model.num_timesteps)
    whole = (f" (PPO learns in rollouts of {cfg.ppo.n_steps * cfg.train.n_envs} samples: it stops at most at "
             f"{end})" if end > cfg.train.total_timesteps else "")
    print(f"gaitlab: {'resuming' if model.num_timesteps else 'training'} {run.root} at {model.num_timesteps} of "
          f"{cfg.train.total_timesteps} samples{whole}", file=sys.stderr, flush=True)
    callbacks = CallbackList([
        EpisodeLogger(episodes, clock, progress),
        # Before the checkpointer and the evaluation: both see the statistics of every rollout learned from.
        *([UpdateObservationStatistics()] if cfg.ppo.normalize_observations else []),
        *([ActionStdBounds(math.exp(cfg.ppo.policy_kwargs.log_std_init), cfg.ppo.std_half_life, cfg.ppo.std_floor)]
          if cfg.ppo.std_half_life or cfg.ppo.std_floor else []),
        *([StyleCurriculum(config_module.style_option(config_module.CURRICULUM_FIRST_STYLE, cfg.robot.leg_scale),
                           cfg.style, *cfg.ppo.style_curriculum)] if cfg.ppo.style_curriculum else []),
        Checkpointer(lambda: _save_checkpoint(run, model, clock), cfg.train.checkpoint_every),
        *([PeriodicEvaluation(cfg, run, clock, progress, stop)] if cfg.train.eval_every else []),
        StatusUpdater(run, clock),
        StopOnSignal(stop),
        TorchSettings(cfg),
        *([KLAdaptiveLearningRate(cfg.ppo.desired_kl)] if cfg.ppo.desired_kl else []),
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


def _plain(value: Any) -> Any:
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def check_can_train(cfg: Config) -> None:
    """What training needs beyond a valid config, checked before anything is created or changed."""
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


def _training_to_lose(run: RunPaths, status: dict) -> bool:
    """Whether a run without a checkpoint holds training that starting over would replace: one that had
    checkpoints (its status names one; the repository keeps none), or a model or logs and no status (a
    shipped policy, a copied run). A run stopped before its first checkpoint has neither and starts over."""
    if status.get("checkpoint_timesteps"):
        return True
    if run.status.is_file():
        return False
    logged = any(path.is_file() and len(read_csv(path)) for path in (run.episodes, run.eval_csv))
    return logged or run.model.is_file() or run.best_model.is_file()


def _load_latest_checkpoint(run: RunPaths, cfg: Config, venv) -> tuple[PPO, int, list[Path]]:
    """The newest checkpoint that loads, its samples and the newer ones that did not load; a fresh
    model only for a run that has no checkpoint. Changes nothing in the run.

    Raises:
        RunFolderError: the run has checkpoints and none loads.
    """
    found = checkpoints(run)
    if not found:
        return build_ppo(cfg, venv), 0, []
    errors = []
    for timesteps, path in reversed(found):
        try:
            model = PPO.load(path, env=venv, device=cfg.train.device)
        except Exception as error:  # a torn or foreign file: fall back to the one before
            errors.append(f"{path.name}: {type(error).__name__}: {first_line(error)}")
            print(f"gaitlab: skipping unreadable checkpoint {path} ({type(error).__name__})", file=sys.stderr)
            continue
        # Loading restores the saved param groups; the kernel is ours to choose, not saved state.
        for group in model.policy.optimizer.param_groups:
            group.update(ADAM_KERNEL)
        # The config decides the rate (a resume may switch ppo.desired_kl on or off); an adapted
        # rate that the config still asks for keeps its current value.
        if not (cfg.ppo.desired_kl and isinstance(model.learning_rate, KLAdaptiveRate)):
            model.learning_rate = learning_rate(cfg)
            model._setup_lr_schedule()
        return model, timesteps, [newer_path for newer, newer_path in found if newer > timesteps]
    raise RunFolderError(f"{run.root}: none of its {len(found)} checkpoints loads, so nothing was changed "
                         f"(first error: {errors[0]})")


def _discard_later_best(run: RunPaths, timesteps: int) -> str | None:
    """Sets best/ aside (renamed, kept) when it came from after the checkpoint a resume goes on from:
    that part of the run is trained again, and its evaluations are dropped from eval.csv."""
    kept = best_timesteps(run)
    if kept is None or kept <= timesteps:
        return None
    aside = run.best.with_name(f"best.from-{kept}.set-aside")
    run.best.rename(aside)
    return aside.name


def _wall_s_at(run: RunPaths, timesteps: int, status: dict) -> float:
    """Training seconds when the checkpoint at `timesteps` was saved (the clock goes on from there)."""
    if not timesteps:
        return 0.0
    if status.get("checkpoint_timesteps") == timesteps:
        return float(status.get("checkpoint_wall_s", 0.0))
    episodes = read_csv(run.episodes) if run.episodes.is_file() else pd.DataFrame()
    earlier = episodes[episodes["timesteps"] <= timesteps] if len(episodes) else episodes
    return float(earlier["wall_s"].max()) if len(earlier) else 0.0


def _save_checkpoint(run: RunPaths, model: PPO, clock: Clock) -> None:
    timesteps = model.num_timesteps
    save_model(model, checkpoint_path(run, timesteps))
    evaluated = evaluated_checkpoints(run)
    for _, old in checkpoints(run)[:-CHECKPOINTS_KEPT]:
        if old.name not in evaluated:
            old.unlink(missing_ok=True)
    write_status(run, RUNNING, timesteps=timesteps, wall_s=clock.now(), checkpoint_wall_s=clock.now(),
                 checkpoint_timesteps=timesteps)


def _check_resume_groups(run: RunPaths, overrides) -> None:
    """A resume keeps the run's config groups; changing one (style=...) is a branch."""
    groups = [o for o in overrides if override_key(o) in GROUPS]
    if groups:
        raise ConfigError(f"{groups[0]}: a resume continues the same experiment and keeps its config groups; "
                          f"to change one, branch a new run: {_branch_command(run, overrides)}")


def _check_resume_changes(run: RunPaths, changed: dict, overrides) -> None:
    """A resume continues the same experiment: it may change only EXPERIMENT_NEUTRAL_KEYS."""
    refused = [key for key in changed if key not in config_module.EXPERIMENT_NEUTRAL_KEYS]
    if refused:
        raise ConfigError(f"{refused[0]}: a resume continues the same experiment and may change only "
                          f"{', '.join(k.split('.', 1)[1] for k in config_module.EXPERIMENT_NEUTRAL_KEYS)} (train.*); "
                          f"to change it, branch a new run: {_branch_command(run, overrides)}")


def _branch_command(run: RunPaths, overrides) -> str:
    """The command that branches a new run from `run`'s newest checkpoint with `overrides`."""
    found = checkpoints(run)
    start = found[-1][1] if found else f"{run.root}/checkpoints/step_<N>.zip (it has no checkpoint yet)"
    return " ".join(["gaitlab train", f"resume={start}", *overrides])
