"""Where training runs stand: per run, its samples and the means of its last 64 training episodes
(survival steps, r_I*, r_P), and the same means up to each of the given sample counts.

    python docs/scripts/last_episodes.py RUN [RUN ...] [--at 2000000 4000000]
"""

import argparse
from pathlib import Path

import pandas as pd

RECENT = 64  # episodes, as gaitlab plot's summary counts them


def means(episodes: pd.DataFrame) -> str:
    last = episodes.tail(RECENT)
    return (f"survival {last.survival_steps.mean():.1f}, r_I* {last.imitation_nominal.mean():.3f}, "
            f"r_P {last.performance.mean():.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--at", nargs="*", type=int, default=[], help="sample counts to report the means at")
    args = parser.parse_args()
    for run in args.runs:
        episodes = pd.read_csv(run / "episodes.csv")
        line = f"{run}: {int(episodes.timesteps.max()):,} samples; {means(episodes)}"
        for at in args.at:
            if episodes.timesteps.max() >= at:
                line += f"; to {at:,}: {means(episodes[episodes.timesteps <= at])}"
        print(line)


if __name__ == "__main__":
    main()
