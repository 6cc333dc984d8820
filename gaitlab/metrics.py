"""Style metrics: how closely an evaluated gait matches the style that was asked for.

Pure functions of one episode's per-step arrays (control steps in time order, feet as columns
[left, right]) and of the steps DataFrame that `gaitlab.evaluate` writes, where a per-foot
quantity Q is in the columns ``Q_left`` and ``Q_right``. A metric that an episode cannot define
(too short to have a swing, or to last past the warm-up) is NaN, written as null in JSON.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pandas as pd

from gaitlab import reference
from gaitlab.schema import COMMAND_KEYS, STYLE_KEYS, StyleConfig, ranged

SIDES = ("left", "right")  # the order of every per-foot pair

# s; the start from standing still is not yet the gait, so the metrics of every step (velocity error,
# double support, pelvis height) skip it; those of whole swings count every complete swing.
WARMUP_S = 2.0
# Each measured value, then the style's value it is compared with ("next to").
METRIC_KEYS = (
    "survival_steps",
    "velocity_error",
    "period_velocity_error",
    "clearance",
    "clearance_target",
    "double_support_fraction",
    "loaded_double_support_fraction",
    "double_support_fraction_target",
    "stride_period",
    "stride_period_target",
    "imitation_rmse",
    "final_path_error",
    "mean_pelvis_height",
    "peak_lift_speed",
    "peak_drop_speed",
    "landing_speed",
)


# m: an airborne run that never rises this high is a stance foot rocking on its edge, not a step.
# (In the default policy's evaluations such runs last one control step and stay under 3 mm, while
# its steps last 9-11 steps and peak at 0.12 m; counting them halved the clearance and shortened
# the stride period by a sixth.)
MIN_SWING_HEIGHT = 0.01


def swings(contact: np.ndarray, height: np.ndarray) -> list[slice]:
    """The complete swings of one foot.

    A swing is a maximal run of steps out of contact that rises to MIN_SWING_HEIGHT or more. It is
    complete when it begins after a step in contact (lift-off) and ends before one (touch-down); a
    run cut off by the start or the end of the trace is left out, as its peak and its timing are
    unknown.

    Args:
        contact: (n,) whether the foot touches the ground at each step.
        height: (n,) the foot's height (m) at each step.

    Returns:
        Index slices of the airborne steps, from the lift-off step to the last airborne step.
    """
    airborne = ~np.asarray(contact, dtype=bool)
    height = np.asarray(height)
    change = np.diff(airborne.astype(np.int8))
    lift_offs = np.flatnonzero(change == 1) + 1  # first airborne step
    touch_downs = np.flatnonzero(change == -1) + 1  # first step back in contact
    if lift_offs.size:
        touch_downs = touch_downs[touch_downs > lift_offs[0]]
    runs = (slice(start, stop) for start, stop in zip(lift_offs, touch_downs))
    return [run for run in runs if height[run].max() >= MIN_SWING_HEIGHT]


def swing_peaks(height: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """Peak foot height (m) of every complete swing of every foot.

    Args:
        height: (n, feet) foot heights (m).
        contact: (n, feet) foot contacts.
    """
    return np.array([h.max() for h in _per_swing(height, contact, height)])


def clearance(height: np.ndarray, contact: np.ndarray) -> float:
    """Mean peak foot height (m) over the complete swings of both feet; NaN without a swing.

    Compared with the style's h - dh (eq. 11).
    """
    return mean_of(swing_peaks(height, contact))


def stride_period(contact: np.ndarray, height: np.ndarray, time: np.ndarray) -> float:
    """Mean time (s) between successive touch-downs of the same foot, pooled over the feet.

    A touch-down is the first in-contact step after a complete swing. NaN when no foot touched
    down twice. Compared with the style's period T.

    Args:
        contact: (n, feet) foot contacts.
        height: (n, feet) foot heights (m).
        time: (n,) time of each step (s).
    """
    contact, height, time = np.asarray(contact), np.asarray(height), np.asarray(time)
    intervals = [np.diff([time[s.stop] for s in swings(contact[:, foot], height[:, foot])])
                 for foot in range(contact.shape[1])]
    return mean_of(np.concatenate(intervals))


def peak_lift_speed(velocity: np.ndarray, contact: np.ndarray, height: np.ndarray) -> float:
    """Mean over the complete swings of both feet of the fastest upward foot velocity (m/s): how
    quickly the feet go up (Sec. IV-C, Fig. 10). NaN without a swing.

    Args:
        velocity: (n, feet) foot vertical velocities (m/s, up positive).
        contact: (n, feet) foot contacts.
        height: (n, feet) foot heights (m).
    """
    return mean_of(np.array([v.max() for v in _per_swing(velocity, contact, height)]))


def peak_drop_speed(velocity: np.ndarray, contact: np.ndarray, height: np.ndarray) -> float:
    """Mean over the complete swings of the fastest downward foot speed (m/s, down positive): how
    quickly the feet come down (Fig. 10). Arguments as `peak_lift_speed`."""
    return mean_of(np.array([-v.min() for v in _per_swing(velocity, contact, height)]))


def landing_speed(velocity: np.ndarray, contact: np.ndarray, height: np.ndarray) -> float:
    """Mean downward foot speed (m/s) at the last airborne step before each touch-down: how hard the
    feet land (Sec. IV-C, Fig. 9); negative where the foot origin is still rising at that
    step. Arguments as `peak_lift_speed`."""
    return mean_of(np.array([-v[-1] for v in _per_swing(velocity, contact, height)]))


def _per_swing(values: np.ndarray, contact: np.ndarray, height: np.ndarray) -> list[np.ndarray]:
    """`values` (n, feet) during each complete swing of each foot."""
    values, contact, height = np.asarray(values), np.asarray(contact), np.asarray(height)
    return [values[s, foot] for foot in range(values.shape[1]) for s in swings(contact[:, foot], height[:, foot])]


def mean_pelvis_height(height: np.ndarray, time: np.ndarray, warmup: float = WARMUP_S) -> float:
    """Mean pelvis height (m) over the steps after `warmup` (s): part of the whole-body posture that
    a style changes (Sec. IV-C, Fig. 7-8). NaN without such steps."""
    return mean_of(np.asarray(height)[np.asarray(time) > warmup])


def double_support_fraction(contact: np.ndarray, time: np.ndarray, warmup: float = WARMUP_S) -> float:
    """Share of the steps after `warmup` (s) with both feet in contact; NaN without such steps.

    Compared with the reference's 4 asin(dh/h) / 2 pi (Sec. III-C).

    Args:
        contact: (n, feet) foot contacts.
        time: (n,) time of each step (s).
        warmup: steps at or before this time (s) are left out.
    """
    both = np.asarray(contact, dtype=bool).all(axis=1)
    return mean_of(both[np.asarray(time) > warmup])


# Share of the robot's weight from which a foot counts as bearing load, for the force-based double
# support: a foot that touches the floor with its edge while the other carries the robot is not
# standing on it (geometric contact counts it from a few millimetres up).
WEIGHT_BEARING_SHARE = 0.05


def loaded_double_support_fraction(load: np.ndarray, time: np.ndarray, warmup: float = WARMUP_S) -> float:
    """Share of the steps after `warmup` (s) in which both feet bear at least WEIGHT_BEARING_SHARE of
    the robot's weight (floor contact force); NaN without such steps. Arguments as
    `double_support_fraction`, with `load` (n, feet) the share of the weight on each foot."""
    both = (np.asarray(load, dtype=float) >= WEIGHT_BEARING_SHARE).all(axis=1)
    return mean_of(both[np.asarray(time) > warmup])


def velocity_error(velocity: np.ndarray, command: np.ndarray, time: np.ndarray, warmup: float = WARMUP_S) -> float:
    """Mean over the steps after `warmup` (s) of |v_xy - v_c| (m/s, Euclidean norm); NaN without such steps.

    Args:
        velocity: (n, 2) pelvis [vx, vy] (m/s, world frame).
        command: (n, 2) commanded [vx, vy] (m/s), or (2,).
        time: (n,) time of each step (s).
        warmup: steps at or before this time (s) are left out.
    """
    error = np.linalg.norm(np.asarray(velocity) - np.asarray(command), axis=-1)
    return mean_of(error[np.asarray(time) > warmup])


def period_velocity_error(velocity: np.ndarray, command: np.ndarray, time: np.ndarray, period: float,
                          warmup: float = WARMUP_S) -> float:
    """Mean over whole gait periods after `warmup` of |mean v_xy - mean v_c| (m/s); NaN without one.

    A walking pelvis sways within each stride (sideways over the stance foot, faster and slower
    along the path), so `velocity_error` is never zero even at exactly the commanded speed; over a
    whole period the sway cancels, and what is left is how well the gait travels as commanded.

    Args:
        velocity: (n, 2) pelvis [vx, vy] (m/s, world frame).
        command: (n, 2) commanded [vx, vy] (m/s), or (2,).
        time: (n,) time of each control step (s), evenly spaced.
        period: the gait period T (s); consecutive windows of that many steps start after
            `warmup`, and a last, cut-off window is left out.
        warmup: steps at or before this time (s) are left out.
    """
    time = np.asarray(time, dtype=float)
    error = np.broadcast_to(np.asarray(velocity, dtype=float) - np.asarray(command, dtype=float), (len(time), 2))
    error = error[time > warmup]
    steps = max(1, round(period / (time[1] - time[0]))) if len(time) > 1 else 1  # control steps per period
    whole = len(error) // steps
    if not whole:
        return math.nan
    per_period = error[: whole * steps].reshape(whole, steps, 2).mean(axis=1)
    return mean_of(np.linalg.norm(per_period, axis=1))


def final_path_error(position: np.ndarray, command: np.ndarray, time: np.ndarray) -> float:
    """Distance (m) at the episode's last step between the pelvis and the commanded path (eq. 9), the
    command integrated from the origin: the tracking error that added up, though no x-y position is
    observed (claim 2, Fig. 6). NaN for no steps or a command that changed during the episode.

    Args:
        position: (n, 2) pelvis [x, y] (m, world frame; the episode starts at the origin).
        command: (n, 2) commanded [vx, vy] (m/s).
        time: (n,) time of each step (s) since the episode began.
    """
    position, command, time = np.asarray(position), np.asarray(command), np.asarray(time)
    if not len(time) or not np.all(command == command[0]):
        return math.nan
    return float(np.linalg.norm(position[-1] - command[0] * time[-1]))


def imitation_rmse(height: np.ndarray, target: np.ndarray) -> float:
    """sqrt(mean((h_foot - h_ref)^2)) (m) over all steps and both feet; NaN for no steps."""
    error = np.asarray(height) - np.asarray(target)
    return math.sqrt(mean_of(error**2)) if error.size else math.nan


def style_targets(style: StyleConfig) -> dict[str, float]:
    """What the style asks for: peak clearance h - dh (m), double-support share, period T (s); NaN
    for a style of ranges, which asks for no one value."""
    if ranged(style):
        return dict.fromkeys(("clearance_target", "double_support_fraction_target", "stride_period_target"), math.nan)
    return {
        "clearance_target": style.clearance,
        "double_support_fraction_target": float(reference.double_support_fraction(style.double_support_ratio)),
        "stride_period_target": style.period,
    }


# The style and command each step of a steps DataFrame was asked for (a conditioned env draws them per episode).
STYLE_COLUMNS = tuple(f"style_{key}" for key in STYLE_KEYS)
COMMAND_COLUMNS = tuple(f"command_{key}" for key in COMMAND_KEYS)


def style_columns(style: StyleConfig) -> dict[str, float]:
    """A steps row's STYLE_COLUMNS for the style in effect."""
    return {f"style_{key}": float(getattr(style, key)) for key in STYLE_KEYS}


