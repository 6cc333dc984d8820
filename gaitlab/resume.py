"""Continuing a run: `resume` trains it on from its newest readable checkpoint, and `branch` starts a
new run from a checkpoint with changes; each refuses, changing nothing, what would not continue the
same policy (its logs kept once per sample, the robot it was trained on)."""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import pandas as pd
from stable_baselines3 import PPO

import gaitlab
from gaitlab import config as config_module
from gaitlab import curriculum
from gaitlab.callbacks import best_timesteps
from gaitlab.config import override_key
from gaitlab.envs.observation import observation_size
from gaitlab.errors import ConfigError, RunFolderError, first_line
from gaitlab.rules import check_ramps_end
from gaitlab.runs import (COMPLETED, INTERRUPTED, RunPaths, append_history, being_trained, checkpoint_path,
                          checkpoint_timesteps, checkpoints, command_line, create_run_folder, open_run, read_csv,
                          read_status, truncate_csv, write_atomic, write_status)
from gaitlab.schedules import KLAdaptiveRate, learning_rate
from gaitlab.schema import GROUPS, Config
from gaitlab.train import ADAM_KERNEL, algorithm_settings, build_ppo, check_can_train, learn, seed_from


# What a branch cannot change: the checkpoint's policy is built with them.
POLICY_KEYS = ("ppo.policy_kwargs.net_arch", "ppo.policy_kwargs.activation_fn", "ppo.normalize_observations")


def resume(path: Path | str, overrides: list[str] | tuple[str, ...] = ()) -> RunPaths:
    """Continues a run from its newest readable checkpoint to its total timesteps.

    Rows logged after that checkpoint are dropped first, so the logs hold each sample once.
    `overrides` (key=value) may change e.g. train.total_timesteps. A run stopped (by a signal or a
    crash) after its last sample but before it was marked completed is completed: its final model,
    evaluation and status, with nothing more trained.
    """
    return _go_on(open_run(path), overrides, record="resume")


