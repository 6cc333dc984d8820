"""PPO training of one run: run folder, logs, checkpoints, interruption and resumption."""

from __future__ import annotations

import io
import signal
import sys
import time
import traceback
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pandas as pd
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import KVWriter, Logger

import gaitlab
from gaitlab import config as config_module
from gaitlab.config import Config, PPOConfig
from gaitlab.errors import GaitlabError, RunFolderError
from gaitlab.progress import Progress
from gaitlab.runs import (COMPLETED, FAILED, INTERRUPTED, RUNNING, CsvLog, RunPaths, command_line,
                          being_trained, create_run_folder, new_run_name, open_run, read_csv, read_status,
                          truncate_csv, write_atomic, write_status)

EPISODE_COLUMNS = ["timesteps", "wall_s", "survival_steps", "imitation_nominal", "imitation", "performance",
                   "return", "terminated", "truncated", "termination"]
PROGRESS_COLUMNS = ["time/total_timesteps", "time/iterations", "time/fps", "time/time_elapsed",
                    "rollout/ep_len_mean", "rollout/ep_rew_mean", "train/n_updates", "train/learning_rate",
                    "train/loss", "train/policy_gradient_loss", "train/value_loss", "train/entropy_loss",
                    "train/approx_kl", "train/clip_fraction", "train/clip_range", "train/explained_variance",
                    "train/std"]
CHECKPOINTS_KEPT = 3
ACTIVATIONS = {"relu": torch.nn.ReLU, "tanh": torch.nn.Tanh, "elu": torch.nn.ELU}
# torch's fused CPU kernel for Adam: the same update as SB3's default, about 20% faster (docs/performance.md).
ADAM_KERNEL = {"fused": True}


class Interrupted(GaitlabError):
    """Training stopped on SIGINT/SIGTERM after saving a checkpoint."""


class RunFailed(GaitlabError):
    """Training raised; the traceback is in the run's error.log."""


def train(cfg: Config) -> RunPaths:
    """Trains a new run and returns its folder (under `run.root`).

    The env is built before the folder is created, so a config or model problem leaves nothing behind.
    """
    venv = gaitlab.make_vec_env(cfg)
    name = cfg.run.name or new_run_name([cfg.style.name, cfg.command.name, cfg.ablation.name, *_non_default_sim(cfg)])
    run = create_run_folder(Path(cfg.run.root), name)
    config_module.save(cfg, run.config)
    write_atomic(run.root / "command.txt", command_line() + "\n")
    model = build_ppo(cfg, venv)
    return _learn(cfg, run, model, wall_offset=0.0)


def resume(path: Path | str, overrides: list[str] | tuple[str, ...] = ()) -> RunPaths:
    """Continues a run from its newest readable checkpoint to its total timesteps.

    Rows logged after that checkpoint are dropped first, so the logs hold each sample once.
    `overrides` (key=value) may change e.g. train.total_timesteps.
    """
    run = open_run(path)
    cfg = config_module.load(run.config, overrides)
    status = read_status(run)
    if being_trained(run):
        raise RunFolderError(f"{run.root} is still being trained by process {status['pid']}")
    venv = gaitlab.make_vec_env(cfg)
    model, timesteps = _load_latest_checkpoint(run, cfg, venv)
    if timesteps >= cfg.train.total_timesteps:
        raise RunFolderError(f"{run.root} already has {timesteps} of train.total_timesteps={cfg.train.total_timesteps}; "
                             "raise train.total_timesteps to continue it")
    if overrides:
        config_module.save(cfg, run.config)
    truncate_csv(run.episodes, "timesteps", timesteps)
    truncate_csv(run.progress, "time/total_timesteps", timesteps)
    wall_offset = float(status.get("checkpoint_wall_s", 0.0)) if timesteps else 0.0
    return _learn(cfg, run, model, wall_offset)


