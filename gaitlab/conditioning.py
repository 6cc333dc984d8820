"""Style- and command-conditioned training: one policy for a range of styles and commands.

Where a style or command key holds a range [low, high] (`style=range`, `command=range`), each
episode draws its value uniformly, and again every `task.resample_every` control steps if that is
set. A style-conditioned policy (`style.observed`) sees the style in STYLE_OBSERVATION_SIZE more
observations; the command is observed already.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from gaitlab.schema import COMMAND_KEYS, STYLE_KEYS, CommandConfig, StyleConfig, bounds, is_range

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


def with_values(style: StyleConfig, command: np.ndarray, values: dict[str, float]) -> tuple[StyleConfig, np.ndarray]:
    """The style and command with the named values replaced, e.g. ``{"style.period": 0.72}``; the rest kept."""
    style = dataclasses.replace(style, **{key.split(".", 1)[1]: value for key, value in values.items()
                                          if key.startswith("style.")})
    command = np.array([values.get(f"command.{key}", value) for key, value in zip(COMMAND_KEYS, command)], dtype=float)
    return style, command
