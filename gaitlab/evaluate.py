"""Deterministic rollouts of a run's policy: per-step logs and style metrics in RUN/eval/.

``steps.parquet`` has one row per control step (STEP_COLUMNS), ``metrics.json`` the style
metrics of `gaitlab.metrics.summarize`, ``eval_config.yaml`` the config evaluated (the run's
own, with any overrides).
"""

from __future__ import annotations

import contextlib
import io
import sys
from pathlib import Path
from typing import Any, Iterable, Iterator, Sequence

import pandas as pd
import torch
from stable_baselines3.common.policies import BasePolicy

import gaitlab
from gaitlab import config as config_module
from gaitlab import conditioning, criteria, metrics, policies, rollout_config
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.errors import GaitlabError
from gaitlab.progress import Progress
from gaitlab.runs import EVAL_CONFIG, EVAL_METRICS, EVAL_STEPS, RunPaths, code_version, open_run, write_atomic
from gaitlab.schema import COMMAND_KEYS, STYLE_KEYS, Config, is_range

# Per control step, after the step: times in s, heights in m, velocities in m/s, phase in rad.
STEP_COLUMNS = (
    "episode", "step", "t", "phase",
    "h_ref_left", "h_ref_right", "h_foot_left", "h_foot_right", "v_foot_left", "v_foot_right",
    "contact_left", "contact_right", "load_left", "load_right",
    "pelvis_x", "pelvis_y", "pelvis_z", "pelvis_vx", "pelvis_vy",
    *metrics.COMMAND_COLUMNS, *metrics.STYLE_COLUMNS,
)


def evaluate(
    run: Path | str,
    episodes: int = 10,
    overrides: list[str] | tuple[str, ...] = (),
    out: Path | str | None = None,
    checkpoint: Path | str | None = None,
) -> dict[str, Any]:
    """Rolls out a run's policy deterministically and writes steps.parquet and metrics.json.

    An evaluation with overrides goes to a folder of its own (`overrides_folder`), so that RUN/eval
    (a shipped policy's included) stays the run's own. One warning line each on stderr: a fixed
    style or command value that the policy was not trained at, and the ranged values that are left
    to be drawn per episode (each episode's draw is in metrics.json as `asked`).

    Args:
        run: the run folder.
        episodes: how many episodes; episode i resets the env with seed i, so the starting foot
            (phi0 in {0, pi}) varies as in training.
        overrides: changes to the run's config for the rollouts: ``key=value`` or ``group=option``,
            e.g. ``command=lateral`` or ``task.episode_steps=300``.
        out: the folder to write; by default RUN/eval, and with overrides RUN/eval/<overrides_folder>.
        checkpoint: a model file to evaluate instead of the run's own (e.g. one of its checkpoints),
            with the run's config.

    Returns:
        The metrics, ``{"episodes": [...], "mean": {...}}`` (see `gaitlab.metrics.summarize`), and what
        was evaluated: ``"model"`` (path, timesteps, sha256), ``"overrides"`` and ``"gaitlab"`` (version).

    Raises:
        RunFolderError: no such run, or no model, readable checkpoint or best/ policy in it yet.
        ConfigError: an override that does not fit the config.
    """
    check_episodes(episodes)
    rollout_config.check_overrides(overrides)
    paths = open_run(run)
    trained = config_module.load(paths.config)
    cfg = config_module.load(paths.config, rollout_config.as_deployed(overrides), allow_groups=True)
    policy, source = policies.load(checkpoint if checkpoint is not None else paths.root, cfg.train.device)
    policies.check_fits(policy, cfg)  # before any warning: a policy that cannot run is one error
    for line in [*untrained_values(trained, cfg), *_trained_elsewhere(paths, trained, checkpoint)]:
        print(f"gaitlab: warning: {line}", file=sys.stderr)
    steps = rollouts(cfg, policy, range(episodes))
    result = metrics.summarize(steps)
    for episode, (_, rows) in zip(result["episodes"], steps.groupby("episode", sort=True)):
        episode["asked"] = {column: float(rows[column].iloc[0]) for column in (*metrics.STYLE_COLUMNS,
                                                                               *metrics.COMMAND_COLUMNS)}
    result = {**result, "verdict": criteria.verdict(result, cfg.task.episode_steps, cfg.robot.leg_scale),
              **provenance(source, overrides, cfg.dynamics.name)}
    folder = Path(out) if out is not None else results_folder(paths, overrides, checkpoint, source.path)
    if (folder / EVAL_METRICS).is_file():
        print(f"gaitlab: replacing the evaluation in {folder}", file=sys.stderr)
    _write_results(folder, steps, result, cfg)
    return result


