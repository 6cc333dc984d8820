"""Style- and command-conditioned training: one policy for a range of styles and commands.

Where a style or command key holds a range [low, high] (`style=range`, `command=range`), each
episode draws its value uniformly, and again every `task.resample_every` control steps if that is
set. A style-conditioned policy (`style.observed`) sees the style in STYLE_OBSERVATION_SIZE more
observations; the command is observed already.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from gaitlab.config import COMMAND_KEYS, STYLE_KEYS, CommandConfig, StyleConfig, bounds, is_range
from gaitlab.errors import GaitlabError

STYLE_OBSERVATION_SIZE = len(STYLE_KEYS)
# The observed style is (value - centre) / half-span with these fixed constants, so that the default
# range of conf/style/range.yaml maps to [-1, 1]. Constants rather than a run's own range: an input
# then means the same in every conditioned policy.
STYLE_CENTRE = np.array([0.15, 0.225, 0.81])  # clearance (m), double-support ratio, period (s)
STYLE_HALF_SPAN = np.array([0.07, 0.125, 0.15])


def draw(value: float | list[float], rng: np.random.Generator) -> float:
    """A number as it is; from a range [low, high], a uniform draw."""
    if not is_range(value):
        return float(value)
    low, high = bounds(value)
    return float(rng.uniform(low, high))


def draw_style(style: StyleConfig, rng: np.random.Generator) -> StyleConfig:
    """A fixed style: `style` with every range replaced by a draw from it (no draws if none is a range)."""
    return dataclasses.replace(style, **{key: draw(getattr(style, key), rng) for key in STYLE_KEYS})


def draw_command(command: CommandConfig, rng: np.random.Generator) -> np.ndarray:
    """[vx, vy] (m/s), drawn where the command holds ranges."""
    return np.array([draw(getattr(command, key), rng) for key in COMMAND_KEYS])


def style_observation(style: StyleConfig) -> np.ndarray:
    """The scaled [clearance, double_support_ratio, period] that a conditioned policy observes."""
    return (np.array([getattr(style, key) for key in STYLE_KEYS], dtype=float) - STYLE_CENTRE) / STYLE_HALF_SPAN


def parse_switch(text: str) -> tuple[float, list[str]]:
    """``"6:style.clearance=0.2,style.period=0.72"`` -> ``(6.0, ["style.clearance=0.2", "style.period=0.72"])``:
    from 6 s into the episode on, that style and command (gaitlab render --at)."""
    seconds, _, overrides = text.partition(":")
    try:
        time = float(seconds)
    except ValueError:
        time = math.nan
    keys = [o for o in overrides.split(",") if o]
    if not (math.isfinite(time) and time >= 0) or not keys:
        raise GaitlabError(f"--at {text!r}: write SECONDS:KEY=VALUE[,KEY=VALUE...], e.g. 6:style.clearance=0.2")
    bad = [o for o in keys if not o.split("=", 1)[0].startswith(("style.", "command."))]
    if bad:
        raise GaitlabError(f"--at {text!r}: only style.* and command.* keys can change during an episode")
    return time, keys
