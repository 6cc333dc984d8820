"""The paper's figures from run folders.

The figure functions take DataFrames (or styles) and return matplotlib Figures; they neither show
nor save, and set no global style. `plot_path` finds the runs under a path, groups them into
comparisons (runs that differ only in their seed) and saves every figure their data allow, plus
a summary table of the style metrics.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Mapping, Optional, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import EngFormatter

from gaitlab import config as config_module
from gaitlab import criteria, metrics, reference, style_map
from gaitlab.config import GROUPS, Config, StyleConfig, ranged
from gaitlab.errors import GaitlabError, RunFolderError
from gaitlab.figures import save_figure
from gaitlab.runs import (EVAL_CONFIG, EVAL_GRID, EVAL_METRICS, EVAL_STEPS, STUDY_FILE, RunPaths, read_csv, read_status,
                          write_atomic)

MARK_INTERVAL_S = 1.8  # s between the marks on the pelvis paths (Fig. 5)
FOOT_STRIDES = 2  # strides of the longest period shown in every foot-height panel, after the warm-up
FOOT_PANELS_PER_ROW = 4
PANEL_TITLE_WIDTH = 48  # characters per line of a panel's title
SHIPPED = "policy"  # the state of a folder with a model but no run status: a shipped policy
EMA_SPAN = 0.04  # one EMA span covers this share of a run's episodes, however long it ran
CURVE_POINTS = 200  # samples at which the seeds of a comparison are averaged
SUCCESS_SURVIVAL_STEPS = criteria.SUCCESS_SURVIVAL_STEPS
LEFT, RIGHT = "tab:blue", "tab:red"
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

    @property
    def seed(self) -> int:
        return self.config.train.seed


@dataclass
class Comparison:
    """Runs that differ only in their seed: one line (with a band) per figure."""

    label: str
    runs: list[RunData]

    @property
    def config(self) -> Config:
        return self.runs[0].config

    def evaluation(self) -> Optional[pd.DataFrame]:
        """The longest evaluation episode of the lowest seed that has one."""
        for run in sorted(self.runs, key=lambda r: r.seed):
            if run.steps is not None and not run.steps.empty:
                return longest_episode(run.steps)
        return None


# --- figures --------------------------------------------------------------------------------------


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
        ax.set_title(f"({letter}) {label}: h − Δh = {style.clearance:g} m, Δh/h = {style.double_support_ratio:g}, "
                     f"T = {style.period:g} s", fontsize="medium")
        ax.set_ylabel("reference height (m)")
        ax.set_ylim(0, None)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(0, duration)
    fig.suptitle("Generated gait references for the feet (Fig. 3)")
    return fig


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


# --- curve and episode helpers --------------------------------------------------------------------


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


def default_colors(labels: Sequence[str] | Mapping[str, Any]) -> dict[str, str]:
    """Matplotlib's color cycle, in order of the labels."""
    return {label: f"C{index % 10}" for index, label in enumerate(labels)}


def legend_label(label: str, seeds: Sequence[int]) -> str:
    """A comparison's label with how many runs its line averages: "(3 seeds)", or "(2 runs)" where
    runs repeat a seed (the same command run twice is no second seed)."""
    if len(seeds) < 2:
        return label
    return f"{label} ({len(seeds)} {'seeds' if len(set(seeds)) == len(seeds) else 'runs'})"


def _lines(groups: Sequence["Comparison"], colors: Mapping[str, str], frame: Callable[["RunData"], pd.DataFrame],
           has_data: Callable[[pd.DataFrame], bool]) -> tuple[dict[str, list[pd.DataFrame]], dict[str, str]]:
    """Per comparison with data, `frame` of each run that has some, keyed by its legend label
    (`legend_label` of those runs), and the comparisons' colors under the same keys."""
    curves, line_colors = {}, {}
    for group in groups:
        runs = [run for run in group.runs if has_data(frame(run))]
        if runs:
            key = legend_label(group.label, [run.seed for run in runs])
            curves[key], line_colors[key] = [frame(run) for run in runs], colors[group.label]
    return curves, line_colors


