"""Finding run folders under a path and reading what they hold, as far as it goes."""

from __future__ import annotations

import dataclasses
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

import pandas as pd

from gaitlab import config as config_module
from gaitlab import style_map
from gaitlab.errors import GaitlabError
from gaitlab.plots.curves import EVALUATION_PANELS, LEARNING_CURVES, PROGRESS_SAMPLES
from gaitlab.runs import (EVAL_GRID, EVAL_METRICS, EVAL_ROBUSTNESS, EVAL_STEPS, STUDY_FILE, RunPaths, read_csv,
                          read_status)
from gaitlab.schema import Config

SHIPPED = "policy"  # the state of a folder with a model but no run status: a shipped policy


@dataclass
class RunData:
    """One run folder's contents, as far as they go."""

    paths: RunPaths
    config: Config
    state: str  # status.json's state; "" when it has none
    samples: Optional[int]  # timesteps trained so far (status.json, else the last logged episode)
    episodes: pd.DataFrame  # episodes.csv; empty when nothing is logged yet
    progress: pd.DataFrame  # progress.csv (SB3's statistics per update), samples as "timesteps"; may be empty
    steps: Optional[pd.DataFrame]  # eval/steps.parquet; None when not evaluated
    metrics: Optional[dict[str, Any]]  # eval/metrics.json
    evaluations: pd.DataFrame = dataclasses.field(default_factory=pd.DataFrame)  # eval.csv; may be empty
    grid: pd.DataFrame = dataclasses.field(default_factory=pd.DataFrame)  # eval/grid.csv; may be empty
    robustness: Optional[dict[str, Any]] = None  # eval/robustness.json (gaitlab eval --robustness)

    @property
    def seed(self) -> int:
        return self.config.train.seed


def plot_sets(path: Path) -> list[tuple[str, list[RunPaths]]]:
    """(subfolder name, runs) of each set `plot_path` draws; a single set gets the name ""."""
    if RunPaths(path).exists() or (path / STUDY_FILE).is_file():
        return [("", find_runs(path))]
    studies: list[Path] = []
    loose: list[RunPaths] = []
    _collect(path, studies, loose)
    sets = [(str(study.relative_to(path)), find_runs(study)) for study in studies]
    if loose:
        sets.append(("", loose))
    return [("", runs) for _, runs in sets] if len(sets) == 1 else sets


def find_runs(folder: Path) -> list[RunPaths]:
    """The run folders (holding config.yaml) in and below `folder`, by path; a run's own subfolders are not searched."""
    if RunPaths(folder).exists():
        return [RunPaths(folder)]
    return [run for child in _subfolders(folder) for run in find_runs(child)]


def _collect(folder: Path, studies: list[Path], loose: list[RunPaths]) -> None:
    for child in _subfolders(folder):
        if RunPaths(child).exists():
            loose.append(RunPaths(child))
        elif (child / STUDY_FILE).is_file():
            studies.append(child)
        else:
            _collect(child, studies, loose)


def _subfolders(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith("."))


def load_run(paths: RunPaths) -> Optional[RunData]:
    """A run's config, logs and evaluation, as far as they go; None (after one warning line) when
    its config is unreadable or it has logged nothing yet."""
    try:
        cfg = config_module.load(paths.config)
    except GaitlabError as error:
        _warn(f"skipping {paths.root}: {error}")
        return None
    episodes = _read_log(paths.episodes, "learning curves", ["timesteps", *(column for column, _ in LEARNING_CURVES)])
    progress = _read_log(paths.progress, "PPO statistics", [PROGRESS_SAMPLES]).rename(
        columns={PROGRESS_SAMPLES: "timesteps"})
    steps, result = _read_evaluation(paths)
    grid = _read_log(paths.eval / EVAL_GRID, "style map", list(style_map.STYLE_MAP_COLUMNS))
    evaluations = _read_log(paths.eval_csv, "evaluations during training",
                            ["timesteps", "wall_s", "walks", "clearance", "stride_period", *(column for column, _, _ in EVALUATION_PANELS)])
    if episodes.empty and steps is None and grid.empty:
        _warn(f"skipping {paths.root}: no episodes logged and no evaluation yet")
        return None
    status = read_status(paths)
    if not status and paths.status.is_file():
        _warn(f"{paths.status}: unreadable; its run's state and samples are taken from its logs")
    samples = status.get("timesteps", int(episodes["timesteps"].max()) if len(episodes) else None)
    # A shipped policy (assets/policies/NAME) has a model but no status of a run in progress.
    state = str(status.get("state", SHIPPED if paths.model.is_file() and not paths.status.is_file() else ""))
    return RunData(paths, cfg, state, samples, episodes, progress, steps, result, evaluations, grid,
                   _read_json(paths.eval / f"{EVAL_ROBUSTNESS}.json", "robustness columns"))


def _read_log(path: Path, figures: str, needed: Sequence[str]) -> pd.DataFrame:
    """A run's CSV log, or an empty frame (after one warning line naming the `figures` left out)
    when it is unreadable or lacks the `needed` columns."""
    if not path.is_file():
        return pd.DataFrame()
    try:
        frame = read_csv(path)
    except GaitlabError as error:
        _warn(f"{path}: {figures} left out: {error}")
        return pd.DataFrame()
    missing = sorted(set(needed) - set(frame.columns))
    if not frame.empty and missing:
        _warn(f"{path}: {figures} left out: it lacks columns {missing}")
        return pd.DataFrame()
    return frame


def _read_evaluation(paths: RunPaths) -> tuple[Optional[pd.DataFrame], Optional[dict[str, Any]]]:
    steps_file, metrics_file = paths.eval / EVAL_STEPS, paths.eval / EVAL_METRICS
    if not steps_file.is_file():
        return None, None
    try:
        steps = pd.read_parquet(steps_file)
        result = json.loads(metrics_file.read_text()) if metrics_file.is_file() else None
    except (OSError, ValueError) as error:
        _warn(f"{paths.eval}: evaluation left out: {str(error).splitlines()[0]}")
        return None, None
    return steps, result


def _read_json(path: Path, what: str) -> Optional[dict[str, Any]]:
    """A JSON file of the run, or None (after one warning line naming `what` is left out) when unreadable."""
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as error:
        _warn(f"{path}: {what} left out: {str(error).splitlines()[0]}")
        return None


def _warn(message: str) -> None:
    print(f"gaitlab: warning: {message}", file=sys.stderr)
