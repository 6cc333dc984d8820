"""Each foot's mean swing peak and the mean pelvis velocity of an evaluation: the quantities the notes
measured for MuJoCo Playground's shipped Berkeley Humanoid policy (../shared/notes/
robots-and-randomization.md, A2), so that a gaitlab policy can be set beside it.

    python docs/scripts/foot_peaks.py RUN/eval/steps.parquet

A swing and its peak are `gaitlab.metrics`' (complete swings that rise 0.01 m or more); the velocity
is the mean over each episode's steps after the warm-up (`metrics.WARMUP_S`), then over the episodes.
"""

import sys

import numpy as np
import pandas as pd

from gaitlab import metrics


def episode_row(episode: pd.DataFrame) -> list[float]:
    """Mean pelvis vx and vy after the warm-up, then each foot's mean swing peak (m)."""
    contact, height = metrics.feet(episode, "contact").astype(bool), metrics.feet(episode, "h_foot")
    walking = episode[episode["t"] >= metrics.WARMUP_S]
    peaks = [metrics.mean_of(metrics.swing_peaks(height[:, [foot]], contact[:, [foot]])) for foot in range(2)]
    return [walking["pelvis_vx"].mean(), walking["pelvis_vy"].mean(), *peaks]


def main(path: str) -> None:
    steps = pd.read_parquet(path)
    rows = np.array([episode_row(episode) for _, episode in steps.groupby("episode", sort=True)])
    vx, vy, left, right = (metrics.mean_of(column) for column in rows.T)
    print(f"{len(rows)} episodes: pelvis velocity ({vx:.3f}, {vy:.3f}) m/s for the command "
          f"({steps['command_vx'].iloc[0]:.3f}, {steps['command_vy'].iloc[0]:.3f}); "
          f"mean swing peak left {left:.4f} m, right {right:.4f} m")


if __name__ == "__main__":
    main(*sys.argv[1:])