def _letter(index: int) -> str:
    return chr(ord("a") + index)


def _lettered(items: Iterable[Any]) -> Iterator[tuple[str, Any]]:
    return ((_letter(i), item) for i, item in enumerate(items))


# --- comparisons ----------------------------------------------------------------------------------


def comparisons(runs: Sequence[RunData]) -> list[Comparison]:
    """Runs grouped into comparisons, sorted by label.

    Runs are repeats of one comparison only when their whole configs are equal apart from what
    `gaitlab.config.experiment` leaves out (the seed above all). A label names what differs
    between the comparisons: a config group's option (e.g. ``clearance_0.20``) stands for that group's values where it
    settles them; any other difference shows as ``key=value``; when nothing differs, the label is
    ``<style>, <command>, <ablation>``. Shipped policies are labelled by their folders' names.
    """
    groups: dict[tuple, list[RunData]] = {}
    for run in runs:
        groups.setdefault(_experiment_key(run.config), []).append(run)
    members = list(groups.values())
    labels = comparison_labels([group[0].config for group in members])
    # A shipped policy (assets/policies/NAME) is known by its folder's name.
    labels = [", ".join(run.paths.root.name for run in group) if all(run.state == SHIPPED for run in group) else label
              for label, group in zip(labels, members)]
    return sorted((Comparison(label, sorted(group, key=lambda r: r.seed)) for label, group in zip(labels, members)),
                  key=lambda comparison: comparison.label)


def comparison_labels(configs: Sequence[Config]) -> list[str]:
    """One label per config (see `comparisons`); different configs get different labels."""
    flat = [config_module.experiment(cfg, seed=False) for cfg in configs]
    varying = _varying_keys(flat)
    names = {key for key in varying if key.endswith(".name") and key.split(".")[0] in GROUPS}
    shown = sorted((key for key in varying if key in names or not _settled_by_name(key, names, flat)),
                   key=lambda key: key not in names)  # option names first
    if not shown:
        return [f"{cfg.style.name}, {cfg.command.name}, {cfg.ablation.name}" for cfg in configs]
    return [", ".join(str(f[key]) if key in names else f"{key}={f.get(key)}" for key in shown) for f in flat]


def _settled_by_name(key: str, names: set[str], flat: Sequence[dict[str, Any]]) -> bool:
    """Whether the group's option name, where it is shown, tells `key`'s value (equal names, equal values)."""
    name = f"{key.split('.')[0]}.name"
    if name not in names:
        return False
    values: dict[Any, set[str]] = {}
    for f in flat:
        values.setdefault(f.get(name), set()).add(repr(f.get(key)))
    return all(len(seen) == 1 for seen in values.values())


def _experiment_key(cfg: Config) -> tuple:
    return tuple(sorted(config_module.experiment(cfg, seed=False).items(), key=lambda item: item[0]))


def _varying_keys(flat: Sequence[dict[str, Any]]) -> list[str]:
    keys = sorted({key for f in flat for key in f})
    return [key for key in keys if len({repr(f.get(key)) for f in flat}) > 1]


def learning_title(configs: Sequence[Config]) -> str:
    """The paper's title for learning curves that compare these configs."""
    varying = _varying_keys([config_module.experiment(cfg, seed=False) for cfg in configs])
    if any(key.startswith("ablation.") for key in varying):
        return "Learning curves for ablation studies of imitation and normalization (Fig. 11)"
    if any(key.startswith("command.") for key in varying):
        return "Learning curves for different velocity commands (Fig. 4)"
    return "Learning curves (Fig. 4)"


