"""Curves over training: the learning curves (Fig. 4, 11), PPO's statistics per update and the
evaluations during training, each a Figure from DataFrames, with the EMA smoothing they share."""

from __future__ import annotations

import textwrap
from typing import Any, Mapping, Optional, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.ticker import EngFormatter

from gaitlab import criteria

EMA_SPAN = 0.04  # one EMA span covers this share of a run's episodes, however long it ran


CURVE_POINTS = 200  # samples at which the seeds of a comparison are averaged


SUCCESS_SURVIVAL_STEPS = criteria.SUCCESS_SURVIVAL_STEPS


# (episodes.csv column, axis label) of the learning curves (Fig. 4, 11).
LEARNING_CURVES = (
    ("imitation_nominal", "nominal imitation reward $r^{I*}$"),
    ("performance", "performance reward $r^{P}$"),
    ("survival_steps", "survival steps per episode"),
)


# (progress.csv column, axis label, log scale) of the PPO statistics figure: whether updates stay small.
PPO_STATISTICS = (
    ("train/approx_kl", "approx. KL of an update", True),
    ("train/clip_fraction", "clipped share of samples", False),
    ("train/std", "policy std (mean over actions)", True),
    ("train/learning_rate", "learning rate", True),
)


PROGRESS_SAMPLES = "time/total_timesteps"


# (eval.csv column, axis label, the line a walking policy stays on the right side of) of the evaluations figure.
EVALUATION_PANELS = (
    ("survival_steps", "evaluation survival steps (mean)", None),
    ("velocity_error", "evaluation velocity error (m/s)", criteria.WALK_VELOCITY_ERROR),
)


def learning_curves_figure(
    curves: Mapping[str, Sequence[pd.DataFrame]], title: str, colors: Optional[Mapping[str, str]] = None
) -> Figure:
    """Fig. 4 / 11: nominal imitation reward, performance reward and survival steps against samples.

    Args:
        curves: per comparison label, the episodes.csv of each seed (columns timesteps and LEARNING_CURVES).
        title: the figure's title.
        colors: per label, its color (default: the color cycle in order), to match other figures.

    Each line is the EMA of the per-episode values (mean over the seeds' EMAs with several seeds);
    its band spans the middle half of the raw values near it (one seed) or the seeds' EMAs (several).
    """
    fig = _curves_figure(curves, [(column, label, False) for column, label in LEARNING_CURVES], title, colors)
    axes = fig.axes
    axes[-1].axhline(SUCCESS_SURVIVAL_STEPS, color="0.4", ls=":", lw=1, label=f"{SUCCESS_SURVIVAL_STEPS} steps (9 s)")
    _legend(fig, axes[-1])
    return fig


def ppo_statistics_figure(
    curves: Mapping[str, Sequence[pd.DataFrame]], title: str, colors: Optional[Mapping[str, str]] = None
) -> Figure:
    """PPO's own statistics per update (progress.csv): approx. KL, clipped share, policy std, learning rate.

    Same arguments and smoothing as `learning_curves_figure`, over progress.csv rows with the
    samples in a `timesteps` column. Large KL and clipped shares mean updates far outside PPO's
    trust region, the usual sign of an unstable run.
    """
    fig = _curves_figure(curves, PPO_STATISTICS, title, colors)
    _legend(fig, fig.axes[-1])
    return fig


def _curves_figure(curves: Mapping[str, Sequence[pd.DataFrame]], panels: Sequence[tuple[str, str, bool]], title: str,
                   colors: Optional[Mapping[str, str]]) -> Figure:
    fig = Figure(figsize=(4.3 * len(panels), 4.0), layout="constrained")
    axes = fig.subplots(1, len(panels))
    colors = colors or default_colors(curves)
    positive = np.zeros(len(panels), dtype=bool)  # a log axis needs a positive value to show
    for label, frames in curves.items():
        for index, (ax, (column, _, _)) in enumerate(zip(axes, panels)):
            x, line, low, high = smoothed_curve([f for f in frames if column in f], column)
            ax.fill_between(x, low, high, color=colors[label], alpha=0.2, lw=0)
            ax.plot(x, line, color=colors[label], label=label)
            positive[index] |= bool((line > 0).any())
    for ax, (_, ylabel, log), shown in zip(axes, panels, positive):
        ax.set_xlabel("samples")
        ax.set_ylabel(ylabel)
        ax.set_yscale("log" if log and shown else "linear")
        ax.xaxis.set_major_formatter(EngFormatter())
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    return fig


