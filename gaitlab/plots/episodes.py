"""Figures of evaluation episodes: the references (Fig. 3), the pelvis paths (Fig. 5) and the foot
heights against their references (Fig. 8-10), and the helpers that window the episodes."""

from __future__ import annotations

import math
import textwrap
from typing import Any, Iterable, Iterator, Mapping, Optional

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from gaitlab import metrics, reference
from gaitlab.plots.curves import default_colors
from gaitlab.schema import StyleConfig

LEFT, RIGHT = "tab:blue", "tab:red"  # the feet's colors


MARK_INTERVAL_S = 1.8  # s between the marks on the pelvis paths (Fig. 5)


FOOT_STRIDES = 2  # strides of the longest period shown in every foot-height panel, after the warm-up


FOOT_PANELS_PER_ROW = 4


PANEL_TITLE_WIDTH = 48  # characters per line of a panel's title
REFERENCE_TITLE_WIDTH = 80  # the same for the reference figure's full-width panels


def reference_figure(styles: Mapping[str, StyleConfig]) -> Figure:
    """Fig. 3: each style's reference foot heights (eq. 11-12, phi0 = 0) over two periods, double support shaded."""
    fig = Figure(figsize=(7.0, 1.0 + 2.0 * len(styles)), layout="constrained")
    axes = fig.subplots(len(styles), 1, sharex=True, squeeze=False)[:, 0]
    duration = 2.0 * max(style.period for style in styles.values())
    time = np.linspace(0.0, duration, 1000)
    for ax, (letter, (label, style)) in zip(axes, _lettered(styles.items())):
        heights = reference.reference_heights(time, style)
        ax.fill_between(time, 0, style.clearance * 1.1, where=(heights == 0).all(axis=1), color="0.9", lw=0,
                        label="double support")
        ax.plot(time, heights[:, 0], color=LEFT, label="left foot")
        ax.plot(time, heights[:, 1], color=RIGHT, label="right foot")
        ax.set_title(textwrap.fill(f"({letter}) {label}: h − Δh = {style.clearance:g} m, Δh/h = "
                                   f"{style.double_support_ratio:g}, T = {style.period:g} s", REFERENCE_TITLE_WIDTH),
                     fontsize="medium")
        ax.set_ylabel("reference height (m)")
        ax.set_ylim(0, None)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(0, duration)
    fig.suptitle("Generated gait references for the feet (Fig. 3)")
    return fig


def pelvis_paths_figure(episodes: Mapping[str, pd.DataFrame], colors: Optional[Mapping[str, str]] = None) -> Figure:
    """Fig. 5: pelvis x-y path of one evaluation episode per comparison, marks every 1.8 s, commanded path dashed.

    Args:
        episodes: per comparison label, one evaluation episode's steps rows.
        colors: per label, its color (default: the color cycle in order).
    """
    fig = Figure(figsize=(6.5, 6.0), layout="constrained")
    ax = fig.subplots()
    colors = colors or default_colors(episodes)
    for label, episode in episodes.items():
        color = colors[label]
        time = episode["t"].to_numpy()
        ax.plot(episode["pelvis_x"], episode["pelvis_y"], color=color, label=label)
        marks = mark_indices(time, MARK_INTERVAL_S)
        ax.plot(episode["pelvis_x"].iloc[marks], episode["pelvis_y"].iloc[marks], "o", color=color, ms=4)
        command = episode[["command_vx", "command_vy"]].to_numpy()[0]
        commanded = np.outer([0.0, time[-1]], command)  # the integrated command of eq. 9, from the start
        ax.plot(commanded[:, 0], commanded[:, 1], color=color, ls="--", lw=1)
    ax.plot(0, 0, "k+", ms=10)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    handles += [Line2D([], [], color="0.4", ls="--", lw=1, label="commanded path"),
                Line2D([], [], color="0.4", marker="o", ls="", ms=4, label=f"every {MARK_INTERVAL_S:g} s"),
                Line2D([], [], color="k", marker="+", ls="", ms=10, label="start")]
    ax.legend(handles=handles, fontsize="small")
    fig.suptitle("Pelvis positions tracking the velocity commands (Fig. 5)")
    return fig