def results_folder(paths: RunPaths, overrides: Sequence[str], checkpoint: Path | str | None, model: Path) -> Path:
    """Where `evaluate` writes without `out`: RUN/eval; RUN/eval/best where the run's own policy came
    from best/ (a finished run that keeps no model.zip: the final policy's evaluation stays); RUN/eval/
    <name> for a `checkpoint` (step_N, or best for a best/model.zip), so that it never replaces the
    run's own; and under it a folder per set of overrides."""
    if checkpoint is not None:
        name = Path(checkpoint).stem if Path(checkpoint).stem != "model" else Path(checkpoint).parent.name
        base = paths.eval / name
    else:
        base = paths.eval / "best" if Path(model) == paths.best_model else paths.eval
    return base / overrides_folder(overrides) if overrides else base


def overrides_folder(overrides: Sequence[str]) -> str:
    """The folder name under RUN/eval of an evaluation with overrides, e.g. "style.clearance=0.15"."""
    return "_".join(override.replace("/", "_") for override in overrides)


def _trained_elsewhere(paths: RunPaths, trained: Config, checkpoint: Path | str | None) -> list[str]:
    """A model file from another run (RUN/model.zip, RUN/best/ or RUN/checkpoints/ of it) whose config is
    another experiment than the evaluated run's, in one phrase."""
    if checkpoint is None:
        return []
    near = [Path(checkpoint).parent, Path(checkpoint).parent.parent]
    if any(folder.resolve() == paths.root.resolve() for folder in near):
        return []
    owner = next((folder for folder in near if (folder / "config.yaml").is_file()), None)
    if owner is None:
        return []
    ours = config_module.experiment(trained, seed=False)
    theirs = config_module.experiment(config_module.load(owner / "config.yaml"), seed=False)
    differ = config_module.differing_keys(ours, theirs)
    shown = ", ".join(differ[:4]) + (", ..." if len(differ) > 4 else "")
    return [f"{checkpoint} was trained by {owner}, whose config differs in {shown}; it is evaluated with "
            f"{paths.root}'s"] if differ else []


def untrained_values(trained: Config, evaluated: Config, only: Sequence[str] | None = None) -> list[str]:
    """What an evaluation asks of a policy beyond its training, one phrase each: a fixed style or
    command value other than the one it trained at, and the keys that still hold ranges (drawn per
    episode); of the keys `only` (e.g. ``["style.period"]``) where given."""
    lines, drawn = [], []
    for section, keys in (("style", STYLE_KEYS), ("command", COMMAND_KEYS)):
        for key in keys:
            if only is not None and f"{section}.{key}" not in only:
                continue
            before, after = getattr(getattr(trained, section), key), getattr(getattr(evaluated, section), key)
            if is_range(after) and not is_range(before):
                lines.append(f"{section}.{key}=[{after[0]:g}, {after[1]:g}]: drawn per episode from this range; "
                             f"the policy trained at {before:g} only")
            elif is_range(after):
                drawn.append(f"{section}.{key}")
            elif not is_range(before) and after != before:
                lines.append(f"{section}.{key}={after:g}: the policy trained at {before:g} only")
    if drawn:
        lines.append(f"{', '.join(drawn)}: drawn per episode from the trained ranges (each episode's values: "
                     "metrics.json, asked); fix them with KEY=VALUE to evaluate one point")
    return lines