def evaluations_figure(
    curves: Mapping[str, Sequence[pd.DataFrame]], episode_steps: int, colors: Optional[Mapping[str, str]] = None
) -> Figure:
    """The evaluations during training (eval.csv): mean survival and velocity error, against samples
    (top) and training hours (bottom); filled markers are evaluations that walked.

    Args:
        curves: per comparison label, the eval.csv of each seed.
        episode_steps: the episode length, the survival of an episode that lasts.
        colors: per label, its color (default: the color cycle in order).
    """
    # A panel with nothing measured (no evaluation lasted past the warm-up: no velocity error) is left out.
    panels = [panel for panel in EVALUATION_PANELS
              if any(np.isfinite(frame[panel[0]].to_numpy(dtype=float)).any() for frames in curves.values()
                     for frame in frames)] or list(EVALUATION_PANELS[:1])
    fig = Figure(figsize=(4.5 * len(panels), 7.0), layout="constrained")
    axes = fig.subplots(2, len(panels), squeeze=False)
    colors = colors or default_colors(curves)
    for label, frames in curves.items():
        for index, frame in enumerate(frames):
            walked = frame["walks"].astype(bool).to_numpy()
            for row, x in enumerate((frame["timesteps"].to_numpy(), frame["wall_s"].to_numpy() / 3600)):
                for ax, (column, _, _) in zip(axes[row], panels):
                    y = frame[column].to_numpy(dtype=float)
                    ax.plot(x, y, color=colors[label], lw=1, label=label if index == 0 else None)
                    ax.plot(x[walked], y[walked], "o", color=colors[label], ms=3)
                    ax.plot(x[~walked], y[~walked], "o", mfc="none", color=colors[label], ms=3)
    for row, xlabel in enumerate(("samples", "training hours")):
        for ax, (_, ylabel, limit) in zip(axes[row], panels):
            ax.axhline(limit if limit is not None else episode_steps, color="0.4", ls=":", lw=1)
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
    for ax in axes[0]:
        ax.xaxis.set_major_formatter(EngFormatter())
    fig.suptitle(f"Deterministic evaluations during training (filled: walks, i.e. {episode_steps}/{episode_steps} "
                 f"steps in every episode and velocity error ≤ {criteria.WALK_VELOCITY_ERROR} m/s)", fontsize="medium")
    _legend(fig, axes[0][0], title="one line per run")
    return fig


SMOOTHING_NOTE = "lines: EMA; bands: middle half of the raw values (1 seed) or range over seeds"


LEGEND_WIDTH = 150  # characters of legend text across a figure


def _legend(fig: Figure, ax, title: Optional[str] = SMOOTHING_NOTE) -> None:
    handles, labels = ax.get_legend_handles_labels()
    # Labels name the config keys in which comparisons differ and can be long: wrap them, and put
    # as many side by side as fit.
    labels = [textwrap.fill(label, LEGEND_WIDTH // 2) for label in labels]
    widest = max((len(line) for label in labels for line in label.splitlines()), default=1)
    columns = max(1, min(len(labels), 4, LEGEND_WIDTH // widest))
    fig.legend(handles, labels, loc="outside lower center", ncols=columns, fontsize="small",
               title=title, title_fontsize="small")


def ema(values: np.ndarray, span: float) -> np.ndarray:
    """Exponential moving average with weight 2 / (span + 1) per value, bias-corrected at the start."""
    return pd.Series(np.asarray(values, dtype=float)).ewm(span=span).mean().to_numpy()


def smoothed_curve(frames: Sequence[pd.DataFrame], column: str) -> tuple[np.ndarray, ...]:
    """(samples, line, band low, band high) of one learning curve.

    One seed: the EMA of the per-episode values, banded by the raw values' running quartiles
    (25th to 75th percentile) over one EMA span. Several seeds: the mean of the seeds' EMAs on a
    common sample grid, banded by their min and max; a seed whose log ends early counts only as
    far as it goes. Empty arrays when no frame has values.
    """
    curves = [curve for curve in (_ema_curve(frame, column) for frame in frames) if curve[0].size]
    if not curves:
        return (np.array([]),) * 4
    if len(curves) == 1:
        x, line, values, span = curves[0]
        rolling = pd.Series(values).rolling(int(span), center=True, min_periods=1)
        return x, line, rolling.quantile(0.25).to_numpy(), rolling.quantile(0.75).to_numpy()
    grid = np.linspace(min(c[0][0] for c in curves), max(c[0][-1] for c in curves), CURVE_POINTS)
    stacked = np.array([np.interp(grid, x, line, left=np.nan, right=np.nan) for x, line, _, _ in curves])
    covered = np.isfinite(stacked).any(axis=0)
    grid, stacked = grid[covered], stacked[:, covered]
    return grid, np.nanmean(stacked, axis=0), np.nanmin(stacked, axis=0), np.nanmax(stacked, axis=0)


def _ema_curve(frame: pd.DataFrame, column: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    rows = frame[["timesteps", column]].dropna()
    values = rows[column].to_numpy(dtype=float)
    span = max(1.0, EMA_SPAN * len(values))
    return rows["timesteps"].to_numpy(dtype=float), ema(values, span), values, span


def default_colors(labels: Sequence[str] | Mapping[str, Any]) -> dict[str, str]:
    """Matplotlib's color cycle, in order of the labels."""
    return {label: f"C{index % 10}" for index, label in enumerate(labels)}


def has_statistics(progress: pd.DataFrame) -> bool:
    """Whether progress.csv logged any update yet (SB3 logs an update's figures with the next rollout)."""
    columns = [column for column, _, _ in PPO_STATISTICS if column in progress]
    return bool(columns) and bool(progress[columns].notna().any().any())
