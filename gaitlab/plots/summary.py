"""The summary table of a set of runs: one row per run, its progress to walking and in style, and
its style metrics beside the style's targets."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pandas as pd

from gaitlab import criteria, metrics
from gaitlab.plots.comparisons import Comparison

# From eval/robustness.json (gaitlab eval --robustness), blank without one: the share of all kicks
# survived, and over the directions the least and the median of the largest kick (m/s) and force (N)
# survived at every phase.
ROBUSTNESS_COLUMNS = ("kicks_survived", "largest_kick_least", "largest_force_least", "largest_force_median")
STYLE_SUMMARY_COLUMNS = ("run", "comparison", "seed", "state", "samples", "train_hours", "samples_to_300",
                         "hours_to_300", "samples_to_walk", "hours_to_walk", "walks_at_end", "samples_to_style",
                         "hours_to_style", "in_style_at_end", "eval_episodes",
                         *metrics.METRIC_KEYS, *ROBUSTNESS_COLUMNS)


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
            styled = (criteria.evaluations_in_style(evaluations, run.config.style, run.config.robot.leg_scale)
                      if len(evaluations) else walked)
            samples_to_walk, seconds_to_walk = criteria.first_evaluation(evaluations, walked)
            samples_to_style, seconds_to_style = criteria.first_evaluation(evaluations, styled)
            rows.append({
                "run": relative_name(run.paths.root, root),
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
                **robustness_columns(run.robustness),
            })
    return pd.DataFrame(rows, columns=list(STYLE_SUMMARY_COLUMNS))


def robustness_columns(robustness: dict[str, Any] | None) -> dict[str, float | None]:
    """ROBUSTNESS_COLUMNS of a robustness.json (all None without one)."""
    if not robustness:
        return dict.fromkeys(ROBUSTNESS_COLUMNS)
    directions = robustness["by_direction"].values()
    kicks = [d["kick"] for d in directions if "kick" in d]
    forces = [d["force"] for d in directions if "force" in d]
    shares = list(robustness["kick_survival"].values())
    return {"kicks_survived": float(np.mean(shares)) if shares else None,
            "largest_kick_least": min(kicks, default=None),
            "largest_force_least": min(forces, default=None),
            "largest_force_median": float(np.median(forces)) if forces else None}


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
              f"{criteria.CLEARANCE_TOLERANCE:g} m of the asked (times robot.leg_scale on another robot than Cassie) and the stride period within "
              f"{criteria.PERIOD_TOLERANCE:.0%} of T.",
              "", "Units: velocity_error (m/s, step by step after the first 2 s), period_velocity_error (m/s, of "
              "the velocity averaged over each gait period T after 2 s), clearance (m, mean peak foot height per "
              "swing), double_support_fraction (share of steps after 2 s with both feet in contact), "
              "loaded_double_support_fraction (the same with both feet bearing at least "
              f"{metrics.WEIGHT_BEARING_SHARE:.0%} of the weight by floor contact force), "
              "stride_period (s, between touch-downs of a foot), imitation_rmse (m, foot height vs. "
              "reference). Each *_target is the reference's value at the asked style: h − Δh, 4 asin(Δh/h) / 2π (the share "
              "of a period with both reference feet at 0; a real foot touches down before its reference does), T."]
    return "\n".join(lines) + "\n"


def relative_name(path: Path, root: Path) -> str:
    try:
        return str(path.relative_to(root)) if path != root else path.name
    except ValueError:
        return str(path)
