"""The criteria of success, in one place: whether an evaluation walks, walks in the asked style,
when a run first did, the any-style goals on a grid, and a conditioned policy against fixed-style ones.

Pure functions of the metrics (`gaitlab.metrics`) and of the tables that evaluations write
(eval.csv, grid.csv), so that training (best/, the stopping rule, the progress line), the grid and
the figures judge alike, and drawing needs no evaluator.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
import pandas as pd

from gaitlab import metrics
from gaitlab.progress import RECENT_EPISODES
from gaitlab.schema import COMMAND_KEYS, Config, StyleConfig, ranged

# A conditioned policy at a paper style, against the fixed-style policy of that style (the goal: within 10 %).
COMPARED_METRICS = ("survival_steps", "velocity_error", "clearance", "stride_period")
SINGLE_STYLE_TOLERANCE = 0.10  # share of the fixed-style policy's value
# +1: higher is better, -1: lower is better; being better by any amount is within. The style metrics,
# not listed, must match either way.
BETTER_WHEN = {"survival_steps": +1, "velocity_error": -1}
LISTED_RATIOS = 5  # goals lists the mean double-support fraction per Δh/h up to this many values
WALK_VELOCITY_ERROR = 0.1  # m/s
# "In style": the asked clearance within this many metres (on Cassie's scale: times robot.leg_scale on
# another robot) and the asked period T within this share of it. The period's band rules out a gait
# that touches down twice per reference swing (half of T).
CLEARANCE_TOLERANCE = 0.02  # m
PERIOD_TOLERANCE = 0.05  # share of T
MEASURED_DECIMALS = 9  # a value on a band's edge is inside it, not lost to float error


def walks(result: dict[str, Any], episode_steps: int) -> bool:
    """Whether an evaluation (`summarize`'s result) walked: every episode lasted all `episode_steps`
    steps and the mean velocity error is at most WALK_VELOCITY_ERROR."""
    episodes = result["episodes"]
    error = result["mean"]["velocity_error"]
    return (bool(episodes) and all(e["survival_steps"] >= episode_steps for e in episodes)
            and math.isfinite(error) and error <= WALK_VELOCITY_ERROR)


def clearance_in_style(clearance: Any, asked: Any, leg_scale: float = 1.0) -> Any:
    """Whether a measured clearance (m) is within CLEARANCE_TOLERANCE (times the robot's `leg_scale`)
    of the asked h - dh; numbers or arrays (a grid's columns); an unmeasured (NaN) one is not."""
    return _within(np.asarray(clearance, dtype=float) - asked, CLEARANCE_TOLERANCE * leg_scale)


def period_in_style(stride_period: Any, asked: Any) -> Any:
    """Whether a measured stride period (s) is within PERIOD_TOLERANCE of the asked T; as `clearance_in_style`."""
    return _within(np.asarray(stride_period, dtype=float) - asked, PERIOD_TOLERANCE * np.asarray(asked, dtype=float))


def off_style(result: dict[str, Any], leg_scale: float = 1.0) -> list[str]:
    """What an evaluation's gait has that its asked style has not, one phrase each (none: in style).

    Each asked style is judged on the means of its episodes (one style for a fixed-style run; a
    conditioned run's episodes each ask their own): the clearance and stride period against
    `clearance_in_style` and `period_in_style`. An episode that switched style asks for no one
    style, and an evaluation without a fixed style to compare is off ("no one style asked").
    """
    episodes = pd.DataFrame(result["episodes"], columns=list(metrics.METRIC_KEYS))
    asked = episodes.dropna(subset=["clearance_target", "stride_period_target"])
    if asked.empty:
        return ["no one style asked"]
    misses = []
    for (clearance_target, period_target), group in asked.groupby(["clearance_target", "stride_period_target"]):
        clearance, period = metrics.mean_of(group["clearance"]), metrics.mean_of(group["stride_period"])
        if not clearance_in_style(clearance, clearance_target, leg_scale):
            misses.append(f"clearance {_shown(clearance, '.3f', ' m')} of {clearance_target:.3f}")
        if not period_in_style(period, period_target):
            misses.append(f"stride {_shown(period, '.2f', ' s')} of {period_target:.2f}")
    return misses


def in_style(result: dict[str, Any], episode_steps: int, leg_scale: float = 1.0) -> bool:
    """Whether an evaluation walked (`walks`) in the style it asked for (`off_style` finds nothing), on
    a robot of `leg_scale` (robot.leg_scale)."""
    return walks(result, episode_steps) and not off_style(result, leg_scale)


def walking_phrase(misses: list[str]) -> str:
    """How a walking evaluation stands against its style, given what is off it (`off_style`)."""
    return "walks in style" if not misses else f"walks, off style: {'; '.join(misses)}"


def verdict(result: dict[str, Any], episode_steps: int, leg_scale: float = 1.0) -> str:
    """An evaluation's account in one phrase: whether it walks (`walks`) and is in style (`off_style`),
    and else what fell short, the velocity error left unmeasured where no episode ran past the warm-up."""
    episodes, error = result["episodes"], result["mean"]["velocity_error"]
    if walks(result, episode_steps):
        return walking_phrase(off_style(result, leg_scale))
    lasted = sum(e["survival_steps"] >= episode_steps for e in episodes)
    measured = (f"velocity error {error:.3f} m/s" if math.isfinite(error) else
                f"velocity error unmeasured (no episode ran past the first {metrics.WARMUP_S:g} s)")
    return (f"does not walk: {lasted} of {len(episodes)} episodes lasted all {episode_steps} steps, {measured} "
            f"(walking: all of them, and at most {WALK_VELOCITY_ERROR:g} m/s)")


def evaluations_in_style(evaluations: pd.DataFrame, style: StyleConfig, leg_scale: float = 1.0) -> pd.Series:
    """eval.csv's `in_style` column; where an evaluation was logged before it was recorded (no column,
    or an empty cell), `in_style` of its mean clearance and stride period against a fixed `style`
    (False for a ranged one)."""
    recorded = evaluations["in_style"] if "in_style" in evaluations else pd.Series(np.nan, index=evaluations.index)
    if ranged(style):
        derived = pd.Series(False, index=evaluations.index)
    else:
        derived = (evaluations["walks"].astype(bool)
                   & clearance_in_style(evaluations["clearance"], style.clearance, leg_scale)
                   & period_in_style(evaluations["stride_period"], style.period))
    return recorded.where(recorded.notna(), derived).astype(bool)


def first_evaluation(evaluations: pd.DataFrame, passed: pd.Series) -> tuple[float, float]:
    """(samples, training seconds) of the first evaluation during training (an eval.csv) where
    `passed` (e.g. its `walks`, or `evaluations_in_style`) holds; NaN, NaN if none did."""
    first = evaluations[passed.astype(bool)] if len(evaluations) else evaluations
    if first.empty:
        return math.nan, math.nan
    return float(first["timesteps"].iloc[0]), float(first["wall_s"].iloc[0])


def _shown(value: float, spec: str, unit: str) -> str:
    return f"{value:{spec}}{unit}" if math.isfinite(value) else "unmeasured"


def _within(error: np.ndarray, tolerance: Any) -> Any:
    within = np.abs(error).round(MEASURED_DECIMALS) <= np.round(tolerance, MEASURED_DECIMALS)
    return bool(within) if np.ndim(within) == 0 else within


SUCCESS_SURVIVAL_STEPS = 300  # 9 s: the paper's mark of successful learning (Fig. 4)


def first_success(episodes: pd.DataFrame, threshold: float = SUCCESS_SURVIVAL_STEPS,
                  window: int = RECENT_EPISODES) -> tuple[float, float]:
    """(samples, training seconds) when the mean survival of the last `window` finished episodes
    first reached `threshold`; NaN, NaN if it never did.

    Args:
        episodes: a run's episodes.csv (columns timesteps, wall_s, survival_steps), in log order.
    """
    if len(episodes) < window:
        return math.nan, math.nan
    mean = episodes["survival_steps"].rolling(window).mean().to_numpy()
    reached = np.flatnonzero(mean >= threshold)
    if not reached.size:
        return math.nan, math.nan
    row = episodes.iloc[reached[0]]
    return float(row["timesteps"]), float(row["wall_s"])


def goals(grid: pd.DataFrame, trained: Config) -> list[str]:
    """The any-style goals measured on a grid.csv table of a run trained with `trained`, one line each:
    the share of points that survive every episode, track the command within WALK_VELOCITY_ERROR, hit
    the asked clearance and stride period (clearance_in_style, period_in_style, at the run's robot's
    scale), and do all of these: walk in style (in_style, per point); the double-support fraction by Δh/h."""
    count, episode_steps, leg_scale = len(grid), trained.task.episode_steps, trained.robot.leg_scale

    def share(met: pd.Series, what: str) -> str:
        return f"{what}: {int(met.sum())} of {count} points ({met.mean():.0%})"

    survived = grid.survival_min >= episode_steps
    tracked = grid.velocity_error <= WALK_VELOCITY_ERROR
    clearance = pd.Series(clearance_in_style(grid.clearance, grid.clearance_target, leg_scale), index=grid.index)
    period = pd.Series(period_in_style(grid.stride_period, grid.stride_period_target), index=grid.index)
    lines = [share(survived, f"survive {episode_steps} steps in every episode"),
             share(tracked, f"velocity error <= {WALK_VELOCITY_ERROR:g} m/s")
             + f"; median {grid.velocity_error.median():.3f} m/s",
             share(clearance, f"clearance within {CLEARANCE_TOLERANCE * leg_scale:.3g} m of the asked"),
             share(period, f"stride period within {PERIOD_TOLERANCE:.0%} of the asked"),
             share(survived & tracked & clearance & period, "in style (all four)")]
    measured = grid.dropna(subset=["double_support_fraction"])
    ratios = measured.style_double_support_ratio
    support = "double-support fraction against Δh/h: "
    if ratios.nunique() > 1:
        support += f"slope {np.polyfit(ratios, measured.double_support_fraction, 1)[0]:+.2f}"
    else:
        support += "no slope (measured at fewer than two Δh/h)"
    by_ratio = measured.groupby("style_double_support_ratio").double_support_fraction.mean()
    if 0 < len(by_ratio) <= LISTED_RATIOS:
        support += " (" + ", ".join(f"{ratio:g}: {fraction:.3f}" for ratio, fraction in by_ratio.items()) + ")"
    lines.append(support)
    return lines


def within_single_style(metric: str, conditioned: float, single: float) -> bool:
    """Whether the conditioned policy's `metric` is within SINGLE_STYLE_TOLERANCE of the fixed-style
    policy's, or better (BETTER_WHEN); False if either is unmeasured (NaN)."""
    difference = conditioned - single
    return bool(BETTER_WHEN.get(metric, 0) * difference > 0 or abs(difference) <= SINGLE_STYLE_TOLERANCE * abs(single))


def single_style_comparison(grid: pd.DataFrame, single: Mapping[str, tuple[Config, Mapping[str, float]]]) -> pd.DataFrame:
    """The conditioned policy's grid beside fixed-style policies: one row per policy whose style and
    command is a point of `grid`, with each COMPARED_METRICS at that point (`*_any`), the fixed-style
    policy's mean (`*_single`) and whether the first is within SINGLE_STYLE_TOLERANCE of the second
    or better (`within_single_style`).

    Args:
        grid: a conditioned run's grid.csv.
        single: name -> (the config a fixed-style policy was evaluated with, its mean metrics).
    """
    rows = []
    for name, (cfg, mean) in single.items():
        command = [getattr(cfg.command, key) for key in COMMAND_KEYS]
        point = {**metrics.style_columns(cfg.style), **dict(zip(metrics.COMMAND_COLUMNS, command))}
        at = np.logical_and.reduce([np.isclose(grid[column], value) for column, value in point.items()])
        if not at.any():
            continue
        measured = grid[at].iloc[0]
        row = {"policy": name, **point}
        for metric in COMPARED_METRICS:
            single_value = math.nan if mean[metric] is None else float(mean[metric])  # metrics.json: NaN as null
            row[f"{metric}_any"], row[f"{metric}_single"] = float(measured[metric]), single_value
            row[f"{metric}_within"] = within_single_style(metric, row[f"{metric}_any"], row[f"{metric}_single"])
        rows.append(row)
    columns = ["policy", *metrics.STYLE_COLUMNS, *metrics.COMMAND_COLUMNS,
               *[f"{metric}_{side}" for metric in COMPARED_METRICS for side in ("any", "single", "within")]]
    return pd.DataFrame(rows, columns=columns)