def episode_style(episode: pd.DataFrame) -> StyleConfig:
    """The style one episode's steps were asked for (its STYLE_COLUMNS); an episode that switched
    style asked for several, so its style is the range of each value it held."""
    values = {key: episode[f"style_{key}"].to_numpy(dtype=float) for key in STYLE_KEYS}
    return StyleConfig(name="", **{key: float(v[0]) if np.all(v == v[0]) else [float(v.min()), float(v.max())]
                                   for key, v in values.items()})


def episode_metrics(episode: pd.DataFrame) -> dict[str, float]:
    """All metrics (METRIC_KEYS) of one episode's rows of a steps DataFrame, for the style it was
    asked for (its STYLE_COLUMNS). An episode that switched style has no one target, and no whole
    periods to average over: those are NaN."""
    style = episode_style(episode)
    time = episode["t"].to_numpy()
    contact = feet(episode, "contact").astype(bool)
    height = feet(episode, "h_foot")
    foot_velocity = feet(episode, "v_foot")
    values = {
        "survival_steps": len(episode),
        "velocity_error": velocity_error(episode[["pelvis_vx", "pelvis_vy"]].to_numpy(),
                                         episode[list(COMMAND_COLUMNS)].to_numpy(), time),
        "period_velocity_error": math.nan if ranged(style) else period_velocity_error(
            episode[["pelvis_vx", "pelvis_vy"]].to_numpy(), episode[list(COMMAND_COLUMNS)].to_numpy(), time,
            style.period),
        "clearance": clearance(height, contact),
        "double_support_fraction": double_support_fraction(contact, time),
        # steps.parquet written before loads were recorded has none: NaN
        "loaded_double_support_fraction": (loaded_double_support_fraction(feet(episode, "load"), time)
                                           if "load_left" in episode else math.nan),
        "stride_period": stride_period(contact, height, time),
        "imitation_rmse": imitation_rmse(height, feet(episode, "h_ref")),
        "final_path_error": final_path_error(episode[["pelvis_x", "pelvis_y"]].to_numpy(),
                                             episode[list(COMMAND_COLUMNS)].to_numpy(), time),
        "mean_pelvis_height": mean_pelvis_height(episode["pelvis_z"].to_numpy(), time),
        "peak_lift_speed": peak_lift_speed(foot_velocity, contact, height),
        "peak_drop_speed": peak_drop_speed(foot_velocity, contact, height),
        "landing_speed": landing_speed(foot_velocity, contact, height),
        **style_targets(style),
    }
    return {key: values[key] for key in METRIC_KEYS}


