"""A conditioned policy evaluated over a grid of styles and commands: RUN/eval/grid.csv.

Each grid point is the run's config with fixed values (`style.clearance=...` etc.), the config that
`gaitlab eval RUN KEY=VALUE ...` loads, and evaluated in a few deterministic episodes. The grid
holds the paper's values and their midpoints; `random_points` draws points off it, anywhere in the
run's ranges, and `goals` measures the any-style goals (docs/conditioning.md) on either table.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from gaitlab import conditioning, criteria, metrics, rollout_config
from gaitlab import config as config_module
from gaitlab.errors import GaitlabError
from gaitlab.progress import Progress
from gaitlab.rules import validate
from gaitlab.runs import EVAL_GRID, EVAL_GRID_SOURCE, EVAL_OFF_GRID, open_run, write_atomic
from gaitlab.schema import COMMAND_KEYS, STYLE_KEYS, Config, bounds, is_range, ranged

# The grid's values where the run trained on a range: the paper's styles (Fig. 7-10) and the midpoints
# between them, and its three commands (Fig. 4-6). Values outside the run's range are left out.
GRID_STYLE_VALUES = {
    "clearance": (0.12, 0.16, 0.20),
    "double_support_ratio": (0.2, 0.25, 0.3),
    "period": (0.72, 0.78, 0.84),
}
GRID_COMMANDS = ((0.6, 0.0), (0.0, 0.3), (-0.4, -0.2))  # m/s

RANDOM_POINT_DECIMALS = 3  # drawn values are rounded to mm, ms and 0.001 of Δh/h, then kept inside the range

GRID_COLUMNS = (*metrics.STYLE_COLUMNS, *metrics.COMMAND_COLUMNS, "episodes", "survival_min", "walks",
                "in_style", *metrics.METRIC_KEYS)


def grid_points(cfg: Config) -> list[dict[str, float]]:
    """The grid's points for a run's config: ``{"style.clearance": 0.12, ..., "command.vy": 0.0}`` each.

    A fixed key keeps its value; a ranged style key takes the GRID_STYLE_VALUES inside its range (its
    midpoint if none is), a ranged command the GRID_COMMANDS inside it (the range's centre if none is).
    """
    axes = []
    for key in STYLE_KEYS:
        axes.append([{f"style.{key}": value} for value in _values(getattr(cfg.style, key), GRID_STYLE_VALUES[key])])
    command = [getattr(cfg.command, key) for key in COMMAND_KEYS]
    if any(is_range(value) for value in command):
        inside = [c for c in GRID_COMMANDS if all(_inside(v, value) for v, value in zip(c, command))]
        commands = inside or [tuple(_midpoint(value) for value in command)]
    else:
        commands = [tuple(command)]
    axes.append([{f"command.{key}": v for key, v in zip(COMMAND_KEYS, c)} for c in commands])
    return [{k: v for part in combination for k, v in part.items()} for combination in itertools.product(*axes)]


def random_points(cfg: Config, count: int, seed: int = 0) -> list[dict[str, float]]:
    """`count` points off the grid, drawn as training draws them (uniformly from each ranged key, the
    rest fixed) from a generator seeded with `seed`; keyed like `grid_points`."""
    rng = np.random.default_rng(seed)
    points = []
    for _ in range(count):
        style = conditioning.draw_style(cfg.style, rng)
        command = conditioning.draw_command(cfg.command, rng)
        drawn = {**{("style", key): getattr(style, key) for key in STYLE_KEYS},
                 **{("command", key): value for key, value in zip(COMMAND_KEYS, command)}}
        points.append({f"{group}.{key}": _rounded_inside(value, getattr(getattr(cfg, group), key))
                       for (group, key), value in drawn.items()})
    return points


def at_point(cfg: Config, point: dict[str, float]) -> Config:
    """`cfg` with a point's values (keyed like `grid_points`), validated: for a point inside the run's
    ranges (as `grid_points` and `random_points` give), the config that loading the run with the point's
    ``key=value`` overrides gives, without its YAML and OmegaConf round trip (about 0.3 s a point)."""
    sections = {}
    for dotted, value in point.items():
        section, key = dotted.split(".")
        sections.setdefault(section, {})[key] = float(value)
    cfg = dataclasses.replace(cfg, **{section: dataclasses.replace(getattr(cfg, section), **values)
                                      for section, values in sections.items()})
    validate(cfg)
    return cfg


@dataclass
class GridEvaluation:
    """What `evaluate_grid` measured: the table, where it wrote grid.csv, and the goals on the table."""

    table: pd.DataFrame
    path: Path
    goals: list[str]


def evaluate_grid(run: Path | str, episodes: int = 3, out: Path | str | None = None,
                  checkpoint: Path | str | None = None, off_grid: int | None = None,
                  overrides: Sequence[str] = ()) -> GridEvaluation:
    """Evaluates a run's policy at every grid point and writes grid.csv (GRID_COLUMNS, one row per point)
    and grid.json (which model it evaluated: path, samples, sha256; the code's version, which points
    (the grid, or how many drawn), the `goals` measured).

    Args:
        run: the run folder (usually a conditioned one: `style=range`, `command=range`).
        episodes: deterministic episodes per point (reset seeds 0, 1, ...).
        out: the folder to write; RUN/eval by default.
        checkpoint: a model file to evaluate instead of the run's own (e.g. RUN/best/model.zip).
        off_grid: evaluate this many `random_points` (seed 0) instead of the grid, by default into
            RUN/eval/off_grid.
        overrides: refused: the grid sets the style and command at each point itself.
    """
    # MuJoCo and torch only here, so that reading grid.csv (gaitlab plot) needs neither.
    from gaitlab.envs.biped import SineGaitEnv
    from gaitlab.envs.robot import build_model
    from gaitlab.evaluate import check_episodes, provenance, rollouts
    from gaitlab.policies import load

    check_episodes(episodes)
    if overrides:
        raise GaitlabError(f"{overrides[0]}: the grid evaluates the policy at its own points; leave out overrides")
    if off_grid is not None and off_grid < 1:
        raise GaitlabError(f"off_grid={off_grid}: evaluate at least 1 point")
    paths = open_run(run)
    trained = config_module.load(paths.config)
    nominal = config_module.load(paths.config, rollout_config.as_deployed([]), allow_groups=True)
    policy, source = load(checkpoint if checkpoint is not None else paths.root, trained.train.device)
    points = grid_points(trained) if off_grid is None else random_points(trained, off_grid)
    if not ranged(trained.style) and not ranged(trained.command):
        print(f"gaitlab: warning: {paths.root} trained at one style and command (no ranges): its grid is that one "
              "point, however many are asked", file=sys.stderr)
    model = build_model(trained.robot, trained.sim)  # every point has the run's physics: compile it once
    progress = Progress(len(points), unit="points")
    rows = []
    try:
        for number, point in enumerate(points, 1):
            cfg = at_point(nominal, point)
            env = SineGaitEnv(cfg, model=model)
            try:
                result = metrics.summarize(rollouts(cfg, policy, range(episodes), env, show_progress=False))
            finally:
                env.close()
            rows.append(_row(cfg, result))
            progress.update(number)
    finally:
        progress.close()
    grid = pd.DataFrame(rows, columns=list(GRID_COLUMNS))
    folder = Path(out or (paths.eval if off_grid is None else paths.eval / EVAL_OFF_GRID))
    measured = criteria.goals(grid, trained)
    write_atomic(folder / EVAL_GRID, grid.to_csv(index=False))
    record = {**provenance(source, [], cfg.dynamics.name), "episodes": episodes,
              "points": "grid" if off_grid is None else f"{off_grid} drawn from the run's ranges, seed 0",
              "goals": measured}
    write_atomic(folder / EVAL_GRID_SOURCE, json.dumps(record, indent=2) + "\n")
    return GridEvaluation(grid, folder / EVAL_GRID, measured)


def _row(cfg: Config, result: dict) -> dict:
    episodes = result["episodes"]
    return {
        **metrics.style_columns(cfg.style),
        **{column: getattr(cfg.command, key) for column, key in zip(metrics.COMMAND_COLUMNS, COMMAND_KEYS)},
        "episodes": len(episodes),
        "survival_min": min(e["survival_steps"] for e in episodes),
        "walks": criteria.walks(result, cfg.task.episode_steps),
        "in_style": criteria.in_style(result, cfg.task.episode_steps, cfg.robot.leg_scale),
        **result["mean"],
    }


def _values(value, grid: tuple[float, ...]) -> list[float]:
    if not is_range(value):
        return [float(value)]
    return [v for v in grid if _inside(v, value)] or [_midpoint(value)]


def _midpoint(value) -> float:
    return sum(bounds(value)) / 2


def _inside(value: float, allowed) -> bool:
    low, high = bounds(allowed)
    return low <= value <= high


def _rounded_inside(value: float, allowed) -> float:
    """A drawn value rounded to RANDOM_POINT_DECIMALS, kept inside its range; a fixed value as it is."""
    if not is_range(allowed):
        return float(value)
    low, high = bounds(allowed)
    return min(max(round(float(value), RANDOM_POINT_DECIMALS), low), high)
