"""The recipe study's screening table (docs/research/recipe.md): python docs/scripts/screening_table.py RUN ...

Per run: mean survival of the 64 training episodes before 1, 2 and 3 M samples; the first
evaluation during training with 600/600 steps in every episode; and the lowest velocity error,
the stride period and the imitation RMSE of the evaluations from then on.
"""

import sys
from pathlib import Path

import pandas as pd

from gaitlab.runs import read_csv

print("| run | survival at 1 M / 2 M / 3 M | first eval 600/600 (samples) | lowest velocity error after it (m/s) "
      "| stride period there (s) | imitation RMSE there (mm) | samples trained |")
print("|---|---|---|---|---|---|---|")
for folder in map(Path, sys.argv[1:]):
    episodes = read_csv(folder / "episodes.csv")
    evaluations = read_csv(folder / "eval.csv") if (folder / "eval.csv").is_file() else pd.DataFrame()
    survival = []
    for mark in (1e6, 2e6, 3e6):
        before = episodes[episodes.timesteps <= mark]
        survival.append(f"{before.survival_steps.tail(64).mean():.0f}" if episodes.timesteps.max() >= mark else "–")
    lasting = evaluations[evaluations.survival_min >= 600] if len(evaluations) else evaluations
    if not len(evaluations):
        cells = ["no evaluations during training", "–", "–", "–"]
    elif len(lasting):
        after = evaluations[evaluations.timesteps >= lasting.timesteps.iloc[0]]
        best = after.loc[after.velocity_error.idxmin()]
        cells = [f"{lasting.timesteps.iloc[0]:,}", f"{best.velocity_error:.3f} at {best.timesteps:,.0f}",
                 f"{best.stride_period:.2f}", f"{1000 * best.imitation_rmse:.1f}"]
    else:
        cells = ["not reached", "–", "–", "–"]
    print(f"| {folder.name} | {' / '.join(survival)} | {' | '.join(cells)} | {episodes.timesteps.max():,} |")
