"""A style curriculum: training starts at the paper's style and moves to the asked one.

From scratch, a style far from the paper's (clearance 0.20 m, dh/h 0.3) is learned as another gait
(a second touch-down per swing) before the feet can rise to it; fine-tuned from a policy that walks
the paper's style, it is learned within a million samples (docs/results.md, "Styles"). The
curriculum does that inside one run: the style of the training episodes is the paper's until
`start` samples, then moves linearly to the asked one, which it reaches at `end`.
"""

from __future__ import annotations

import dataclasses

from gaitlab.schema import STYLE_KEYS, StyleConfig, is_range


# Config keys of [start, end] spans of samples that the training envs follow (gaitlab.train._followers).
# Samples count from a run's start; a branch's from its source's.
FOLLOWED_SPANS = ("ppo.style_curriculum", "robot.foot_height_ramp", "dynamics.ramp")


def fraction(samples: int, start: int, end: int) -> float:
    """How far the curriculum has moved at `samples`: 0 until `start`, 1 from `end`, linear between."""
    if samples <= start:
        return 0.0
    if samples >= end:
        return 1.0
    return (samples - start) / (end - start)


def style_at(samples: int, first: StyleConfig, asked: StyleConfig, start: int, end: int) -> StyleConfig:
    """The training style at `samples`: each fixed key of `asked` between `first`'s value and its own.

    A key that `asked` holds as a range (a conditioned run) is left as it is: its episodes draw from it.
    """
    moved = fraction(samples, start, end)
    values = {key: getattr(first, key) + moved * (getattr(asked, key) - getattr(first, key))
              for key in STYLE_KEYS if not is_range(getattr(asked, key)) and not is_range(getattr(first, key))}
    return dataclasses.replace(asked, **values)
