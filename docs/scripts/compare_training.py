"""Two runs side by side at equal samples: their training episodes and their evaluations.

    python docs/scripts/compare_training.py RUN_A RUN_B [--every 500000]

Per bin of samples (up to the shorter run's end): the mean survival of the training episodes, the
share of them ended by eq. 9's tracking termination and the share that reached the episode's end
(episodes.csv); then the evaluations both runs made at the same samples (eval.csv).
"""

import argparse
from pathlib import Path

import pandas as pd


def episodes_by_bin(run: Path, until: int, every: int) -> pd.DataFrame:
    episodes = pd.read_csv(run / "episodes.csv")
    episodes = episodes[episodes.timesteps <= until]
    bins = episodes.timesteps // every * every / 1e6
    return episodes.groupby(bins).agg(survival=("survival_steps", "mean"),
                                      tracking=("termination", lambda s: (s == "tracking").mean()),
                                      truncated=("truncated", "mean"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs=2, type=Path)
    parser.add_argument("--every", type=int, default=500_000, help="samples per bin")
    args = parser.parse_args()
    until = min(int(pd.read_csv(run / "episodes.csv").timesteps.max()) for run in args.runs)
    for run in args.runs:
        print(f"{run} (training episodes to {until:,} samples, per {args.every:,}; the bins' starts in M):")
        print(episodes_by_bin(run, until, args.every).round(2).T.to_string(), "\n")
    first, second = (pd.read_csv(run / "eval.csv") for run in args.runs)
    both = first.merge(second, on="timesteps", suffixes=("_a", "_b"))
    columns = ["timesteps"] + [f"{key}_{side}" for key in ("survival_steps", "velocity_error", "stride_period")
                               for side in "ab"]
    print("evaluations (a: the first run, b: the second):")
    print(both[columns].round(3).to_string(index=False))


if __name__ == "__main__":
    main()
