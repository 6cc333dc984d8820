"""Domain randomization (conf/dynamics): what each episode draws from the env's seeded RNG, and the
pushes during an episode. With `dynamics=nominal` nothing here draws or changes anything."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from gaitlab.envs.robot import RobotLayout
from gaitlab.schema import DynamicsConfig

# Uniform observation noise at level 1, per channel (legged_gym, legged_robot_config.py l. 166-175):
# rad, rad/s and m/s; the pelvis height and quaternion get gravity's 0.05, the phase and command none.
NOISE = {"height": 0.05, "quaternion": 0.05, "joint_position": 0.01, "linear_velocity": 0.1,
         "angular_velocity": 0.2, "joint_velocity": 1.5}
# The model arrays that a draw changes, restored from the nominal copy before each draw.
MODEL_FIELDS = ("geom_friction", "body_mass", "body_inertia", "body_ipos", "dof_damping", "actuator_gainprm",
                "actuator_biasprm")

def noise_amplitudes(layout: RobotLayout, size: int) -> np.ndarray:
    """Per observation (of `size`): its channel's NOISE amplitude; 0 for the phase, the command and what follows."""
    joints = len(layout.joint_qpos)
    channels = [("height", 1), ("quaternion", 4), ("joint_position", joints), ("linear_velocity", 3),
                ("angular_velocity", 3), ("joint_velocity", joints)]
    amplitude = np.concatenate([np.full(count, NOISE[name]) for name, count in channels])
    return np.pad(amplitude, (0, size - len(amplitude)))


@dataclass
class Episode:
    """What one episode drew beyond the model: encoder offsets (rad, per observed joint), the latency
    (physics substeps) and the time of the next push (s; inf: none)."""

    encoder_offsets: np.ndarray
    latency: int
    next_push: float
    push_left: float = 0.0  # s that the current push force is still held
    recovery_until: float = -math.inf  # s: until then the commanded path restarts from the pelvis

    def recovering(self, now: float) -> bool:
        """Whether a push's recovery is still on: the commanded path (eq. 9) then follows the pelvis, so
        that the tracking termination judges the walking after a push, not how far the push moved it."""
        return now < self.recovery_until - 1e-9


class Randomizer:
    """Draws an episode's dynamics into an env's own model; keeps the nominal values to draw from."""

    def __init__(self, dynamics: DynamicsConfig, model: mujoco.MjModel, layout: RobotLayout, observation_size: int):
        self.dynamics = dynamics
        self.layout = layout
        self.nominal = {name: getattr(model, name).copy() for name in MODEL_FIELDS}
        self._noise = dynamics.observation_noise * noise_amplitudes(layout, observation_size)
        # How far each draw goes from the nominal value: 0 nominal, 1 the config's ranges (dynamics.ramp).
        self.strength = 1.0

    @property
    def noise(self) -> np.ndarray:
        """Per observation: the amplitude of its uniform noise now."""
        return self.strength * self._noise

    def unchanged(self) -> Episode:
        """An episode that draws nothing: no offsets, no latency, no push."""
        return Episode(np.zeros(len(self.layout.joint_qpos)), 0, math.inf)

    def draw(self, model: mujoco.MjModel, data: mujoco.MjData, rng: np.random.Generator) -> Episode:
        """Sets the model's parameters for an episode (from the nominal ones, then MuJoCo's constants
        that depend on them, such as the subtree masses) and returns the rest."""
        d, base = self.dynamics, self.layout.pelvis_body
        for name, values in self.nominal.items():
            getattr(model, name)[:] = values
        if d.friction is not None:
            model.geom_friction[:, 0] = rng.uniform(*d.friction)
        if d.mass_scale is not None:
            scale = rng.uniform(*d.mass_scale, size=model.nbody)
            model.body_mass[:] *= scale
            model.body_inertia[:] *= scale[:, None]
        if d.payload is not None:
            model.body_mass[base] = max(model.body_mass[base] + rng.uniform(*d.payload), 1e-3)
        if d.com_offset is not None:
            model.body_ipos[base] += rng.uniform(-d.com_offset, d.com_offset, 3)
        if d.damping_scale is not None:
            model.dof_damping[:] *= rng.uniform(*d.damping_scale, size=model.nv)
        if d.gain_scale is not None:
            motors = self.layout.motor_actuators
            scale = rng.uniform(*d.gain_scale)
            model.actuator_gainprm[motors, 0] *= scale
            model.actuator_biasprm[motors, 1:3] *= scale
        if self.strength < 1.0:  # each drawn parameter moved back toward its nominal value
            for name, values in self.nominal.items():
                drawn = getattr(model, name)
                drawn[:] = values + self.strength * (drawn - values)
        if d.changes_model:
            mujoco.mj_setConst(model, data)
        offsets = (rng.uniform(-d.encoder_offset, d.encoder_offset, len(self.layout.joint_qpos))
                   if d.encoder_offset is not None else np.zeros(len(self.layout.joint_qpos)))
        latency = int(rng.integers(d.latency[0], d.latency[1] + 1)) if d.latency is not None else 0
        return Episode(self.strength * offsets, round(self.strength * latency), self.next_push(0.0, rng))

    def next_push(self, now: float, rng: np.random.Generator) -> float:
        d = self.dynamics
        return now + rng.uniform(*d.push_interval) if d.push_interval is not None else math.inf

    def push(self, data: mujoco.MjData, episode: Episode, now: float, control_period: float,
             rng: np.random.Generator) -> None:
        """Before a control step's physics: starts a push when one is due (a kick of the pelvis's
        horizontal velocity, or a held force), and ends a held force when its time is up."""
        d, base = self.dynamics, self.layout.pelvis_body
        if episode.push_left > 0:
            episode.push_left -= control_period
            if episode.push_left <= 1e-9:
                data.xfrc_applied[base, :3] = 0.0
        if now + 1e-9 < episode.next_push:
            return
        angle = rng.uniform(0, 2 * math.pi)
        direction = np.array([math.cos(angle), math.sin(angle)])
        if d.push_force is not None:
            data.xfrc_applied[base, :2] = self.strength * rng.uniform(*d.push_force) * direction
            episode.push_left = d.push_duration
        else:
            start = self.layout.root_qvel.start
            data.qvel[start:start + 2] += self.strength * rng.uniform(*d.push_velocity) * direction
        if d.push_recovery is not None and self.strength > 0:  # a push of no strength moved nothing
            episode.recovery_until = now + d.push_recovery
        episode.next_push = self.next_push(now, rng)