def check_episodes(episodes: int) -> None:
    """One line for an evaluation of no episodes."""
    if episodes < 1:
        raise GaitlabError(f"episodes={episodes}: evaluate at least 1 episode")


def provenance(source: policies.PolicySource, overrides: list[str] | tuple[str, ...], dynamics: str) -> dict[str, Any]:
    """What an evaluation evaluated: the model file, its samples and sha256, the overrides, the
    physics it ran on (`dynamics`, the option's name) and the code."""
    return {"model": source.as_dict(), "overrides": list(overrides), "dynamics": dynamics, "gaitlab": code_version()}


def rollouts(cfg: Config, policy: BasePolicy, seeds: Iterable[int], env: SineGaitEnv | None = None,
             show_progress: bool = True) -> pd.DataFrame:
    """One deterministic episode per reset seed, as one steps DataFrame (STEP_COLUMNS).

    Episode i is the one reset with the i-th seed. `env` (else a new one for `cfg`) is left open.
    """
    seeds = list(seeds)
    own_env = env is None
    env = gaitlab.make_env(cfg) if own_env else env
    progress = Progress(len(seeds), unit="episodes") if show_progress else None
    rows = []
    try:
        for episode, seed in enumerate(seeds):
            rows += [{"episode": episode, **row} for row in episode_records(env, policy, seed=seed)]
            if progress:
                progress.episode(rows[-1]["step"])
                progress.update(episode + 1)
    finally:
        if progress:
            progress.close()
        if own_env:
            env.close()
    return pd.DataFrame(rows, columns=list(STEP_COLUMNS))


def episode_records(env: SineGaitEnv, policy: BasePolicy, seed: int,
                    switches: Sequence[tuple[float, dict[str, float]]] = ()) -> Iterator[dict[str, Any]]:
    """Steps one deterministic episode and yields a steps row (without "episode") after each control step.

    The env is at that step when the row is yielded, so a caller can render it. At each (seconds,
    values) of `switches`, in time order, the named style and command values (e.g.
    ``{"style.period": 0.72}``) replace the env's, the others staying as they are.
    """
    policies.check_fits(policy, env.config)
    obs, _ = env.reset(seed=seed)
    pending = sorted(switches, key=lambda switch: switch[0])
    done = False
    with one_torch_thread():
        while not done:
            while pending and env.time >= pending[0][0] - 1e-9:
                env.switch(*conditioning.with_values(env.style, env.command, pending.pop(0)[1]))
                obs = env.observation()
            action, _ = policy.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            yield step_record(env, info)


@contextlib.contextmanager
def one_torch_thread() -> Iterator[None]:
    """One observation per step is too small to split over threads: with torch's default (all
    cores), two evaluations side by side on 2 cores ran 16 times slower (docs/performance.md)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


def step_record(env: SineGaitEnv, info: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"step": round(env.time / env.control_period), "t": env.time, "phase": info["phase"]}
    per_foot = {"h_ref": info["h_ref"], "h_foot": info["h_foot"], "v_foot": env.foot_vertical_velocities(),
                "contact": env.foot_contacts(), "load": env.foot_loads()}
    for quantity, values in per_foot.items():
        for side, value in zip(metrics.SIDES, values):
            row[f"{quantity}_{side}"] = value.item()
    x, y, z = env.pelvis_position()
    vx, vy = env.pelvis_velocity()[:2]
    row.update(pelvis_x=x, pelvis_y=y, pelvis_z=z, pelvis_vx=vx, pelvis_vy=vy)
    row.update(zip(metrics.COMMAND_COLUMNS, info["command"]))
    row.update(metrics.style_columns(info["style"]))
    return row


def _write_results(folder: Path, steps: pd.DataFrame, result: dict[str, Any], cfg: Config) -> None:
    buffer = io.BytesIO()
    steps.to_parquet(buffer, index=False)
    write_atomic(folder / EVAL_STEPS, buffer.getvalue())
    write_atomic(folder / EVAL_METRICS, metrics.to_json(result))
    config_module.save(cfg, folder / EVAL_CONFIG)

