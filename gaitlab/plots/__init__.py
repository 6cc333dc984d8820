"""The paper's figures from run folders.

The figure functions take DataFrames (or styles) and return matplotlib Figures; they neither show
nor save, and set no global style. `plot_path` finds the runs under a path, groups them into
comparisons (runs that differ only in their seed) and saves every figure their data allow, plus
a summary table of the style metrics. The modules: `loading` (finding and reading run folders),
`comparisons` (grouping and labels), `curves` (over training), `episodes` (evaluation episodes),
`summary` (the table).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import pandas as pd

from gaitlab import config as config_module
from gaitlab import style_map
from gaitlab.figures import save_figure
from gaitlab.plots.comparisons import (Comparison, comparison_labels, comparisons, curves_by_legend, distinct_styles,
                                       foot_heights_title, learning_title, legend_label)
from gaitlab.plots.curves import (default_colors, evaluations_figure, has_statistics, learning_curves_figure,
                                  ppo_statistics_figure, smoothed_curve)
from gaitlab.plots.episodes import foot_heights_figure, mark_indices, pelvis_paths_figure, reference_figure
from gaitlab.plots.loading import RunData, find_runs, load_run, plot_sets
from gaitlab.plots.summary import STYLE_SUMMARY_COLUMNS, relative_name, summary_markdown, summary_table
from gaitlab.errors import RunFolderError
from gaitlab.runs import EVAL_CONFIG, write_atomic
from gaitlab.schema import Config, ranged

# The figures, the grouping and the tables, for a notebook: `from gaitlab import plots`.
__all__ = ["Comparison", "RunData", "STYLE_SUMMARY_COLUMNS", "comparison_labels", "comparisons", "curves_by_legend",
           "default_colors", "evaluations_figure", "find_runs", "foot_heights_figure", "foot_heights_title",
           "learning_curves_figure", "learning_title", "legend_label", "load_run", "mark_indices",
           "pelvis_paths_figure", "plot_path", "plot_sets", "ppo_statistics_figure", "reference_figure",
           "save_figures", "smoothed_curve", "summary_markdown", "summary_table"]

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
        RunFolderError: `path` is missing, holds no run, or none of its runs can be read.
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
    if not written:
        raise RunFolderError(f"{path}: none of its runs could be read (see the lines above); nothing plotted")
    return written


def save_figures(runs: Sequence[RunData], folder: Path, root: Path) -> list[Path]:
    """Saves every figure that `runs` have data for, and summary.md / summary.csv, into `folder`."""
    groups = comparisons(runs)
    configs = [group.config for group in groups]
    colors = default_colors([group.label for group in groups])  # one color per comparison in every figure
    styles = distinct_styles(groups)
    written = save_figure(reference_figure(styles), folder / "reference_curves") if styles else []
    def logged(frame: pd.DataFrame) -> bool:
        return not frame.empty

    curves, line_colors = curves_by_legend(groups, colors, lambda run: run.episodes, logged)
    if curves:
        written += save_figure(learning_curves_figure(curves, learning_title(configs), line_colors),
                               folder / "learning_curves")
    statistics, line_colors = curves_by_legend(groups, colors, lambda run: run.progress, has_statistics)
    if statistics:
        written += save_figure(ppo_statistics_figure(statistics, "PPO statistics per update", line_colors),
                               folder / "ppo_statistics")
    during, line_colors = curves_by_legend(groups, colors, lambda run: run.evaluations, logged)
    if during:
        longest = max(group.config.task.episode_steps for group in groups)
        written += save_figure(evaluations_figure(during, longest, line_colors), folder / "evaluations")
    evaluated = {g.label: g.evaluation() for g in groups}
    evaluated = {label: episode for label, episode in evaluated.items() if episode is not None}
    if evaluated:
        written += save_figure(pelvis_paths_figure(evaluated, colors), folder / "pelvis_paths")
        written += save_figure(foot_heights_figure(evaluated, foot_heights_title(configs), colors), folder / "foot_heights")
    mapped = {run.paths.root.name: (run.grid, run.config) for run in runs if not run.grid.empty}
    single = {relative_name(run.paths.root, root): (_evaluated_config(run), run.metrics["mean"]) for run in runs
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
