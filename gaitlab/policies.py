"""Policies on disk: which file a path means, loading it as an SB3 policy, saving one without optimizer
state, and shipping a run's best policy in a folder of its own.

Two kinds of file hold a policy. A training checkpoint (RUN/checkpoints/step_N.zip, RUN/model.zip)
is an SB3 PPO archive: the policy, its optimizer state and the algorithm's data, so that training
goes on where it stopped (with new episodes: gaitlab.train.seed_from). A policy file
(RUN/best/model.zip, assets/policies/NAME/model.zip) holds the policy alone, in the layout of SB3's
`BasePolicy.save`, plus the samples it was trained on: a third of the size. Either loads as an SB3
`ActorCriticPolicy`, whose `predict` takes the env's raw observations (any observation normalization
is inside it, gaitlab/normalization.py).
"""

from __future__ import annotations

import itertools

import hashlib
import io
import json
import shutil
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.policies import ActorCriticPolicy

from gaitlab.config import load as load_config
from gaitlab.conditioning import STYLE_OBSERVATION_SIZE
from gaitlab.envs.observation import PATH_OFFSET_SIZE, observation_size, robot_observation_size
from gaitlab.errors import ConfigError, RunFolderError, first_line
from gaitlab.runs import (BEST_EVALUATION, HISTORY_FILE, RunPaths, checkpoints, folder_written_beside, open_run,
                          read_csv, truncate_csv, write_atomic)
from gaitlab.schema import Config

MODEL_FILE = "model.zip"
SHIPPED_FROM = "shipped.json"  # a policy shipped from another model file than best/: which one
_NO_SCHEDULE = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0}


@dataclass(frozen=True)
class PolicySource:
    """Which file a loaded policy came from: for eval's provenance."""

    path: Path
    timesteps: Optional[int]
    sha256: str

    def as_dict(self) -> dict:
        return {"path": str(self.path), "timesteps": self.timesteps, "sha256": self.sha256}


def load(path: Path | str, device: str = "cpu") -> tuple[ActorCriticPolicy, PolicySource]:
    """The policy in `path` and which file it came from.

    A folder means its model.zip; a run folder without one (still training, or interrupted) means
    its newest readable checkpoint, and one with neither (a finished run as the repository keeps
    it) its best/ policy; either is said on stderr.

    Raises:
        RunFolderError: no such path, or nothing readable in it.
    """
    path = Path(path)
    if path.is_file():
        return _load_file(path, device)
    if not path.is_dir():
        raise RunFolderError(f"{path}: no such run folder or model file")
    model = path / MODEL_FILE
    if model.is_file():
        return _load_file(model, device)
    for _, checkpoint in reversed(checkpoints(RunPaths(path))):
        try:
            loaded = _load_file(checkpoint, device)
        except RunFolderError as error:
            print(f"gaitlab: skipping {error}", file=sys.stderr)
            continue
        print(f"gaitlab: {path} has no {MODEL_FILE} yet; using its newest checkpoint {checkpoint.name}",
              file=sys.stderr)
        return loaded
    best = RunPaths(path).best_model
    if best.is_file():
        print(f"gaitlab: {path} keeps no {MODEL_FILE} or readable checkpoint; using its best/ policy", file=sys.stderr)
        return _load_file(best, device)
    raise RunFolderError(f"{path}: no {MODEL_FILE}, readable checkpoint or best/ policy in it yet")


def check_fits(policy: ActorCriticPolicy, cfg: Config) -> None:
    """One line if the policy observes another number of values than the env of `cfg` gives (a policy
    of another robot, or one whose style, path offset or last action the config does not observe), naming the parts."""
    wanted, given = policy.observation_space.shape[0], observation_size(cfg)
    if wanted == given:
        return
    parts = [f"{robot_observation_size(cfg)} of robot={cfg.robot.name}"]
    if cfg.style.observed:
        parts.append(f"{STYLE_OBSERVATION_SIZE} of the style (style.observed=true)")
    if cfg.task.observe_path_offset:
        parts.append(f"{PATH_OFFSET_SIZE} of the path offset (task.observe_path_offset=true)")
    if cfg.task.observe_last_action:
        parts.append(f"{len(cfg.robot.motors)} of the last action (task.observe_last_action=true)")
    off = [(f"{key}=true", size) for key, on, size in (
        ("style.observed", cfg.style.observed, STYLE_OBSERVATION_SIZE),
        ("task.observe_path_offset", cfg.task.observe_path_offset, PATH_OFFSET_SIZE),
        ("task.observe_last_action", cfg.task.observe_last_action, len(cfg.robot.motors))) if not on]
    # The parts this config leaves off that make up the difference exactly, if any do.
    missing = next((keys for count in range(1, len(off) + 1) for keys in itertools.combinations(off, count)
                    if sum(size for _, size in keys) == wanted - given), ())
    hint = f"; the policy's {wanted - given} more may be {' and '.join(key for key, _ in missing)}" if missing else ""
    raise ConfigError(f"the policy observes {wanted} values, the env of this config gives {given} ({', '.join(parts)}"
                      f"{hint}): a policy runs only on the robot, and with the style, path and action observations, "
                      "it was trained with")


