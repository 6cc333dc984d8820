"""Deterministic rollouts of a run's policy: per-step logs and style metrics in RUN/eval/.

``steps.parquet`` has one row per control step (STEP_COLUMNS), ``metrics.json`` the style
metrics of `gaitlab.metrics.summarize`, ``eval_config.yaml`` the config evaluated (the run's
own, with any overrides).
"""

from __future__ import annotations

import io
import sys
from pathlib import Path
from typing import Any, Iterator

import pandas as pd
from stable_baselines3 import PPO

import gaitlab
from gaitlab import config as config_module
from gaitlab import metrics
from gaitlab.config import Config
from gaitlab.envs.cassie import CassieSineEnv
from gaitlab.errors import GaitlabError, RunFolderError
from gaitlab.progress import Progress
from gaitlab.runs import EVAL_CONFIG, EVAL_METRICS, EVAL_STEPS, RunPaths, open_run, write_atomic
from gaitlab.train import checkpoints

# Per control step, after the step: times in s, heights in m, velocities in m/s, phase in rad.
STEP_COLUMNS = (
    "episode", "step", "t", "phase",
    "h_ref_left", "h_ref_right", "h_foot_left", "h_foot_right", "v_foot_left", "v_foot_right",
    "contact_left", "contact_right",
    "pelvis_x", "pelvis_y", "pelvis_z", "pelvis_vx", "pelvis_vy",
    "command_vx", "command_vy",
)


def evaluate(
    run: Path | str,
    episodes: int = 10,
    overrides: list[str] | tuple[str, ...] = (),
    out: Path | str | None = None,
    checkpoint: Path | str | None = None,
) -> dict[str, Any]:
    """Rolls out a run's policy deterministically and writes steps.parquet and metrics.json.

    Args:
        run: the run folder.
        episodes: how many episodes; episode i resets the env with seed i, so the starting foot
            (phi0 in {0, pi}) varies as in training.
        overrides: changes to the run's config for the rollouts: ``key=value`` or ``group=option``,
            e.g. ``command=lateral`` or ``task.episode_steps=300``.
        out: the folder to write; RUN/eval by default.
        checkpoint: a model file to evaluate instead of the run's own (e.g. one of its checkpoints),
            with the run's config.

    Returns:
        The metrics, ``{"episodes": [...], "mean": {...}}`` (see `gaitlab.metrics.summarize`).

    Raises:
        RunFolderError: no such run, or no model or readable checkpoint in it yet.
        ConfigError: an override that does not fit the config.
    """
    if episodes < 1:
        raise GaitlabError(f"episodes={episodes}: evaluate at least 1 episode")
    paths = open_run(run)
    cfg = config_module.load(paths.config, overrides, allow_groups=True)
    policy = load_policy(paths, cfg.train.device, checkpoint)
    steps = rollouts(cfg, policy, episodes)
    result = metrics.summarize(steps, cfg.style)
    _write_results(Path(out) if out is not None else paths.eval, steps, result, cfg)
    return result


def load_policy(run: RunPaths, device: str = "cpu", checkpoint: Path | str | None = None) -> PPO:
    """`checkpoint` if given, else the run's final model.zip, else its newest readable checkpoint
    (a run still training or interrupted)."""
    if checkpoint is not None:
        if not Path(checkpoint).is_file():
            raise RunFolderError(f"{checkpoint}: no such model file")
        candidates = [Path(checkpoint)]
    else:
        candidates = ([run.model] if run.model.is_file() else []) + [path for _, path in reversed(checkpoints(run))]
    for path in candidates:
        try:
            return PPO.load(path, device=device)
        except Exception as error:  # a torn or foreign file: fall back to the one before
            print(f"gaitlab: skipping unreadable model {path} ({type(error).__name__})", file=sys.stderr)
    raise RunFolderError(f"{checkpoint}: not a readable model" if checkpoint is not None
                         else f"{run.root}: no model.zip or readable checkpoint to evaluate yet")


def rollouts(cfg: Config, policy: PPO, episodes: int) -> pd.DataFrame:
    """`episodes` deterministic episodes (seeds 0, 1, ...) as one steps DataFrame (STEP_COLUMNS)."""
    env = gaitlab.make_env(cfg)
    progress = Progress(episodes, unit="episodes")
    rows = []
    try:
        for episode in range(episodes):
            rows += [{"episode": episode, **row} for row in episode_records(env, policy, seed=episode)]
            progress.episode(rows[-1]["step"])
            progress.update(episode + 1)
    finally:
        progress.close()
        env.close()
    return pd.DataFrame(rows, columns=list(STEP_COLUMNS))


def episode_records(env: CassieSineEnv, policy: PPO, seed: int) -> Iterator[dict[str, Any]]:
    """Steps one deterministic episode and yields a steps row (without "episode") after each control step.

    The env is at that step when the row is yielded, so a caller can render it.
    """
    obs, _ = env.reset(seed=seed)
    done = False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        yield _record(env, info)


def _record(env: CassieSineEnv, info: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"step": round(env.time / env.control_period), "t": env.time, "phase": info["phase"]}
    per_foot = {"h_ref": info["h_ref"], "h_foot": info["h_foot"], "v_foot": env.foot_vertical_velocities(),
                "contact": env.foot_contacts()}
    for quantity, values in per_foot.items():
        for side, value in zip(metrics.SIDES, values):
            row[f"{quantity}_{side}"] = value.item()
    x, y, z = env.pelvis_position()
    vx, vy = env.pelvis_velocity()[:2]
    command_vx, command_vy = info["command"]
    row.update(pelvis_x=x, pelvis_y=y, pelvis_z=z, pelvis_vx=vx, pelvis_vy=vy,
               command_vx=command_vx, command_vy=command_vy)
    return row


def _write_results(folder: Path, steps: pd.DataFrame, result: dict[str, Any], cfg: Config) -> None:
    buffer = io.BytesIO()
    steps.to_parquet(buffer, index=False)
    write_atomic(folder / EVAL_STEPS, buffer.getvalue())
    write_atomic(folder / EVAL_METRICS, metrics.to_json(result))
    config_module.save(cfg, folder / EVAL_CONFIG)