def foot_heights_figure(
    episodes: Mapping[str, pd.DataFrame], title: str, colors: Optional[Mapping[str, str]] = None
) -> Figure:
    """Fig. 8-10: foot heights against the reference, one panel per comparison on the same axes
    (FOOT_STRIDES strides of the longest period), and a last panel of the left foot's height
    against its vertical velocity.

    Args:
        episodes: per comparison label, one evaluation episode's steps rows.
        title: the figure's title.
        colors: per label, its color in the last panel (default: the color cycle in order).
    """
    colors = colors or default_colors(episodes)
    length = FOOT_STRIDES * max(float(episode["style_period"].max()) for episode in episodes.values())
    shown = {label: episode[foot_window(episode["t"].to_numpy(), length)] for label, episode in episodes.items()}
    panels = len(episodes) + 1
    columns = min(panels, FOOT_PANELS_PER_ROW)
    rows = math.ceil(panels / columns)
    fig = Figure(figsize=(4.3 * columns, 3.8 * rows), layout="constrained")
    grid = fig.subplots(rows, columns, squeeze=False).ravel()
    for unused in grid[panels:]:
        unused.set_axis_off()
    axes = grid[:panels]
    for ax in axes[1:-1]:  # the same height scale; each x axis spans `length` s
        ax.sharey(axes[0])
    lettered = list(_lettered(shown.items()))
    for ax, (letter, (label, steps)) in zip(axes, lettered):
        for side, color in zip(metrics.SIDES, (LEFT, RIGHT)):
            ax.plot(steps["t"], steps[f"h_ref_{side}"], color=color, ls="--", lw=1, label=f"{side} reference")
            ax.plot(steps["t"], steps[f"h_foot_{side}"], color=color, label=f"{side} foot")
        ax.set_title(textwrap.fill(f"({letter}) {label}", PANEL_TITLE_WIDTH), fontsize="medium")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("foot height (m)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize="small")
    phase_ax = axes[-1]
    for letter, (label, steps) in lettered:
        phase_ax.plot(steps["v_foot_left"], steps["h_foot_left"], color=colors[label], label=f"({letter}) {label}")
    phase_ax.set_title(f"({_letter(len(lettered))}) left foot: height vs. vertical velocity", fontsize="medium")
    phase_ax.set_xlabel("foot vertical velocity (m/s)")
    phase_ax.set_ylabel("foot height (m)")
    phase_ax.grid(alpha=0.3)
    phase_ax.legend(fontsize="small")
    fig.suptitle(title)
    return fig


def longest_episode(steps: pd.DataFrame) -> pd.DataFrame:
    """The rows of the episode with the most steps (the first such)."""
    lengths = steps.groupby("episode", sort=True).size()
    return steps[steps["episode"] == lengths.idxmax()]


def mark_indices(time: np.ndarray, interval: float) -> np.ndarray:
    """Indices of the steps nearest to interval, 2 interval, ... (s) within `time`."""
    marks = np.arange(interval, time[-1] + 1e-9, interval)
    return np.unique(np.abs(time[None, :] - marks[:, None]).argmin(axis=1)) if marks.size else np.array([], int)


def foot_window(time: np.ndarray, length: float) -> np.ndarray:
    """Which steps a foot-height panel shows: `length` s after the warm-up when the episode lasts
    that long, else its first `length` s."""
    start = metrics.WARMUP_S if time[-1] >= metrics.WARMUP_S + length else 0.0
    return (time > start) & (time <= start + length)


def _letter(index: int) -> str:
    return chr(ord("a") + index)


def _lettered(items: Iterable[Any]) -> Iterator[tuple[str, Any]]:
    return ((_letter(i), item) for i, item in enumerate(items))