def planned_config(path: Path | str, overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """The config that `resume` (a run folder) or `branch` (a checkpoint) would train with, refused
    as they would refuse it (taking the newest checkpoint to be readable); nothing is created or changed."""
    if Path(path).suffix == ".zip":
        _, cfg, _ = _branch_config(Path(path), overrides)
        if (Path(cfg.run.root) / cfg.run.name).exists():
            raise RunFolderError(f"{Path(cfg.run.root) / cfg.run.name} already exists; pick another run.name")
        return cfg
    run = open_run(path)
    before, cfg, changed = _resume_config(run, overrides)
    status = read_status(run)
    if being_trained(run):
        raise RunFolderError(f"{run.root} is still being trained by process {status['pid']}")
    found = checkpoints(run)
    _check_can_go_on(run, status, found[-1][0] if found else 0, before, cfg, changed)
    return cfg


def _resume_config(run: RunPaths, overrides) -> tuple[Config, Config, dict]:
    """The run's saved config, the config it goes on with, and the keys that differ."""
    before = config_module.load(run.config)
    _check_same_robot(before, overrides)
    _check_resume_groups(run, overrides)
    cfg = config_module.load(run.config, overrides, within_ranges=False)
    changed = config_module.changed_keys(before, cfg)
    _check_resume_changes(run, changed, overrides)
    check_can_train(cfg)
    return before, cfg, changed


def _go_on(run: RunPaths, overrides, record: str | None) -> RunPaths:
    """`resume`'s work; `record` names the history event it writes (None: the caller wrote one)."""
    before, cfg, changed = _resume_config(run, overrides)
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
    if record:
        append_history(run, record, timesteps=timesteps, changed=changed,
                       **({"set_aside": [f"{p.name}.unreadable" for p in unreadable]} if unreadable else {}),
                       **({"best_set_aside": discarded_best} if discarded_best else {}))
    if changed:
        config_module.save(cfg, run.config)
    wall_offset = _wall_s_at(run, timesteps, status)
    truncate_csv(run.episodes, "timesteps", timesteps)
    truncate_csv(run.progress, "time/total_timesteps", timesteps)
    truncate_csv(run.eval_csv, "timesteps", timesteps)
    return learn(cfg, run, model, wall_offset)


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
    check_ramps_end(cfg, timesteps)


def branch(checkpoint: Path | str, overrides: list[str] | tuple[str, ...] = ()) -> RunPaths:
    """Starts a new run from another run's checkpoint, with `overrides`, and trains it on like `resume`.

    The new run (`run.name`, default "<source>-from-<timesteps>", under `run.root`) starts with the
    source's config and the overrides, the source's logs up to the checkpoint and a copy of the
    checkpoint, so its curves hold the whole history. The source run is only read.
    """
    checkpoint = Path(checkpoint)
    source, cfg, timesteps = _branch_config(checkpoint, overrides)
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
    return _go_on(run, (), record=None)  # the "branch" event stands for this start


def _branch_config(checkpoint: Path, overrides) -> tuple[RunPaths, Config, int]:
    """The source run, the branch's config and the checkpoint's timesteps, checked."""
    timesteps = checkpoint_timesteps(checkpoint)
    if timesteps is not None and checkpoint.parent.name == "checkpoints" and not checkpoint.is_file():
        raise RunFolderError(f"{checkpoint}: no such checkpoint")
    if timesteps is None or not checkpoint.is_file() or checkpoint.parent.name != "checkpoints":
        raise RunFolderError(f"{checkpoint}: not a checkpoint (RUN/checkpoints/step_<timesteps>.zip)")
    source = open_run(checkpoint.parent.parent)
    trained = config_module.load(source.config)
    _check_same_robot(trained, overrides)
    source_name = trained.run.name
    # A new experiment: it may change a config group (style=...) and widen a range.
    cfg = config_module.load(source.config, overrides, allow_groups=True, within_ranges=False)
    if cfg.run.name == source_name:
        cfg.run.name = f"{source.root.name}-from-{timesteps}"
    if timesteps >= cfg.train.total_timesteps:
        raise RunFolderError(f"{checkpoint}: already has {timesteps} of train.total_timesteps="
                             f"{cfg.train.total_timesteps}; give the branch a larger train.total_timesteps")
    observed, observes = observation_size(trained), observation_size(cfg)
    if observed != observes:
        raise ConfigError(f"{' '.join(overrides)}: the checkpoint's policy observes {observed} values and this "
                          f"config's env gives {observes} (style.observed, task.observe_path_offset and "
                          "task.observe_last_action add to them); a branch keeps the policy: train a new run from "
                          f"scratch instead (the source's command is in {source.root / 'command.txt'})")
    network = [key for key in config_module.changed_keys(trained, cfg) if key.startswith(POLICY_KEYS)]
    if network:
        raise ConfigError(f"{network[0]}: a branch keeps the checkpoint's policy network (its size, activation "
                          "and observation normalization); train a new run from scratch instead "
                          f"(the source's command is in {source.root / 'command.txt'})")
    check_can_train(cfg)
    check_ramps_end(cfg, timesteps)
    _note_spans_begun(trained, cfg, timesteps)
    return source, cfg, timesteps


def _note_spans_begun(trained: Config, cfg: Config, timesteps: int) -> None:
    """A span that a branch sets counts samples from its source's start: where it has begun before the
    branch, say how far along the branch starts, so a ramp that is already whole is not a surprise."""
    before, after = config_module.flatten(trained), config_module.flatten(cfg)
    for key in curriculum.FOLLOWED_SPANS:
        span = after.get(key)
        if span and span != before.get(key) and span[0] < timesteps:
            print(f"gaitlab: note: {key}={list(span)} counts samples from the source run's start: the branch "
                  f"starts at {timesteps}, {curriculum.fraction(timesteps, *span):.0%} of the way along it",
                  file=sys.stderr)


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
            model = PPO.load(path, env=venv, device=cfg.train.device, seed=seed_from(cfg, timesteps),
                             **algorithm_settings(cfg))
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
    for again in itertools.count(2):  # set aside once before (a resume from the same checkpoint): keep both
        if not aside.exists():
            break
        aside = run.best.with_name(f"best.from-{kept}.set-aside-{again}")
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


def _check_same_robot(trained: Config, overrides) -> None:
    """A policy acts on the robot it was trained on: a run of another robot starts from scratch."""
    robot = next((o.split("=", 1)[1] for o in overrides if override_key(o) == "robot"), trained.robot.name)
    if robot != trained.robot.name:
        raise ConfigError(f"robot={robot}: this run's policy was trained on robot={trained.robot.name}, and a policy "
                          f"runs only on the robot it was trained with; train robot={robot} from scratch: "
                          f"gaitlab train robot={robot}")


def _branch_command(run: RunPaths, overrides) -> str:
    """The command that branches a new run from `run`'s newest checkpoint with `overrides`, and a
    larger budget where the checkpoint is at the run's."""
    found = checkpoints(run)
    start = found[-1][1] if found else f"{run.root}/checkpoints/step_<N>.zip (it has no checkpoint yet)"
    budget = []
    if found and not any(override_key(o) == "train.total_timesteps" for o in overrides):
        if found[-1][0] >= config_module.load(run.config).train.total_timesteps:
            budget = [f"train.total_timesteps=<more than {found[-1][0]}>"]
    return " ".join(["gaitlab train", f"resume={start}", *overrides, *budget])
