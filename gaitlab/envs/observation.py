"""What the policy observes: the paper's observation of the robot (Sec. III-A), then what a config
adds to it. Pure functions of named quantities; `gaitlab.envs.biped.observe` gathers them."""

from __future__ import annotations

import numpy as np

from gaitlab import conditioning
from gaitlab.schema import Config

# Around the observed joints' positions and velocities: pelvis height 1, quaternion 4, linear 3 and
# angular 3 velocity, phase 2, command 2 (Sec. III-A; Cassie's 14 joints make the paper's 43).
BASE_OBS_SIZE = 15
PATH_OFFSET_SIZE = 2  # [x, y] of the commanded path minus the pelvis's, where `task.observe_path_offset`


def robot_observation_size(cfg: Config) -> int:
    """The paper's observation of the robot (43 for Cassie): `BASE_OBS_SIZE` and two per observed joint."""
    return BASE_OBS_SIZE + 2 * len(cfg.robot.observed_joints)


def observation_size(cfg: Config) -> int:
    """The paper's observations (`robot_observation_size`), then the style's for a style-conditioned
    policy (`style.observed`), the path offset's where the task observes it (`task.observe_path_offset`)
    and the last action's (`task.observe_last_action`: one per motor)."""
    return (robot_observation_size(cfg) + (conditioning.STYLE_OBSERVATION_SIZE if cfg.style.observed else 0)
            + (PATH_OFFSET_SIZE if cfg.task.observe_path_offset else 0)
            + (len(cfg.robot.motors) if cfg.task.observe_last_action else 0))


def write(obs: np.ndarray, cfg: Config, joints: np.ndarray, joint_velocities: np.ndarray, pelvis: np.ndarray,
          quaternion: np.ndarray, base_velocity: np.ndarray, phase: np.ndarray, command: np.ndarray,
          style: np.ndarray | None, path_offset: np.ndarray | None, last_action: np.ndarray | None) -> None:
    """Writes the observations of n envs into the rows of `obs` (n, observation_size(cfg)).

    Args:
        joints, joint_velocities: (n, observed joints) rad and rad/s.
        pelvis, quaternion: (n, 3) position (m) and (n, 4) [w, x, y, z] of the base body.
        base_velocity: (n, 6) [vx, vy, vz] world frame (m/s), [wx, wy, wz] base frame (rad/s).
        phase: (n,) gait phase (rad); command: (n, 2) commanded velocity (m/s).
        style, path_offset, last_action: (n, size) of what the config adds, else None: the style's
            observation, the commanded path minus the pelvis (m), the last action's PD target offsets (rad).
    """
    count = joints.shape[1]
    obs[:, 0] = pelvis[:, 2]
    obs[:, 1:5] = quaternion
    obs[:, 5:5 + count] = joints
    velocities = 5 + count
    obs[:, velocities:velocities + 6] = base_velocity
    obs[:, velocities + 6:velocities + 6 + count] = joint_velocities
    phase_at = velocities + 6 + count
    obs[:, phase_at] = np.sin(phase)
    obs[:, phase_at + 1] = np.cos(phase)
    obs[:, phase_at + 2:phase_at + 4] = command
    end = phase_at + 4
    for added in (style, path_offset, last_action):
        if added is not None:
            obs[:, end:end + added.shape[1]] = added
            end += added.shape[1]
