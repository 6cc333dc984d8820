"""Grouping runs into comparisons (runs that differ only in their seed), their labels, legends and titles."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping, Optional, Sequence

import pandas as pd

from gaitlab import config as config_module
from gaitlab.plots.episodes import longest_episode
from gaitlab.plots.loading import SHIPPED, RunData
from gaitlab.schema import GROUPS, Config, StyleConfig, ranged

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
    """The keys whose values differ between the experiments that hold them (`experiment` leaves out a
    key that changes nothing, e.g. the style curriculum of a paper-style run)."""
    keys = sorted({key for f in flat for key in f})
    return [key for key in keys if len({repr(f[key]) for f in flat if key in f}) > 1]


def learning_title(configs: Sequence[Config]) -> str:
    """The paper's title for learning curves that compare these configs."""
    varying = _varying_keys([config_module.experiment(cfg, seed=False) for cfg in configs])
    if any(key.startswith("ablation.") for key in varying):
        studied = [what for name, what in (("no_imitation", "imitation"), ("unnormalized", "normalization"))
                   if any(cfg.ablation.name == name for cfg in configs)]
        return f"Learning curves for ablation studies of {' and '.join(studied) or 'the reward'} (Fig. 11)"
    differing = [what for prefix, what in (("style.", "styles"), ("command.", "velocity commands"))
                 if any(key.startswith(prefix) for key in varying)]
    return f"Learning curves for different {' and '.join(differing)} (Fig. 4)" if differing else "Learning curves (Fig. 4)"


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


def legend_label(label: str, seeds: Sequence[int]) -> str:
    """A comparison's label with how many runs its line averages: "(3 seeds)", or "(2 runs)" where
    runs repeat a seed (the same command run twice is no second seed)."""
    if len(seeds) < 2:
        return label
    return f"{label} ({len(seeds)} {'seeds' if len(set(seeds)) == len(seeds) else 'runs'})"


def curves_by_legend(groups: Sequence["Comparison"], colors: Mapping[str, str], frame: Callable[["RunData"], pd.DataFrame],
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


def distinct_styles(groups: Sequence[Comparison]) -> dict[str, StyleConfig]:
    """Each different style once, by its name (by the comparison's label when two share a name)."""
    styles: dict[str, StyleConfig] = {}
    for group in groups:
        style = group.config.style
        if ranged(style):
            continue  # a conditioned run's style is a range: no one reference to draw
        if style not in styles.values():
            styles[group.label if style.name in styles else style.name] = style
    return styles
