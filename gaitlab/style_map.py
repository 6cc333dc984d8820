"""A conditioned run's style map (from its eval/grid.csv) and its comparison with fixed-style policies.

`style_map_figure` draws asked against measured style over the grid; `save_style_maps` writes it for
each grid-evaluated run of a folder, with the any-style goals (style_map.md) and, where fixed-style
policies were evaluated at grid points, the side-by-side table (style_comparison.md/.csv).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from gaitlab import criteria, reference
from gaitlab.figures import save_figure
from gaitlab.criteria import COMPARED_METRICS, SINGLE_STYLE_TOLERANCE, goals, single_style_comparison
from gaitlab.runs import write_atomic
from gaitlab.schema import Config

GRID_COMMAND_MARKERS = ("o", "s", "^", "D", "v")
# The grid.csv columns the style map reads (a grid written by an older gaitlab may lack others).
STYLE_MAP_COLUMNS = ("command_vx", "command_vy", "survival_min", "walks", "clearance", "clearance_target",
                     "stride_period", "stride_period_target", "style_double_support_ratio",
                     "double_support_fraction", "velocity_error")


def style_map_figure(grid: pd.DataFrame, episode_steps: int, title: str = "") -> Figure:
    """The style map of a conditioned policy (eval/grid.csv): asked against measured clearance, stride
    period and double support, and velocity error, one marker per grid point (shape: command; hollow:
    some episode fell before `episode_steps`)."""
    fig = Figure(figsize=(10.0, 8.5), layout="constrained")
    (clearance, period), (support, velocity) = fig.subplots(2, 2)
    commands = list(dict.fromkeys(zip(grid.command_vx, grid.command_vy)))
    survived = (grid.survival_min >= episode_steps).to_numpy()
    for index, command in enumerate(commands):
        rows = ((grid.command_vx == command[0]) & (grid.command_vy == command[1])).to_numpy()
        marker = GRID_COMMAND_MARKERS[index % len(GRID_COMMAND_MARKERS)]
        label = f"command ({command[0]:g}, {command[1]:g}) m/s"
        for ax, x, y in ((clearance, "clearance_target", "clearance"), (period, "stride_period_target", "stride_period"),
                         (support, "style_double_support_ratio", "double_support_fraction"),
                         (velocity, None, "velocity_error")):
            xs = np.flatnonzero(rows) if x is None else grid[x].to_numpy()[rows]
            ys = grid[y].to_numpy(dtype=float)[rows]
            lasted = survived[rows]
            ax.plot(xs[lasted], ys[lasted], marker, color=f"C{index}", ms=5, ls="none", label=label)
            ax.plot(xs[~lasted], ys[~lasted], marker, mfc="none", color=f"C{index}", ms=5, ls="none")
    _identity(clearance, grid.clearance_target, lambda v: v - criteria.CLEARANCE_TOLERANCE, lambda v: v + criteria.CLEARANCE_TOLERANCE)
    clearance.set(xlabel="asked clearance h − Δh (m)", ylabel="measured clearance (m)",
                  title=f"(a) clearance (band ±{criteria.CLEARANCE_TOLERANCE:g} m)")
    _identity(period, grid.stride_period_target, lambda v: v * (1 - criteria.PERIOD_TOLERANCE),
              lambda v: v * (1 + criteria.PERIOD_TOLERANCE))
    period.set(xlabel="asked period T (s)", ylabel="measured stride period (s)",
               title=f"(b) stride period (band ±{criteria.PERIOD_TOLERANCE:.0%})")
    ratios = np.linspace(grid.style_double_support_ratio.min(), grid.style_double_support_ratio.max(), 50)
    support.plot(ratios, reference.double_support_fraction(ratios), color="0.4", lw=1, label="reference's share")
    support.set(xlabel="asked double-support ratio Δh/h", ylabel="measured double-support fraction",
                title="(c) double support (line: the reference's, 4 asin(Δh/h) / 2π)")
    velocity.axhline(criteria.WALK_VELOCITY_ERROR, color="0.4", ls=":", lw=1)
    velocity.set(xlabel="grid point", ylabel="velocity error (m/s)",
                 title=f"(d) velocity error (dotted: {criteria.WALK_VELOCITY_ERROR} m/s)")
    for ax in (clearance, period, support, velocity):
        ax.grid(alpha=0.3)
    handles, labels = clearance.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize="small",
               title=f"hollow: an episode fell before {episode_steps} steps", title_fontsize="small")
    walking = int(grid.walks.astype(bool).sum())
    fig.suptitle(f"{title + ': ' if title else ''}style map, {walking} of {len(grid)} grid points walk")
    return fig


def _identity(ax, asked: pd.Series, low, high) -> None:
    values = np.linspace(float(asked.min()), float(asked.max()), 2)
    ax.plot(values, values, color="0.4", lw=1)
    ax.fill_between(values, low(values), high(values), color="0.9", lw=0)


def style_comparison_markdown(table: pd.DataFrame, conditioned: str) -> str:
    """`single_style_comparison` as Markdown: each metric as "conditioned / fixed-style", marked when
    the conditioned policy is not within the tolerance."""
    header = ["fixed-style policy", "style (h − Δh, Δh/h, T)", "command (m/s)",
              "survival steps", "velocity error (m/s)", "clearance (m)", "stride period (s)"]
    lines = [f"# {conditioned} at the fixed-style policies' points", "",
             f"Each cell: {conditioned} / the fixed-style policy; ✗ where the first is more than "
             f"{SINGLE_STYLE_TOLERANCE:.0%} off the second (survival and velocity error: worse).", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in table.itertuples(index=False):
        cells = [row.policy, f"{row.style_clearance:g}, {row.style_double_support_ratio:g}, {row.style_period:g}",
                 f"{row.command_vx:g}, {row.command_vy:g}"]
        for metric in COMPARED_METRICS:
            mark = "" if getattr(row, f"{metric}_within") else " ✗"
            cells.append(f"{getattr(row, f'{metric}_any'):.3g} / {getattr(row, f'{metric}_single'):.3g}{mark}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def save_style_maps(mapped: Mapping[str, tuple[pd.DataFrame, Config]],
                    single: Mapping[str, tuple[Config, Mapping[str, float]]], folder: Path) -> list[Path]:
    """Writes each grid-evaluated run's style map and goals into `folder`, and its comparison with the
    fixed-style policies at its grid points; returns the files written.

    Args:
        mapped: run name -> (its grid.csv, the config it was trained with).
        single: fixed-style policy name -> (the config it was evaluated with, its mean metrics).
    """
    written = []
    for name, (grid, trained) in mapped.items():
        stem = "style_map" if len(mapped) == 1 else f"style_map_{name}"
        written += save_figure(style_map_figure(grid, trained.task.episode_steps, name), folder / stem)
        measured = "\n".join(f"- {line}" for line in goals(grid, trained))
        write_atomic(folder / f"{stem}.md", f"# {name}: the any-style goals on eval/grid.csv\n\n{measured}\n")
        written.append(folder / f"{stem}.md")
        table = single_style_comparison(grid, single)
        if table.empty:
            continue
        stem = "style_comparison" if len(mapped) == 1 else f"style_comparison_{name}"
        write_atomic(folder / f"{stem}.csv", table.to_csv(index=False))
        write_atomic(folder / f"{stem}.md", style_comparison_markdown(table, name))
        written += [folder / f"{stem}.md", folder / f"{stem}.csv"]
    return written