def foot_heights_title(configs: Sequence[Config]) -> str:
    """The paper's title for foot-height curves that compare these configs' styles."""
    varying = set(_varying_keys([config_module.experiment(cfg, seed=False) for cfg in configs]))
    titles = {
        "style.clearance": "Foot height curves for different h − Δh values (Fig. 8)",
        "style.double_support_ratio": "Foot height curves for different double-support spans (Fig. 9)",
        "style.period": "Foot height curves for different gait frequencies (Fig. 10)",
    }
    differing = [title for key, title in titles.items() if key in varying]
    return differing[0] if len(differing) == 1 else "Foot height curves against the references (Fig. 8-10)"


# --- summary table --------------------------------------------------------------------------------

STYLE_SUMMARY_COLUMNS = ("run", "comparison", "seed", "state", "samples", "train_hours", "samples_to_300",
                         "hours_to_300", "samples_to_walk", "hours_to_walk", "walks_at_end", "samples_to_style",
                         "hours_to_style", "in_style_at_end", "eval_episodes",
                         *metrics.METRIC_KEYS)


def summary_table(groups: Sequence[Comparison], root: Path) -> pd.DataFrame:
    """One row per run: where it is (relative to `root`), its comparison, seed, state, samples and
    mean style metrics (blank when it has not been evaluated) beside the style's targets."""
    rows = []
    for group in groups:
        for run in group.runs:
            # The targets come from the config, so they show before any evaluation.
            mean = {**metrics.style_targets(run.config.style), **(run.metrics or {}).get("mean", {})}
            samples_to_success, seconds_to_success = criteria.first_success(run.episodes)
            evaluations = run.evaluations
            walked = evaluations["walks"].astype(bool) if len(evaluations) else pd.Series(dtype=bool)
            styled = criteria.evaluations_in_style(evaluations, run.config.style) if len(evaluations) else walked
            samples_to_walk, seconds_to_walk = criteria.first_evaluation(evaluations, walked)
            samples_to_style, seconds_to_style = criteria.first_evaluation(evaluations, styled)
            rows.append({
                "run": _relative(run.paths.root, root),
                "comparison": group.label,
                "seed": run.seed,
                "state": run.state,
                "samples": run.samples,
                "train_hours": run.episodes["wall_s"].max() / 3600 if len(run.episodes) else None,
                "samples_to_300": samples_to_success,
                "hours_to_300": seconds_to_success / 3600,
                "samples_to_walk": samples_to_walk,
                "hours_to_walk": seconds_to_walk / 3600,
                "walks_at_end": bool(walked.iloc[-1]) if len(walked) else None,
                "samples_to_style": samples_to_style,
                "hours_to_style": seconds_to_style / 3600,
                "in_style_at_end": bool(styled.iloc[-1]) if len(styled) else None,
                "eval_episodes": len(run.metrics["episodes"]) if run.metrics else None,
                **{key: mean.get(key) for key in metrics.METRIC_KEYS},
            })
    return pd.DataFrame(rows, columns=list(STYLE_SUMMARY_COLUMNS))


