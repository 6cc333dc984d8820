"""The callbacks of a training run: logs, checkpoints, evaluations, signals, torch settings, step size."""

from __future__ import annotations

import json
import math
import signal
import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator

import pandas as pd
import torch
from stable_baselines3.common.callbacks import BaseCallback

import gaitlab
from gaitlab import config as config_module
from gaitlab import criteria, metrics, rollout_config
from gaitlab.config import default_threads
from gaitlab.progress import Progress
from gaitlab.runs import BEST_EVALUATION, RUNNING, CsvLog, RunPaths, read_csv, write_atomic, write_status
# KLAdaptiveRate also for the checkpoints that pickled it as gaitlab.callbacks.KLAdaptiveRate (gaitlab.schedules).
from gaitlab.schedules import KLAdaptiveRate  # noqa: F401
from gaitlab.schema import Config


class Clock:
    """Training wall-clock seconds, continued across resumptions."""

    def __init__(self, offset: float):
        self._start = time.monotonic() - offset

    def now(self) -> float:
        return time.monotonic() - self._start


class StopFlag:
    """SIGINT/SIGTERM set a flag that the training loop checks at its next step."""

    def __init__(self):
        self.signal_name: str | None = None

    def _handle(self, signum, frame) -> None:
        if self.signal_name is not None:  # a second signal: stop now
            raise KeyboardInterrupt
        self.signal_name = signal.Signals(signum).name

    @contextmanager
    def installed(self) -> Iterator[None]:
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        previous = {s: signal.signal(s, self._handle) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)


class StopOnSignal(BaseCallback):
    def __init__(self, flag: StopFlag):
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
        self.update = cfg.train.torch_threads or default_threads()

    def _on_training_start(self) -> None:
        torch.set_flush_denormal(True)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        torch.set_num_threads(1)

    def _on_rollout_end(self) -> None:
        torch.set_num_threads(self.update)


class FollowSamples(BaseCallback):
    """Before each rollout, the training envs follow a value that depends on the samples so far: the
    style curriculum's style (`ppo.style_curriculum`, gaitlab.curriculum), the share of h_foot measured
    at the sole (`robot.foot_height_ramp`) or the dynamics ramp's strength (`dynamics.ramp`). `method` is
    the envs' method that takes it; evaluations keep the asked style, the sole and the nominal model."""

    def __init__(self, method: str, value_at: Callable[[int], Any], progress: Progress | None = None,
                 note: Callable[[Any], str] = lambda value: ""):
        super().__init__()
        self.method, self.value_at, self.progress, self.note = method, value_at, progress, note
        self._followed: Any = None

    def _on_step(self) -> bool:
        return True

    def follow(self, venv: Any, samples: int) -> None:
        """Has `venv`'s envs follow the value at `samples`; `learn` calls it before SB3's reset, which
        begins the first episodes before any callback runs."""
        value = self.value_at(samples)
        if value != self._followed:
            venv.env_method(self.method, value)
            self._followed = value
            if self.progress:
                self.progress.training(self.method, self.note(value))

    def _on_rollout_start(self) -> None:
        self.follow(self.training_env, self.model.num_timesteps)


class EpisodeLogger(BaseCallback):
    """One episodes.csv row per finished episode, from the env's `info["episode"]`."""

    def __init__(self, log: CsvLog, clock: Clock, progress: Progress):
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


class StatusUpdater(BaseCallback):
    """Keeps status.json's samples and wall time current between checkpoints, at most every STATUS_INTERVAL_S."""

    STATUS_INTERVAL_S = 30.0

    def __init__(self, run: RunPaths, clock: Clock):
        super().__init__()
        self.run, self.clock = run, clock
        self._last = time.monotonic()

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        if time.monotonic() - self._last >= self.STATUS_INTERVAL_S:
            self._last = time.monotonic()
            write_status(self.run, RUNNING, timesteps=self.num_timesteps, wall_s=round(self.clock.now(), 3))


