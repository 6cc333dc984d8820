"""The paper's reference: a clipped sine wave per foot (eq. 11-12), as pure functions."""

from __future__ import annotations

import numpy as np

from gaitlab.schema import StyleConfig

# Right foot runs half a period behind the left (eq. 12).
FOOT_PHASE_SHIFTS = np.array([0.0, np.pi])


def phase(time: np.ndarray | float, period: float, phase_offset: float = 0.0) -> np.ndarray | float:
    """Gait phase 2*pi*t/T + phi0 (rad) at `time` (s) since the episode began."""
    return 2.0 * np.pi * np.asarray(time) / period + phase_offset


def foot_height_targets(gait_phase: np.ndarray | float, style: StyleConfig) -> np.ndarray:
    """Reference heights [left, right] (m) at a gait phase (rad): max(0, h sin(phase + shift) - dh).

    Vectorised: any phase shape (...) gives (..., 2).
    """
    return clipped_sine(gait_phase, style.amplitude, style.offset)


def clipped_sine(gait_phase: np.ndarray | float, amplitude: np.ndarray | float, offset: np.ndarray | float) -> np.ndarray:
    """max(0, h sin(phase + shift) - dh) per foot (eq. 11-12) for amplitudes h and offsets dh (m) of
    the phases' shape (...), e.g. one per env; gives (..., 2)."""
    sine = np.sin(np.asarray(gait_phase)[..., None] + FOOT_PHASE_SHIFTS)
    return np.maximum(0.0, np.asarray(amplitude)[..., None] * sine - np.asarray(offset)[..., None])


def reference_heights(time: np.ndarray | float, style: StyleConfig, phase_offset: float = 0.0) -> np.ndarray:
    """Reference heights [left, right] (m) at `time` (s), eq. 11-12."""
    return foot_height_targets(phase(time, style.period, phase_offset), style)


def double_support_fraction(double_support_ratio: np.ndarray | float) -> np.ndarray | float:
    """Share of a period with both references at zero, for a double-support ratio dh/h: 4*asin(dh/h) / (2*pi)."""
    return 4.0 * np.arcsin(double_support_ratio) / (2.0 * np.pi)