def branch(checkpoint: Path | str, overrides: list[str] | tuple[str, ...] = ()) -> RunPaths:
    """Starts a new run from another run's checkpoint, with `overrides`, and trains it on like `resume`.

    The new run (`run.name`, default "<source>-from-<timesteps>", under `run.root`) starts with the
    source's config and the overrides, the source's logs up to the checkpoint and a copy of the
    checkpoint, so its curves hold the whole history. The source run is only read.
    """
    checkpoint = Path(checkpoint)
    timesteps = checkpoint_timesteps(checkpoint)
    if timesteps is None or not checkpoint.is_file() or checkpoint.parent.name != "checkpoints":
        raise RunFolderError(f"{checkpoint}: not a checkpoint (RUN/checkpoints/step_<timesteps>.zip)")
    source = open_run(checkpoint.parent.parent)
    source_name = config_module.load(source.config).run.name
    cfg = config_module.load(source.config, overrides)
    if cfg.run.name == source_name:
        cfg.run.name = f"{source.root.name}-from-{timesteps}"
    run = create_run_folder(Path(cfg.run.root), cfg.run.name)
    config_module.save(cfg, run.config)
    write_atomic(run.root / "command.txt", command_line() + "\n")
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
        learning_rate=learning_rate(ppo),
        gamma=ppo.gamma,
        gae_lambda=ppo.gae_lambda,
        clip_range=ppo.clip_range,
        ent_coef=ppo.ent_coef,
        vf_coef=ppo.vf_coef,
        max_grad_norm=ppo.max_grad_norm,
        policy_kwargs=policy_kwargs(cfg),
        seed=cfg.train.seed,
        device=cfg.train.device,
        verbose=0,
    )


def policy_kwargs(cfg: Config) -> dict[str, Any]:
    """SB3 policy keyword arguments from the config."""
    kwargs = cfg.ppo.policy_kwargs
    return dict(
        net_arch=dict(pi=list(kwargs.net_arch.pi), vf=list(kwargs.net_arch.vf)),
        activation_fn=ACTIVATIONS[kwargs.activation_fn],
        log_std_init=kwargs.log_std_init,
        optimizer_kwargs=dict(eps=1e-5, **ADAM_KERNEL),  # eps: SB3's default for Adam
    )


def save_model(model: PPO, path: Path) -> None:
    """Saves an SB3 model atomically."""
    buffer = io.BytesIO()
    model.save(buffer)
    write_atomic(path, buffer.getvalue())


def checkpoint_path(run: RunPaths, timesteps: int) -> Path:
    return run.checkpoints / f"step_{timesteps:012d}.zip"


def checkpoint_timesteps(path: Path) -> int | None:
    """The samples in a checkpoint's file name (step_<timesteps>.zip); None for another name."""
    prefix, _, digits = path.stem.partition("_")
    return int(digits) if prefix == "step" and digits.isdigit() else None


def checkpoints(run: RunPaths) -> list[tuple[int, Path]]:
    """(timesteps, path) of a run's checkpoints, oldest first."""
    found = ((checkpoint_timesteps(path), path) for path in run.checkpoints.glob("step_*.zip"))
    return sorted((timesteps, path) for timesteps, path in found if timesteps is not None)


# --- internals ----------------------------------------------------------------------------------