class Every:
    """Whether a rollout start has reached the next multiple of `every` samples (not the first one)."""

    def __init__(self, every: int):
        self.every = every
        self._next: int | None = None

    def due(self, samples: int) -> bool:
        reached = self._next is not None and samples >= self._next
        if self._next is None or reached:
            self._next = (samples // self.every + 1) * self.every
        return reached


class Checkpointer(BaseCallback):
    """Calls `save` every `every` samples (at the start of a rollout, so a checkpoint holds whole updates).
    The checkpoint that an interrupt saves (`gaitlab.train.learn`) may fall within a rollout: its
    samples so far are counted, not learned from."""

    def __init__(self, save: Callable[[], None], every: int):
        super().__init__()
        self.save, self.every = save, Every(every)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        if self.every.due(self.num_timesteps):
            self.save()


EVAL_COLUMNS = ["timesteps", "wall_s", "survival_steps", "survival_min", "velocity_error", "clearance",
                "stride_period", "imitation_rmse", "walks", "in_style", "eval_s"]
EVAL_SEED = 1_000_000  # evaluation episode i resets with seed EVAL_SEED + i, a seed no training env gets


class PeriodicEvaluation(BaseCallback):
    """Every `train.eval_every` samples and at the end: deterministic episodes and a row of eval.csv.

    Keeps the best policy so far in RUN/best/ (policy-only model.zip, the run's config.yaml and the
    evaluation that chose it): one in style (criteria.in_style) beats one that only walks, which beats
    one that does not, then the lower velocity error; before any walks, the longer mean survival,
    then the lower velocity error. Asks training to stop once `train.stop_after_in_style` evaluations
    in a row walked in style. A stop by a signal skips the final evaluation, so that the checkpoint
    is saved at once.
    """

    def __init__(self, cfg: Config, run: RunPaths, clock: Clock, progress: Progress, signal_stop: StopFlag):
        super().__init__()
        self.cfg, self.run, self.clock, self.progress, self.signal_stop = cfg, run, clock, progress, signal_stop
        self.every = Every(cfg.train.eval_every)
        self.seeds = [EVAL_SEED + i for i in range(cfg.train.eval_episodes_during)]
        history = read_csv(run.eval_csv) if run.eval_csv.is_file() else pd.DataFrame()
        self.log = CsvLog(run.eval_csv, EVAL_COLUMNS)
        self.last = int(history["timesteps"].iloc[-1]) if len(history) else -1
        self.streak = _trailing_true(criteria.evaluations_in_style(history, cfg.style, cfg.robot.leg_scale)) if len(history) else 0
        self.ever_walked = bool(len(history)) and bool(history["walks"].astype(bool).any())
        self.best = _best_score(run.best / BEST_EVALUATION)
        self._env = None
        self._stop = False

    def _on_step(self) -> bool:
        return not self._stop

    def _on_rollout_start(self) -> None:
        if self.every.due(self.num_timesteps):
            self.evaluate()

    def _on_training_end(self) -> None:
        # A stop asked for ends training one env step later, with the policy just evaluated.
        if self.num_timesteps != self.last and not self._stop and self.signal_stop.signal_name is None:
            self.evaluate()
        self.log.close()
        if self._env is not None:
            self._env.close()

    def evaluate(self) -> None:
        from gaitlab.evaluate import rollouts  # evaluate imports policies, which imports SB3's PPO

        started = time.monotonic()
        if self._env is None:
            # on the nominal model: a randomized run is judged, and best/ chosen, as it will be deployed
            nominal = rollout_config.as_deployed([])
            self._env = gaitlab.make_env(config_module.from_container(config_module.to_container(self.cfg), nominal,
                                                                      allow_groups=True))
        steps = rollouts(self.cfg, self.model.policy, self.seeds, env=self._env, show_progress=False)
        result = metrics.summarize(steps)
        walked = criteria.walks(result, self.cfg.task.episode_steps)
        misses = criteria.off_style(result, self.cfg.robot.leg_scale)
        styled = walked and not misses
        mean = result["mean"]
        row = {"timesteps": self.num_timesteps, "wall_s": round(self.clock.now(), 3),
               "survival_steps": mean["survival_steps"],
               "survival_min": min(e["survival_steps"] for e in result["episodes"]),
               **{key: mean[key] for key in ("velocity_error", "clearance", "stride_period", "imitation_rmse")},
               "walks": walked, "in_style": styled, "eval_s": round(time.monotonic() - started, 3)}
        self.log.append(row)
        for key in ("survival_steps", "velocity_error", "clearance", "stride_period", "imitation_rmse", "walks",
                    "in_style"):
            self.logger.record(f"eval/{key}", float(row[key]))  # into TensorBoard where train.tensorboard is on
        self.last = self.num_timesteps
        self.streak = self.streak + 1 if styled else 0
        self.ever_walked = self.ever_walked or walked
        score = _score(styled, walked, mean["survival_steps"], mean["velocity_error"])
        if score > self.best:
            self.best = score
            self._keep_best(row, result)
        self.progress.evaluation(evaluation_summary(mean, float(steps["style_period"].mean()),
                                                    self.cfg.task.episode_steps, walked, misses, self.ever_walked))
        if self.cfg.train.stop_after_in_style and self.streak >= self.cfg.train.stop_after_in_style:
            self._stop = True

    def _keep_best(self, row: dict[str, Any], result: dict[str, Any]) -> None:
        from gaitlab.policies import save_policy

        best = RunPaths(self.run.best)
        save_policy(self.model.policy, best.model, self.num_timesteps)
        config_module.save(self.cfg, best.config)
        write_atomic(best.root / BEST_EVALUATION, metrics.to_json({"evaluation": row, **result}))


def evaluation_summary(mean: dict[str, Any], asked_period: float, episode_steps: int, walked: bool,
                       off_style: list[str], ever_walked: bool = True) -> str:
    """The progress line's account of an evaluation (`mean`: metrics.summarize's means). It shows
    the stride period beside the asked one, so that a gait that steps at another rhythm (twice per
    period, say) shows while training, not only in a later evaluation. Either is left out until it
    is measured (no step past the warm-up, no complete stride). A walking gait ends the line with
    "in style", or with what is off it (`off_style`: criteria.off_style); until one evaluation of the
    run has walked (`ever_walked`), the line says so."""
    text = f"eval {mean['survival_steps']:.0f}/{episode_steps} steps"
    if math.isfinite(mean["velocity_error"]):
        text += f", {mean['velocity_error']:.2f} m/s"
    if math.isfinite(mean["stride_period"]):
        text += f", stride {mean['stride_period']:.2f} s of {asked_period:.2f}"
    if not walked:
        return text if ever_walked else text + " (no evaluation has walked yet)"
    return f"{text} {criteria.walking_phrase(off_style)}"


def best_timesteps(run: RunPaths) -> int | None:
    """The samples of the policy in best/; None without one."""
    try:
        return int(json.loads((run.best / BEST_EVALUATION).read_text())["evaluation"]["timesteps"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _score(styled: bool, walked: bool, survival: float, velocity_error: float | None) -> tuple[int, int, float, float]:
    """Higher is better: walking in style first, then walking, then long survival (all of it, for one
    that walks), then low velocity error, so that evaluations that all survived are told apart by
    their tracking."""
    return (int(styled), int(walked), survival if survival is not None and math.isfinite(survival) else -math.inf,
            -velocity_error if velocity_error is not None and math.isfinite(velocity_error) else -math.inf)


def _best_score(path: Path) -> tuple[int, int, float, float]:
    """The score of the best/ policy kept so far (a resumed run goes on from it); lowest if none. One
    chosen before in_style was recorded counts as not in style."""
    try:
        row = json.loads(path.read_text())["evaluation"]
        return _score(bool(row.get("in_style", False)), bool(row["walks"]), row["survival_steps"], row["velocity_error"])
    except (OSError, ValueError, KeyError, TypeError):
        return -1, -1, -math.inf, -math.inf


def _trailing_true(values) -> int:
    """How many of the last values in a row are true."""
    count = 0
    for value in reversed(list(values)):
        if not value:
            break
        count += 1
    return count