def summary_markdown(table: pd.DataFrame) -> str:
    """The summary table as Markdown, with the metrics' units."""
    def cell(value: Any) -> str:
        if value is None or (isinstance(value, float) and not np.isfinite(value)):
            return "–"
        if isinstance(value, float):
            return f"{value:.0f}" if value.is_integer() and abs(value) >= 1 else f"{value:.3g}"
        return str(value)

    lines = ["# Style metrics (means over evaluation episodes)", "",
             "| " + " | ".join(table.columns) + " |", "|" + "---|" * len(table.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.astype(object).itertuples(index=False)]
    never = table[table["walks_at_end"].notna() & table["samples_to_walk"].isna()]
    if len(never):
        lines += ["", f"No evaluation during training has walked yet: {', '.join(never['run'])}."]
    lines += ["", "train_hours: training wall-clock until the last logged episode; samples_to_300 and hours_to_300: "
              f"when the mean survival of the last {criteria.RECENT_EPISODES} episodes first reached "
              f"{criteria.SUCCESS_SURVIVAL_STEPS} steps (the paper's success mark). samples_to_walk and "
              "hours_to_walk: the first evaluation during training (eval.csv) in which every episode lasted "
              f"the whole episode and the velocity error was at most {criteria.WALK_VELOCITY_ERROR} m/s; "
              "walks_at_end: whether the last one did. samples_to_style, hours_to_style and in_style_at_end: "
              "the same for walking in style, i.e. also with the clearance within "
              f"{criteria.CLEARANCE_TOLERANCE:g} m of the asked and the stride period within "
              f"{criteria.PERIOD_TOLERANCE:.0%} of T.",
              "", "Units: velocity_error (m/s, step by step after the first 2 s), period_velocity_error (m/s, of "
              "the velocity averaged over each gait period T after 2 s), clearance (m, mean peak foot height per "
              "swing), double_support_fraction (share of steps after 2 s with both feet in contact), "
              "loaded_double_support_fraction (the same with both feet bearing at least "
              f"{metrics.WEIGHT_BEARING_SHARE:.0%} of the weight by floor contact force), "
              "stride_period (s, between touch-downs of a foot), imitation_rmse (m, foot height vs. "
              "reference). Each *_target is what the style asks for: h − Δh, 4 asin(Δh/h) / 2π, T."]
    return "\n".join(lines) + "\n"


def _relative(path: Path, root: Path) -> str:
    try:
        return str(path.relative_to(root)) if path != root else path.name
    except ValueError:
        return str(path)


# --- finding, loading and saving ------------------------------------------------------------------


def plot_path(path: Path | str, out: Path | str | None = None) -> list[Path]:
    """Saves the figures and the summary of a run, a study, or a folder of runs and studies.

    Each study (a folder with study.yaml) is one set of comparisons, the loose runs another; with
    several sets, each goes to its own subfolder of `out` (named after its folder). Figures whose
    data no run has (e.g. pelvis paths before any evaluation) are left out; a run with nothing
    logged is skipped with one warning line on stderr.

    Args:
        path: a run folder (with config.yaml), a study folder, or a folder holding them.
        out: where the files go; PATH/plots by default.

    Returns:
        The files written.

    Raises:
        RunFolderError: `path` is missing or holds no run.
    """
    path = Path(path)
    if not path.is_dir():
        raise RunFolderError(f"{path}: no such run or study folder")
    sets = plot_sets(path)
    if not any(runs for _, runs in sets):
        raise RunFolderError(f"{path}: no gaitlab runs in it (a run folder holds config.yaml)")
    out = Path(out) if out is not None else path / "plots"
    written: list[Path] = []
    for name, found in sets:
        runs = [run for run in (load_run(paths) for paths in found) if run is not None]
        if runs:
            written += save_figures(runs, out / name, root=path)
    return written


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
    evaluations = _read_log(paths.evaluations, "evaluations during training",
                            ["timesteps", "wall_s", "walks", "clearance", "stride_period", *(column for column, _, _ in EVALUATION_PANELS)])
    if episodes.empty and steps is None and grid.empty:
        _warn(f"skipping {paths.root}: no episodes logged and no evaluation yet")
        return None
    status = read_status(paths)
    samples = status.get("timesteps", int(episodes["timesteps"].max()) if len(episodes) else None)
    # A shipped policy (assets/policies/NAME) has a model but no status of a run in progress.
    state = str(status.get("state", SHIPPED if paths.model.is_file() else ""))
    return RunData(paths, cfg, state, samples, episodes, progress, steps, result, evaluations, grid)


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


def save_figures(runs: Sequence[RunData], folder: Path, root: Path) -> list[Path]:
    """Saves every figure that `runs` have data for, and summary.md / summary.csv, into `folder`."""
    groups = comparisons(runs)
    configs = [group.config for group in groups]
    colors = default_colors([group.label for group in groups])  # one color per comparison in every figure
    styles = _distinct_styles(groups)
    written = save_figure(reference_figure(styles), folder / "reference_curves") if styles else []
    def logged(frame: pd.DataFrame) -> bool:
        return not frame.empty

    curves, line_colors = _lines(groups, colors, lambda run: run.episodes, logged)
    if curves:
        written += save_figure(learning_curves_figure(curves, learning_title(configs), line_colors),
                               folder / "learning_curves")
    statistics, line_colors = _lines(groups, colors, lambda run: run.progress, _has_statistics)
    if statistics:
        written += save_figure(ppo_statistics_figure(statistics, "PPO statistics per update", line_colors),
                               folder / "ppo_statistics")
    during, line_colors = _lines(groups, colors, lambda run: run.evaluations, logged)
    if during:
        longest = max(group.config.task.episode_steps for group in groups)
        written += save_figure(evaluations_figure(during, longest, line_colors), folder / "evaluations")
    evaluated = {g.label: g.evaluation() for g in groups}
    evaluated = {label: episode for label, episode in evaluated.items() if episode is not None}
    if evaluated:
        written += save_figure(pelvis_paths_figure(evaluated, colors), folder / "pelvis_paths")
        written += save_figure(foot_heights_figure(evaluated, foot_heights_title(configs), colors), folder / "foot_heights")
    mapped = {run.paths.root.name: (run.grid, run.config.task.episode_steps) for run in runs if not run.grid.empty}
    single = {_relative(run.paths.root, root): (_evaluated_config(run), run.metrics["mean"]) for run in runs
              if run.grid.empty and run.metrics and not ranged(run.config.style) and not ranged(run.config.command)}
    written += style_map.save_style_maps(mapped, single, folder)
    table = summary_table(groups, root)
    write_atomic(folder / "summary.csv", table.to_csv(index=False))
    write_atomic(folder / "summary.md", summary_markdown(table))
    return [*written, folder / "summary.md", folder / "summary.csv"]


def _evaluated_config(run: RunData) -> Config:
    """The config a run's eval/ was written with (eval_config.yaml: the run's, with any overrides)."""
    path = run.paths.eval / EVAL_CONFIG
    return config_module.load(path) if path.is_file() else run.config


def _has_statistics(progress: pd.DataFrame) -> bool:
    """Whether progress.csv logged any update yet (SB3 logs an update's figures with the next rollout)."""
    columns = [column for column, _, _ in PPO_STATISTICS if column in progress]
    return bool(columns) and bool(progress[columns].notna().any().any())


def _distinct_styles(groups: Sequence[Comparison]) -> dict[str, StyleConfig]:
    """Each different style once, by its name (by the comparison's label when two share a name)."""
    styles: dict[str, StyleConfig] = {}
    for group in groups:
        style = group.config.style
        if ranged(style):
            continue  # a conditioned run's style is a range: no one reference to draw
        if style not in styles.values():
            styles[group.label if style.name in styles else style.name] = style
    return styles


def save_snapshot_strip(snapshots: Sequence[Path], titles: Sequence[str], stem: Path) -> list[Path]:
    """Rendered snapshots side by side, one titled panel each (gaitlab render with a schedule)."""
    import imageio.v3 as iio

    images = [iio.imread(snapshot) for snapshot in snapshots]
    height, width = images[0].shape[:2]
    fig = Figure(figsize=(3.2 * len(images), 3.2 * height / width + 0.5), layout="constrained")  # + titles
    for axis, image, title in zip(fig.subplots(1, len(images), squeeze=False)[0], images, titles):
        axis.imshow(image)
        axis.set_axis_off()
        axis.set_title(title, fontsize=9)
    return save_figure(fig, stem)


def _warn(message: str) -> None:
    print(f"gaitlab: warning: {message}", file=sys.stderr)