def _learn(cfg: Config, run: RunPaths, model: PPO, wall_offset: float) -> RunPaths:
    episodes = CsvLog(run.episodes, EPISODE_COLUMNS)
    progress_csv = CsvLog(run.progress, PROGRESS_COLUMNS)
    model.set_logger(Logger(folder=str(run.root), output_formats=[_ProgressWriter(progress_csv)]))
    stop = _StopFlag()
    clock = _Clock(wall_offset)
    progress = Progress(cfg.train.total_timesteps, start=model.num_timesteps)
    callbacks = CallbackList([
        _EpisodeLogger(episodes, clock, progress),
        _Checkpointer(run, cfg.train.checkpoint_every, clock),
        _StopOnSignal(stop),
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
        raise RunFailed(f"training failed ({type(error).__name__}: {str(error).splitlines()[0] if str(error) else ''}); "
                        f"traceback in {run.error_log}") from None
    finally:
        progress.close()
        episodes.close()
        progress_csv.close()
        model.get_env().close()
    save_model(model, run.model)
    _save_checkpoint(run, model, clock)
    write_status(run, COMPLETED, timesteps=model.num_timesteps, wall_s=clock.now())
    if cfg.train.eval_episodes:
        from gaitlab.evaluate import evaluate

        evaluate(run.root, episodes=cfg.train.eval_episodes)
    return run


def _load_latest_checkpoint(run: RunPaths, cfg: Config, venv) -> tuple[PPO, int]:
    for timesteps, path in reversed(checkpoints(run)):
        try:
            model = PPO.load(path, env=venv, device=cfg.train.device)
            # Loading restores the saved param groups; the kernel is ours to choose, not saved state.
            for group in model.policy.optimizer.param_groups:
                group.update(ADAM_KERNEL)
            # The config decides the rate (a resume may switch ppo.desired_kl on or off); an adapted
            # rate that the config still asks for keeps its current value.
            if not (cfg.ppo.desired_kl and isinstance(model.learning_rate, KLAdaptiveRate)):
                model.learning_rate = learning_rate(cfg.ppo)
                model._setup_lr_schedule()
            return model, timesteps
        except Exception as error:  # a torn or foreign file: fall back to the one before
            print(f"gaitlab: skipping unreadable checkpoint {path} ({type(error).__name__})", file=sys.stderr)
    return build_ppo(cfg, venv), 0


def _save_checkpoint(run: RunPaths, model: PPO, clock: "_Clock") -> None:
    timesteps = model.num_timesteps
    save_model(model, checkpoint_path(run, timesteps))
    for _, old in checkpoints(run)[:-CHECKPOINTS_KEPT]:
        old.unlink(missing_ok=True)
    write_status(run, RUNNING, timesteps=timesteps, wall_s=clock.now(), checkpoint_wall_s=clock.now(),
                 checkpoint_timesteps=timesteps)


def _non_default_sim(cfg: Config) -> list[str]:
    return [] if cfg.sim.name == "paper" else [f"sim_{cfg.sim.name}"]


class _Clock:
    """Training wall-clock seconds, continued across resumptions."""

    def __init__(self, offset: float):
        self._start = time.monotonic() - offset

    def now(self) -> float:
        return time.monotonic() - self._start


class _StopFlag:
    """SIGINT/SIGTERM set a flag that the training loop checks at its next step."""

    def __init__(self):
        self.signal_name: str | None = None

    def _handle(self, signum, frame) -> None:
        if self.signal_name is not None:  # a second signal: stop now
            raise KeyboardInterrupt
        self.signal_name = signal.Signals(signum).name

    @contextmanager
    def installed(self) -> Iterator[None]:
        import threading

        if threading.current_thread() is not threading.main_thread():
            yield
            return
        previous = {s: signal.signal(s, self._handle) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)


class _StopOnSignal(BaseCallback):
    def __init__(self, flag: _StopFlag):
        super().__init__()
        self.flag = flag

    def _on_step(self) -> bool:
        return self.flag.signal_name is None


class TorchSettings(BaseCallback):
    """How torch runs during training (measured: docs/performance.md).

    One torch thread while collecting (a batch of 16 observations is too small to split, and the
    physics threads need the cores), train.torch_threads for the update. Denormal floats are
    flushed to zero: Adam's second-moment estimates of rarely used weights decay into the
    denormal range over a long run, which made the update twice as slow.
    """

    def __init__(self, cfg: Config):
        super().__init__()
        self.update = cfg.train.torch_threads or config_module.default_threads()

    def _on_training_start(self) -> None:
        torch.set_flush_denormal(True)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        torch.set_num_threads(1)

    def _on_rollout_end(self) -> None:
        torch.set_num_threads(self.update)


def learning_rate(ppo: PPOConfig) -> "float | KLAdaptiveRate":
    """The paper's constant rate, or one that follows each update's KL when `ppo.desired_kl` is set."""
    return KLAdaptiveRate(ppo.learning_rate) if ppo.desired_kl else ppo.learning_rate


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


class _EpisodeLogger(BaseCallback):
    """One episodes.csv row per finished episode, from the env's `info["episode"]`."""

    def __init__(self, log: CsvLog, clock: _Clock, progress: Progress):
        super().__init__()
        self.log, self.clock, self.progress = log, clock, progress

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            episode = info.get("episode")
            if episode is not None:
                self.log.append({"timesteps": self.num_timesteps, "wall_s": round(self.clock.now(), 3), **episode})
                self.progress.episode(episode["survival_steps"])
        self.progress.update(self.num_timesteps)
        return True


class _Checkpointer(BaseCallback):
    """A checkpoint every `every` samples (at the end of a rollout, so it holds a whole update)."""

    def __init__(self, run: RunPaths, every: int, clock: _Clock):
        super().__init__()
        self.run, self.every, self.clock = run, every, clock
        self._next = None

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        if self._next is None:
            self._next = (self.num_timesteps // self.every + 1) * self.every
        elif self.num_timesteps >= self._next:
            _save_checkpoint(self.run, self.model, self.clock)
            self._next = (self.num_timesteps // self.every + 1) * self.every


class _ProgressWriter(KVWriter):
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
