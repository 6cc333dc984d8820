"""`gaitlab/SineGait-v0`: a biped (conf/robot; Cassie by default) learns to walk by following a sine-wave
foot-height reference."""

from __future__ import annotations

import copy
import dataclasses
import math
from typing import Any, Sequence

import gymnasium as gym
import mujoco
import numpy as np

from gaitlab import conditioning, reference, reward
from gaitlab.config import compose
from gaitlab.envs import observation
from gaitlab.envs.dynamics import Randomizer
from gaitlab.envs.renderer import open_renderer
from gaitlab.envs.robot import INSTABILITY_WARNINGS, RobotLayout, build_model, foot_heights, instability_count
from gaitlab.schema import STYLE_KEYS, Config, StyleConfig, is_range

# Why an episode ended early; "" while it runs or when it was truncated.
PELVIS_HEIGHT, TRACKING, UNSTABLE = "pelvis_height", "tracking", "unstable"


class SineGaitEnv(gym.Env):
    """The paper's environment (Sec. III) for the robot of `cfg.robot`: for Cassie 43 observations and
    10 PD targets per 0.03 s, reward eq. 1-10.

    One `step` is one `mj_step(nstep=substeps)`: the PD law runs inside MuJoCo at every physics step.
    Episodes are truncated after `task.episode_steps` control steps and terminated when the pelvis (the
    robot's base body) leaves [robot.min_base_height, robot.max_base_height] (Cassie: [0.6, 1.2] m),
    strays from the commanded path (eq. 9) or the physics diverges.

    Where the config's style or command holds ranges, each episode draws its own (gaitlab.conditioning);
    `style` and `command` are the episode's, and `switch` changes them mid-episode. The observation
    grows by the style (`style.observed`), the offset from the commanded path
    (`task.observe_path_offset`) and the last action (`task.observe_last_action`):
    `gaitlab.envs.observation.observation_size`.

    Args:
        config: the composed config; None composes the defaults.
        overrides: Hydra overrides, used when `config` is None.
        model: a compiled model to share between envs (MuJoCo only reads it while stepping).
        render_mode: "rgb_array" or None.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        config: Config | None = None,
        overrides: list[str] | None = None,
        model: mujoco.MjModel | None = None,
        render_mode: str | None = None,
    ):
        self.config = config if config is not None else compose(overrides or [])
        cfg = self.config
        self.model = model if model is not None else build_model(cfg.robot, cfg.sim)
        if cfg.dynamics.changes_model:  # each env draws its own physics (gaitlab.envs.dynamics)
            self.model = copy.deepcopy(self.model)
        self.data = mujoco.MjData(self.model)
        self.layout = RobotLayout.of(self.model, cfg.robot)
        self._weight = float(self.model.body_subtreemass[0] * np.linalg.norm(self.model.opt.gravity))  # N
        # Reset poses for phi0 = 0 and pi: the foot that swings first (the left at 0) stands behind.
        self._reset_qpos = tuple(self.layout.stepping_qpos(self.model, cfg.task.stepping_pose, left_behind)
                                 for left_behind in (True, False))
        self.render_mode = render_mode
        self.substeps = cfg.sim.substeps
        self.control_period = cfg.sim.control_period
        self.style: StyleConfig
        self.command: np.ndarray
        self.task_style = cfg.style  # what each episode's style is drawn from; `follow_style` changes it
        self.sole_share = 1.0  # of h_foot measured at the sole; training along robot.foot_height_ramp moves it
        self._draw_task()
        self._nominal_targets = np.asarray(cfg.robot.nominal_targets, dtype=float)
        limit = cfg.robot.action_limit
        self.action_space = gym.spaces.Box(-limit, limit, (len(cfg.robot.motors),), np.float32)
        # Unbounded in fact; the largest float32 instead of inf keeps Gymnasium's checker quiet.
        bound = np.finfo(np.float32).max
        self.observation_space = gym.spaces.Box(-bound, bound, (observation.observation_size(cfg),), np.float32)
        self._randomizer = (None if cfg.dynamics.is_nominal
                            else Randomizer(cfg.dynamics, self.model, self.layout, observation.observation_size(cfg)))
        self._episode_dynamics = self._randomizer.unchanged() if self._randomizer else None  # until the first reset
        self._target = np.zeros(3)
        self._renderer: mujoco.Renderer | None = None
        self._begin_episode(0.0)

    # --- named state (dm_control style accessors, all in world frame unless said) -------------

    def pelvis_position(self) -> np.ndarray:
        """[x, y, z] of the pelvis origin (m)."""
        return self.data.xpos[self.layout.pelvis_body]

    def pelvis_quaternion(self) -> np.ndarray:
        """[w, x, y, z] pelvis orientation."""
        return self.data.xquat[self.layout.pelvis_body]

    def pelvis_velocity(self) -> np.ndarray:
        """[vx, vy, vz] (m/s) in world frame, then [wx, wy, wz] (rad/s) in pelvis frame."""
        return self.data.qvel[self.layout.root_qvel]

    def foot_heights(self) -> np.ndarray:
        """[left, right] foot heights h_foot (m), at the robot's `foot_height_at` point less its offset; in
        training along a foot-height ramp, `sole_share` of the way from the origin to the sole."""
        return foot_heights(self.model, self.data, self.layout, self.config.robot, self.sole_share)

    def foot_vertical_velocities(self) -> np.ndarray:
        """[left, right] vertical velocity of the foot origins (m/s), the points `foot_heights` measures at
        robot.foot_height_at=origin."""
        # mj_step leaves the com-based velocities one substep old and `step` only refreshes poses;
        # recomputing them here costs microseconds and keeps training's step free of it.
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_comVel(self.model, self.data)
        velocity = np.zeros(6)
        out = np.zeros(2)
        for i, body in enumerate(self.layout.foot_bodies):
            # XBODY: the body frame's origin; BODY would be its centre of mass.
            mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_XBODY, body, velocity, 0)
            out[i] = velocity[5]
        return out

    def foot_contacts(self) -> np.ndarray:
        """[left, right]: whether each foot touches the ground."""
        return np.array([bool(indices) for indices in self._ground_contacts()])

    def foot_loads(self) -> np.ndarray:
        """[left, right]: the share of the robot's weight that each foot bears, from the normal forces
        of its contacts with the ground (a foot that only touches bears none)."""
        loads = np.zeros(2)
        force = np.zeros(6)
        for side, indices in enumerate(self._ground_contacts()):
            for index in indices:
                mujoco.mj_contactForce(self.model, self.data, index, force)
                loads[side] += force[0]  # the normal force, in the contact frame's first axis
        return loads / self._weight

    def _ground_contacts(self) -> tuple[list[int], list[int]]:
        """[left, right]: indices of the contacts between each foot and the ground (the world body's
        geoms). A foot that touches the robot's own links (Cassie's can touch the other leg) has not
        touched down."""
        found: tuple[list[int], list[int]] = ([], [])
        ground = self.layout.ground_geoms
        contacts = self.data.contact
        for index in range(self.data.ncon):
            pair = (contacts.geom1[index], contacts.geom2[index])
            for side, foot in enumerate(self.layout.foot_geoms):
                if (pair[0] in foot and pair[1] in ground) or (pair[1] in foot and pair[0] in ground):
                    found[side].append(index)
        return found

    def spring_angles(self) -> np.ndarray:
        """Deflections (rad) of the robot's springs (`robot.spring_joints`: Cassie's [left, right] shins)."""
        return self.data.qpos[self.layout.spring_qpos]

    @property
    def time(self) -> float:
        """Seconds since the episode began."""
        return self._steps * self.control_period

    @property
    def phase(self) -> float:
        """2 pi t / T + phi0 (rad); after a `switch` of period, continued from the phase at the switch."""
        since, phase_then = self._phase_anchor
        return float(reference.phase(self.time - since, self.style.period, phase_then))

    def observation(self) -> np.ndarray:
        """The observation of the state now, e.g. after a `switch`."""
        obs = np.empty(self.observation_space.shape, dtype=np.float32)
        observe([self], obs[None])
        return obs

    def switch(self, style: StyleConfig, command: np.ndarray) -> None:
        """From now on, follow another style and command. The reference's phase and the commanded
        path go on from where they are, so neither jumps."""
        self._phase_anchor = (self.time, self.phase)
        self._path_anchor = (self.time, self._path())
        self.style = style
        self.command = np.asarray(command, dtype=float)
        self._command_speed = float(np.linalg.norm(self.command))

    def follow_style(self, style: StyleConfig) -> None:
        """Train on `style` instead of the config's (a style curriculum, gaitlab.curriculum): its fixed
        keys apply from now on, through `switch`, and later episodes draw from it."""
        self.task_style = style
        now = dataclasses.replace(self.style, **{key: getattr(style, key) for key in STYLE_KEYS
                                                 if not is_range(getattr(style, key))})
        if now != self.style:
            self.switch(now, self.command)

    def follow_sole_share(self, share: float) -> None:
        """Measure h_foot `share` of the way from the foot origin to the sole (`robot.foot_height_ramp`)."""
        self.sole_share = share

    def follow_dynamics_strength(self, strength: float) -> None:
        """Draw later episodes' dynamics `strength` of the way from nominal to the config's ranges
        (`dynamics.ramp`); pushes and sensor noise scale from now on."""
        if self._randomizer:
            self._randomizer.strength = strength

    # --- gymnasium API ------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs = np.empty(self.observation_space.shape, dtype=np.float32)
        info = self.reset_into(obs, seed=seed)
        return obs, info

    def step(self, action):
        obs = np.empty(self.observation_space.shape, dtype=np.float32)
        reward_value, terminated, truncated, info = self.step_into(action, obs)
        return obs, reward_value, terminated, truncated, info

    def reset_into(self, obs: np.ndarray, seed: int | None = None) -> dict[str, Any]:
        """`reset` that writes the observation into `obs` (no allocation for vector envs)."""
        super().reset(seed=seed)
        if self._randomizer:
            self._episode_dynamics = self._randomizer.draw(self.model, self.data, self.np_random)
            self._weight = float(self.model.body_subtreemass[0] * np.linalg.norm(self.model.opt.gravity))
        mujoco.mj_resetData(self.model, self.data)
        # phi0 in {0, pi}: the first step is the left or the right foot with equal chance (Sec. IV-A).
        right_first = int(self.np_random.integers(2))
        self.data.qpos[:] = self._reset_qpos[right_first]
        self.data.ctrl[self.layout.motor_actuators] = self._nominal_targets
        self.data.ctrl[self.layout.held_actuators] = self.layout.held_targets
        mujoco.mj_forward(self.model, self.data)
        phase_offset = math.pi * right_first
        self._draw_task()
        self._begin_episode(phase_offset)
        observe([self], obs[None])
        return {"phase": self.phase}

    def step_into(self, action: np.ndarray, obs: np.ndarray) -> tuple[float, bool, bool, dict[str, Any]]:
        """`step` that writes the observation into `obs`; returns (reward, terminated, truncated, info)."""
        self.advance(action)
        rewards, terminated, truncated, infos = finish_steps([self], obs[None])
        return float(rewards[0]), bool(terminated[0]), bool(truncated[0]), infos[0]

    def advance(self, action: np.ndarray) -> None:
        """The physics of one control step: the PD targets of `action`, then `mj_step(nstep=substeps)`.
        `finish_steps` does the rest of the step (a vector env, for all its envs at once)."""
        limit = self.config.robot.action_limit
        self._last_action = np.clip(action, -limit, limit)
        targets = self._nominal_targets + self._last_action
        late = 0  # substeps that still run on the last targets (dynamics.latency)
        if self._randomizer:
            episode = self._episode_dynamics
            self._randomizer.push(self.data, episode, self.time, self.control_period, self.np_random)
            late = min(episode.latency, self.substeps)
            if late:
                mujoco.mj_step(self.model, self.data, nstep=late)
        self.data.ctrl[self.layout.motor_actuators] = targets
        if late < self.substeps:
            mujoco.mj_step(self.model, self.data, nstep=self.substeps - late)
        mujoco.mj_kinematics(self.model, self.data)  # body poses of the state after the last substep
        self._steps += 1
        if self._randomizer and self._episode_dynamics.recovering(self.time):
            self._path_anchor = (self.time, self.pelvis_position()[:2].copy())

    def render(self):
        if self._renderer is None:
            self._renderer = open_renderer(self.model)
        self._renderer.update_scene(self.data, self.tracking_camera())
        return self._renderer.render()

    def tracking_camera(self) -> mujoco.MjvCamera:
        """A free camera 3 m from the pelvis (for Cassie; in proportion to another robot's legs), 15
        degrees above it, that follows it."""
        size = self.config.robot.leg_scale
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = self.pelvis_position() - [0.0, 0.0, 0.4 * size]
        camera.distance, camera.azimuth, camera.elevation = 3.0 * size, 120.0, -15.0
        return camera

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # --- internals ----------------------------------------------------------------------------

    def _draw_task(self, switching: bool = False) -> None:
        """The episode's style and command, drawn where the config holds ranges (no draws otherwise)."""
        cfg = self.config
        style = conditioning.draw_style(self.task_style, self.np_random)
        command = conditioning.draw_command(cfg.command, self.np_random)
        if switching:
            self.switch(style, command)
        else:
            self.style, self.command = style, command
            self._command_speed = float(np.linalg.norm(command))

    def _begin_episode(self, phase_offset: float) -> None:
        self._phase_anchor = (0.0, phase_offset)
        self._path_anchor = (0.0, np.zeros(2))
        self._steps = 0
        self._last_action = np.zeros(len(self.layout.motor_actuators))
        self._instabilities = instability_count(self.data)
        self._sums = dict.fromkeys(("r_imitation_nominal", "r_imitation", "r_performance", "reward"), 0.0)
        self._target[:2] = self._path()
        self._target[2] = self.config.robot.nominal_base_height

    def _path(self) -> np.ndarray:
        """[x, y] of the commanded path now: the command integrated from the start (m)."""
        since, position = self._path_anchor
        return position + self.command * (self.time - since)

    def _accumulate(self, terms: dict[str, Any]) -> None:
        for key in self._sums:
            self._sums[key] += terms[key]

    def _episode_summary(self, terminated: bool, truncated: bool, cause: str) -> dict[str, Any]:
        steps = self._steps
        return {
            "r": self._sums["reward"],  # "r" and "l" feed SB3's rollout/ep_rew_mean and ep_len_mean
            "l": steps,
            "survival_steps": steps,
            "imitation_nominal": self._sums["r_imitation_nominal"] / steps,
            "imitation": self._sums["r_imitation"] / steps,
            "performance": self._sums["r_performance"] / steps,
            "return": self._sums["reward"],
            "terminated": terminated,
            "truncated": truncated,
            "termination": cause,
        }


def finish_steps(envs: Sequence[SineGaitEnv], obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                                          list[dict[str, Any]]]:
    """The rest of a control step after each env's `advance`, for envs of one config and model.

    Termination (eq. 8-9) and the reward's terms (eq. 1-10) are computed for all envs in one numpy
    pass, then each env's own bookkeeping runs (episode sums, a new draw of a ranged style, the
    episode's summary), then the observations (`observe`). A row's result does not depend on the
    other envs, so a vector env's step equals stepping its envs one by one.

    Args:
        envs: envs that have just `advance`d.
        obs: (len(envs), observation size) array that receives the observations.

    Returns:
        rewards, terminated and truncated (arrays over the envs) and one info dict per env.
    """
    cfg, layout = envs[0].config, envs[0].layout
    task = cfg.task
    rows = np.array([(env._steps, *env._phase_anchor, env.style.period, env.style.amplitude, env.style.offset,
                      env._path_anchor[0], *env._path_anchor[1], *env.command, env._command_speed, env._instabilities)
                     for env in envs], dtype=float)
    (steps, phase_since, phase_then, period, amplitude, offset, path_since, path_x, path_y, command_x, command_y,
     command_speed, instabilities) = rows.T
    command = rows[:, 9:11]
    xpos = np.stack([env.data.xpos for env in envs])
    pelvis = xpos[:, layout.pelvis_body]
    quaternion = np.stack([env.data.xquat[layout.pelvis_body] for env in envs])
    qpos = np.stack([env.data.qpos for env in envs])
    qvel = np.stack([env.data.qvel for env in envs])
    warnings = np.stack([env.data.warning.number for env in envs])

    time = steps * envs[0].control_period
    phase = reference.phase(time - phase_since, period, phase_then)
    target = np.empty((len(envs), 3))
    target[:, :2] = rows[:, 7:9] + command * (time - path_since)[:, None]  # the commanded path (eq. 9)
    target[:, 2] = cfg.robot.nominal_base_height
    if task.truncate_target:
        np.trunc(target, out=target)  # the authors build the target in an integer array, truncating it to whole metres

    unstable = (warnings[:, INSTABILITY_WARNINGS].sum(axis=1) != instabilities) | ~np.isfinite(qpos).all(axis=1)
    low_or_high = ~((cfg.robot.min_base_height <= pelvis[:, 2]) & (pelvis[:, 2] <= cfg.robot.max_base_height))
    strayed = np.linalg.norm(pelvis - target, axis=-1) > task.tracking_radius + command_speed
    causes = np.select([unstable, low_or_high, strayed], [UNSTABLE, PELVIS_HEIGHT, TRACKING], "")
    terminated = causes != ""
    truncated = ~terminated & (steps >= task.episode_steps)

    h_ref = reference.clipped_sine(phase, amplitude, offset)
    h_foot = np.stack([env.foot_heights() for env in envs])
    nominal = reward.nominal_imitation(h_ref, h_foot, reward.imitation_tolerance(cfg.robot.leg_scale))
    imitation = reward.imitation(nominal, cfg.ablation)
    performance = reward.performance(
        reward.velocity_penalty(qvel[:, layout.root_qvel][:, :3], command, task.penalize_vertical_velocity,
                                task.max_velocity_scale),
        reward.orientation_penalty(quaternion),
    )
    regularization = reward.regularization(qpos[:, layout.spring_qpos])
    termination = reward.termination(terminated)
    total = reward.total(imitation, performance, regularization, termination, cfg.ablation)

    infos = []
    for i, env in enumerate(envs):
        env._target[:] = target[i]
        terms = {"r_imitation_nominal": float(nominal[i]), "r_imitation": float(imitation[i]),
                 "r_performance": float(performance[i]), "r_regularization": float(regularization[i]),
                 "r_termination": float(termination[i]), "reward": float(total[i])}
        env._accumulate(terms)
        info = {"phase": float(phase[i]), "h_ref": h_ref[i], "h_foot": h_foot[i], "command": env.command.copy(),
                "style": env.style, "target_pos": target[i].copy(), **terms, "termination": str(causes[i])}
        done = bool(terminated[i] or truncated[i])
        if task.resample_every and env._steps % task.resample_every == 0 and not done:
            env._draw_task(switching=True)
        if done:
            info["episode"] = env._episode_summary(bool(terminated[i]), bool(truncated[i]), str(causes[i]))
        infos.append(info)
    observe(envs, obs, phase, (qpos, qvel, pelvis, quaternion))  # resampling moves no body
    if unstable.any():  # a diverged state's observation, made finite for the policy
        obs[unstable] = np.nan_to_num(obs[unstable], posinf=0.0, neginf=0.0)
    return total, terminated, truncated, infos


def observe(envs: Sequence[SineGaitEnv], obs: np.ndarray, phase: np.ndarray | None = None,
            state: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None) -> None:
    """Writes each env's observation of its state now into the rows of `obs` (gaitlab.envs.observation),
    with the sensor errors of its episode's dynamics.

    Args:
        phase: the envs' gait phases, where the caller has them; else each env's `phase`.
        state: (qpos, qvel, pelvis position, pelvis quaternion) stacked over the envs, where the
            caller has gathered them (`finish_steps`); else gathered here.
    """
    cfg, layout = envs[0].config, envs[0].layout
    phase = np.array([env.phase for env in envs]) if phase is None else phase
    if state is None:
        state = (np.stack([env.data.qpos for env in envs]), np.stack([env.data.qvel for env in envs]),
                 np.stack([env.data.xpos[layout.pelvis_body] for env in envs]),
                 np.stack([env.data.xquat[layout.pelvis_body] for env in envs]))
    qpos, qvel, pelvis, quaternion = state
    observation.write(
        obs, cfg, qpos[:, layout.joint_qpos], qvel[:, layout.joint_qvel], pelvis, quaternion, qvel[:, layout.root_qvel],
        phase, np.array([env.command for env in envs]),
        style=np.array([conditioning.style_observation(env.style) for env in envs]) if cfg.style.observed else None,
        path_offset=np.array([env._path() for env in envs]) - pelvis[:, :2] if cfg.task.observe_path_offset else None,
        last_action=np.array([env._last_action for env in envs]) if cfg.task.observe_last_action else None)
    joints = len(layout.joint_qpos)
    if envs[0]._randomizer:  # what the robot's sensors get wrong (gaitlab.envs.dynamics); one config: all or none
        for i, env in enumerate(envs):
            obs[i, 5:5 + joints] += env._episode_dynamics.encoder_offsets
            obs[i] += env.np_random.uniform(-1.0, 1.0, obs.shape[1]) * env._randomizer.noise