def summarize(steps: pd.DataFrame) -> dict[str, Any]:
    """Metrics of every episode in a steps DataFrame and their means.

    Returns:
        ``{"episodes": [metrics of episode 0, 1, ...], "mean": {...}}`` with the same keys
        (METRIC_KEYS); a mean is over the episodes that define the metric, NaN if none does.
    """
    episodes = [episode_metrics(rows) for _, rows in steps.groupby("episode", sort=True)]
    mean = {key: mean_of(np.array([e[key] for e in episodes], dtype=float)) for key in METRIC_KEYS}
    return {"episodes": episodes, "mean": mean}


def to_json(result: Any) -> str:
    """Metrics as JSON text, NaN written as null (JSON has no NaN)."""
    return json.dumps(_finite_or_none(result), indent=2) + "\n"


def feet(frame: pd.DataFrame, quantity: str) -> np.ndarray:
    """(n, 2) [left, right] values of a per-foot quantity, e.g. ``feet(steps, "h_foot")``."""
    return frame[[f"{quantity}_{side}" for side in SIDES]].to_numpy()


def mean_of(values: np.ndarray) -> float:
    """Mean of the finite values; NaN (without numpy's empty-slice warning) if there are none."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return float(values.mean()) if values.size else math.nan


def _finite_or_none(value: Any) -> Any:
    if isinstance(value, dict):
        return {key: _finite_or_none(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(item) for item in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value
