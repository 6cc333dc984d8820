"""The paper's reward (eq. 1-10), one pure function per term.

Each function takes named physical quantities (m, m/s, rad) and works on scalars or on arrays
with the quantity in the last axis. The equations with their numbers are in docs/reward.md.
"""

from __future__ import annotations

import numpy as np

from gaitlab.schema import AblationConfig

IMITATION_TOLERANCE = 0.05  # m, eq. 2
IMITATION_LOWER_BOUND = 0.4  # B_lower, eq. 3: slightly above a random policy's r_I*
IMITATION_UPPER_BOUND = 1.0  # B_upper, eq. 3
VELOCITY_WEIGHT = 0.75  # eq. 4
ORIENTATION_WEIGHT = 0.25  # eq. 4
MIN_VELOCITY_SCALE = 0.1  # m/s, eq. 5: floor of the velocity error's scale
ORIENTATION_TOLERANCE = 0.1  # eq. 6
REGULARIZATION_WEIGHT = 0.1  # eq. 7
SHIN_TOLERANCE = 0.001  # rad^2, eq. 7
TERMINATION_PENALTY = -10.0  # eq. 8


def nominal_imitation(target_heights: np.ndarray, foot_heights: np.ndarray, tolerance: float) -> np.ndarray | float:
    """r_I* (eq. 2): exp(-sum_i (h_ref_i - h_foot_i)^2 / tolerance^2) over both feet; the tolerance is
    the paper's 0.05 m in the robot's scale (`imitation_tolerance`), so that feet that do not lift cost
    another robot as much imitation reward as they cost Cassie."""
    error = np.sum((np.asarray(target_heights) - np.asarray(foot_heights)) ** 2, axis=-1)
    return np.exp(-error / tolerance**2)


def imitation_tolerance(leg_scale: float) -> float:
    """Eq. 2's 0.05 m for a robot whose legs are `leg_scale` times Cassie's (robot.leg_scale), as its
    clearance is scaled; Cassie's is the paper's 0.05 m exactly."""
    return IMITATION_TOLERANCE * leg_scale


def normalized_imitation(nominal: np.ndarray | float) -> np.ndarray | float:
    """r_I (eq. 3): r_I* rescaled so that imitation worse than B_lower is a penalty for living."""
    return (nominal - IMITATION_LOWER_BOUND) / (IMITATION_UPPER_BOUND - IMITATION_LOWER_BOUND)


def velocity_penalty(
    pelvis_velocity: np.ndarray,
    command: np.ndarray,
    penalize_vertical: bool = False,
    max_scale: float | None = None,
) -> np.ndarray | float:
    """p_v (eq. 5) from the pelvis world velocity [vx, vy, vz] (m/s) and the command [vx, vy].

    The error is divided by s^2, s = max(0.1 m/s, |v_c| / sqrt 2). With `penalize_vertical`, vz^2
    joins the error, as in the authors' code. With `max_scale` (m/s; not in the paper), s is at
    most that, so a fast command's error weighs as much as a slow one's.
    """
    velocity = np.asarray(pelvis_velocity)
    command = np.asarray(command)
    error = np.sum((velocity[..., :2] - command) ** 2, axis=-1)
    if penalize_vertical:
        error = error + velocity[..., 2] ** 2
    scale = np.maximum(MIN_VELOCITY_SCALE**2, 0.5 * np.sum(command**2, axis=-1))
    if max_scale is not None:
        scale = np.minimum(scale, max_scale**2)
    return error / scale


def orientation_penalty(pelvis_quaternion: np.ndarray) -> np.ndarray | float:
    """p_o (eq. 6): sin^2(angle/2) / 0.1, the angle between the pelvis and upright facing +x.

    For a unit quaternion [w, x, y, z], sin^2(angle/2) = x^2 + y^2 + z^2.
    """
    vector = np.asarray(pelvis_quaternion)[..., 1:]
    return np.sum(vector**2, axis=-1) / ORIENTATION_TOLERANCE


def performance(velocity_penalty: np.ndarray | float, orientation_penalty: np.ndarray | float) -> np.ndarray | float:
    """r_P (eq. 4): 0.75 exp(-p_v) + 0.25 exp(-p_o)."""
    return VELOCITY_WEIGHT * np.exp(-velocity_penalty) + ORIENTATION_WEIGHT * np.exp(-orientation_penalty)


def regularization(spring_angles: np.ndarray) -> np.ndarray | float:
    """r_R (eq. 7): 0.1 exp(-(q_leftShin^2 + q_rightShin^2) / 0.001), the robot's spring angles in rad
    (Cassie's shins; a robot without springs gets the constant 0.1)."""
    return REGULARIZATION_WEIGHT * np.exp(-np.sum(np.asarray(spring_angles) ** 2, axis=-1) / SHIN_TOLERANCE)


def termination(terminated: bool | np.ndarray) -> np.ndarray | float:
    """r_T (eq. 8): -10 on termination, else 0."""
    return np.where(terminated, TERMINATION_PENALTY, 0.0)


def imitation(nominal: np.ndarray | float, ablation: AblationConfig) -> np.ndarray | float:
    """The imitation term that enters eq. 1: r_I, or r_I* for the unnormalized ablation."""
    return normalized_imitation(nominal) if ablation.normalize_imitation else nominal


def total(
    imitation_term: np.ndarray | float,
    performance_term: np.ndarray | float,
    regularization_term: np.ndarray | float,
    termination_term: np.ndarray | float,
    ablation: AblationConfig,
) -> np.ndarray | float:
    """r (eq. 1): w_I r_I + w_P r_P + r_R + r_T with the ablation's weights (0.5, 0.5 by default)."""
    return (
        ablation.imitation_weight * imitation_term
        + ablation.performance_weight * performance_term
        + regularization_term
        + termination_term
    )