def save_policy(policy: ActorCriticPolicy, path: Path, timesteps: int) -> None:
    """Writes the policy alone (no optimizer state) atomically, loadable by `load`."""
    buffer = io.BytesIO()
    torch.save({"state_dict": policy.state_dict(), "data": policy._get_constructor_parameters(),
                "timesteps": int(timesteps)}, buffer)
    write_atomic(path, buffer.getvalue())


def ship(run: Path | str, target: Path | str, model: Path | str | None = None, force: bool = False) -> RunPaths:
    """Copies a run's best policy (RUN/best/) into a folder of its own, such as assets/policies/NAME:
    model.zip (the policy alone), config.yaml, the evaluation that chose it (evaluation.json), the
    run's history.jsonl (whether it was branched, and from what) and its episodes.csv and eval.csv up
    to the policy's samples, so that `gaitlab plot` shows how it was reached. Returns the new folder.

    Args:
        run: the run folder.
        target: the folder to create.
        model: another model file of the run to ship instead of best/ (e.g. RUN/model.zip, or a
            checkpoint), for a policy chosen by an evaluation of its own (such as a grid); shipped
            as the policy alone with the run's config, and shipped.json naming the file.
        force: ship a policy that never walked (best/'s evaluation did not walk; with `model`, no
            evaluation of the run did), which is otherwise refused.

    Raises:
        RunFolderError: no such run, a run without best/, a policy that never walked (without
            `force`), a model file that is not a policy or not under the run's folder, a target that
            exists or cannot be written.
        ConfigError: a model whose observation size does not fit the run's config.
    """
    source = open_run(run)
    best = RunPaths(source.best)
    if model is None and (not best.model.is_file() or not best.config.is_file()):
        raise RunFolderError(f"{source.root}: no best/ policy yet (the evaluations during training keep it)")
    if model is not None and not Path(model).is_file():
        raise RunFolderError(f"{model}: no such model file")
    if not force and not _walked(source, best if model is None else None):
        what = "best/'s evaluation did not walk" if model is None else "no evaluation during training walked"
        raise RunFolderError(f"{source.root}: {what}; train it on (gaitlab train resume={source.root} "
                             "train.total_timesteps=...) or ship it anyway with --force")
    if model is not None and not Path(model).resolve().is_relative_to(source.root.resolve()):
        raise RunFolderError(f"{model}: not a model file of {source.root}; ship it from its own run")
    target = Path(target)
    if target.exists():
        raise RunFolderError(f"{target} exists already; remove it or choose another folder")
    policy, origin = _load_file(Path(model) if model is not None else best.model, "cpu")
    if origin.timesteps is None:
        raise RunFolderError(f"{origin.path}: a policy file without its samples; not one that training kept")
    if model is not None:
        check_fits(policy, load_config(source.config))
    with folder_written_beside(target) as partial:
        if model is None:
            for name in (MODEL_FILE, best.config.name, BEST_EVALUATION):
                if (best.root / name).is_file():
                    shutil.copy(best.root / name, partial / name)
        else:
            save_policy(policy, partial / MODEL_FILE, origin.timesteps)
            shutil.copy(source.config, partial / source.config.name)
            write_atomic(partial / SHIPPED_FROM, json.dumps(origin.as_dict(), indent=2) + "\n")
        for log, column in ((source.episodes, "timesteps"), (source.eval_csv, "timesteps")):
            if log.is_file():
                shutil.copy(log, partial / log.name)
                truncate_csv(partial / log.name, column, origin.timesteps)
        if (source.root / HISTORY_FILE).is_file():
            shutil.copy(source.root / HISTORY_FILE, partial / HISTORY_FILE)
    return RunPaths(target)


def _walked(run: RunPaths, best: RunPaths | None) -> bool:
    """Whether best/'s evaluation walked; without `best`, whether any evaluation in eval.csv did."""
    if best is not None:
        try:
            return bool(json.loads((best.root / BEST_EVALUATION).read_text())["evaluation"]["walks"])
        except (OSError, ValueError, KeyError, TypeError):
            return False
    try:
        return bool(read_csv(run.eval_csv)["walks"].astype(bool).any()) if run.eval_csv.is_file() else False
    except (RunFolderError, KeyError):
        return False


def _load_file(path: Path, device: str) -> tuple[ActorCriticPolicy, PolicySource]:
    content = path.read_bytes()
    source = PolicySource(path, None, hashlib.sha256(content).hexdigest())
    try:
        if _is_algorithm_archive(content):
            # The step-size schedule is for training only; not unpickling it keeps old archives loadable.
            model = PPO.load(io.BytesIO(content), device=device, custom_objects=_NO_SCHEDULE)
            return model.policy, PolicySource(path, int(model.num_timesteps), source.sha256)
        saved = torch.load(io.BytesIO(content), map_location=device, weights_only=False)
        policy = ActorCriticPolicy(**saved["data"])
        policy.load_state_dict(saved["state_dict"])
        return policy.to(device), PolicySource(path, saved.get("timesteps"), source.sha256)
    except Exception as error:  # a torn, foreign or incompatible file
        raise RunFolderError(f"{path}: not a readable policy ({type(error).__name__}: {first_line(error)})") from None


def _is_algorithm_archive(content: bytes) -> bool:
    """Whether the bytes are an SB3 algorithm archive (a zip with "data"), not a torch-saved policy."""
    try:
        with zipfile.ZipFile(io.BytesIO(content)) as archive:
            names = archive.namelist()
    except zipfile.BadZipFile:
        return False
    return "data" in names and "policy.pth" in names
