"""The environment on real MuJoCo states: spaces, observation layout, PD, termination and truncation."""

import math
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import gaitlab
from gaitlab.config import compose
from gaitlab.envs.biped import PELVIS_HEIGHT, TRACKING, UNSTABLE, SineGaitEnv


def test_registered_with_gymnasium():
    env = gym.make("gaitlab/SineGait-v0", overrides=["style=clearance_0.20"])
    assert env.unwrapped.config.style.clearance == 0.20
    env.close()


def test_gymnasium_and_sb3_env_checkers_pass_without_warnings(env):
    from gymnasium.utils.env_checker import check_env as gym_check
    from stable_baselines3.common.env_checker import check_env as sb3_check

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check(env, skip_render_check=True)
        sb3_check(env, warn=True)


def test_observation_layout(env):
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(np.zeros(10))
    data = env.data
    assert obs.shape == (43,) and obs.dtype == np.float32
    assert obs[0] == pytest.approx(data.body("cassie-pelvis").xpos[2], abs=1e-6)
    np.testing.assert_allclose(obs[1:5], data.qpos[3:7], atol=1e-6)
    names = [f"{side}-{j}" for side in ("left", "right")
             for j in ("hip-roll", "hip-yaw", "hip-pitch", "knee", "shin", "tarsus", "foot")]
    np.testing.assert_allclose(obs[5:19], [data.joint(n).qpos[0] for n in names], atol=1e-6)
    np.testing.assert_allclose(obs[19:25], data.qvel[:6], atol=1e-5)
    np.testing.assert_allclose(obs[25:39], [data.joint(n).qvel[0] for n in names], atol=1e-5)
    phase = env.phase
    np.testing.assert_allclose(obs[39:41], [math.sin(phase), math.cos(phase)], atol=1e-6)
    np.testing.assert_allclose(obs[41:43], [0.6, 0.0])


def test_reset_starts_standing_still_with_phase_zero_or_pi(env):
    offsets = set()
    for seed in range(12):
        obs, info = env.reset(seed=seed)
        offsets.add(info["phase"])
        assert obs[0] == pytest.approx(1.0059, abs=1e-3)
        np.testing.assert_allclose(obs[19:25], 0.0)
        np.testing.assert_allclose(env.foot_heights(), 0.0, atol=0.01)
    assert offsets == {0.0, math.pi}


def test_stepping_pose_puts_the_first_swing_foot_behind_on_the_ground(cfg, model):
    env = SineGaitEnv(compose(["sim=paper", "task.stepping_pose=0.15"]), model=model)
    standing = SineGaitEnv(cfg, model=model)
    standing.reset(seed=0)
    standing_feet = standing.data.xpos[standing.layout.foot_bodies].copy()
    phases = set()
    for seed in range(8):
        obs, info = env.reset(seed=seed)
        phases.add(info["phase"])
        feet = env.data.xpos[env.layout.foot_bodies]
        # phi0 = 0: the left reference rises first, so the left foot stands behind; pi: the right.
        behind, front = (0, 1) if info["phase"] == 0.0 else (1, 0)
        spread = feet[front, 0] - feet[behind, 0]
        assert 0.2 < spread < 0.3  # m: 0.15 rad of hip pitch each way on a ~0.9 m leg
        assert feet[behind, 0] < standing_feet[behind, 0] < feet[front, 0]
        np.testing.assert_allclose(feet[:, 1], standing_feet[:, 1], atol=1e-3)  # a sagittal split only
        hip_pitch = env.data.qpos[env.layout.hip_pitch_qpos] - standing.data.qpos[standing.layout.hip_pitch_qpos]
        np.testing.assert_allclose(hip_pitch[[behind, front]], [-0.15, 0.15])
        np.testing.assert_allclose(obs[19:25], 0.0)
        # The foot behind (tilted toe down) stands on the ground as deep as the standing feet do, the
        # front one is above it and lands within two control steps.
        assert _deepest_contact(env, behind) == pytest.approx(_deepest_contact(standing, behind), abs=1e-3)
        assert not env.foot_contacts()[front]
        for _ in range(2):
            env.step(np.zeros(10))
        assert env.foot_contacts().all()
    assert phases == {0.0, math.pi}


def _deepest_contact(env, side):
    """The most negative contact distance (m) of one foot's geoms, from MuJoCo's contacts now."""
    contacts = env.data.contact[: env.data.ncon]
    foot = env.layout.foot_geoms[side]
    return min(c.dist for c in contacts if c.geom1 in foot or c.geom2 in foot)


def test_one_step_is_0_03_s_of_2_khz_physics(env):
    assert env.model.opt.timestep == 0.0005
    assert env.substeps == 60
    env.step(np.zeros(10))
    assert env.data.time == pytest.approx(0.03)


def test_pd_law_runs_inside_mujoco_with_motor_torque_limits(env, cfg):
    rng = np.random.default_rng(4)
    for _ in range(3):
        env.step(rng.uniform(-1, 1, 10))
    action = rng.uniform(-1, 1, 10)
    action[[4, 9]] = 1.0, -1.0  # a full-range foot target exceeds the foot motor's 0.9 N m
    model, data = env.model, env.data
    env.step(action)
    # Reversing the targets after a step gives large errors: the foot motors (0.9 N m) saturate.
    target = np.asarray(cfg.robot.nominal_targets) - action
    data.ctrl[env.layout.motor_actuators] = target
    mujoco.mj_forward(model, data)
    motors = [f"{s}-{m}" for s in ("left", "right") for m in ("hip-roll", "hip-yaw", "hip-pitch", "knee", "foot")]
    q = np.array([data.joint(m).qpos[0] for m in motors])
    qdot = np.array([data.joint(m).qvel[0] for m in motors])
    kp, kd = np.asarray(cfg.robot.kp), np.asarray(cfg.robot.kd)
    gear = np.array([25, 25, 16, 16, 50] * 2)
    limit = np.array([4.5, 4.5, 12.2, 12.2, 0.9] * 2)
    expected = np.clip((kp * (target - q) - kd * qdot) / gear, -limit, limit)
    np.testing.assert_allclose([data.actuator(m).force[0] for m in motors], expected, atol=1e-9)
    assert np.any(np.abs(expected) == limit), "a random action should saturate some motor"


def test_zero_action_sags_and_falls_within_about_a_second(env):
    heights = []
    for _ in range(60):
        _, _, terminated, truncated, info = env.step(np.zeros(10))
        heights.append(env.pelvis_position()[2])
        if terminated:
            break
    assert terminated and info["termination"] == PELVIS_HEIGHT
    assert heights[-1] < 0.6 <= heights[-2]
    assert len(heights) * 0.03 < 1.5
    assert info["episode"]["survival_steps"] == len(heights)


def test_pelvis_too_high_terminates(env):
    env.data.qpos[2] = 1.5
    _, total, terminated, _, info = env.step(np.zeros(10))
    assert terminated and info["termination"] == PELVIS_HEIGHT and info["r_termination"] == -10.0


def _tracking_case(model, x_offset, truncate):
    env = SineGaitEnv(compose(["sim=paper", f"task.truncate_target={str(truncate).lower()}"]), model=model)
    env.reset(seed=0)
    env.data.qpos[0] = x_offset
    mujoco.mj_forward(env.model, env.data)
    _, _, terminated, _, info = env.step(np.zeros(10))
    return terminated, info


def test_straying_from_the_commanded_path_terminates(model):
    # Allowed distance 0.6 + |v_c| = 1.2 m from [0.6 t, 0, 1.03].
    terminated, info = _tracking_case(model, -1.19, truncate=False)
    np.testing.assert_allclose(info["target_pos"], [0.018, 0.0, 1.03])
    assert terminated and info["termination"] == TRACKING
    terminated, info = _tracking_case(model, -1.0, truncate=False)
    assert not terminated


@pytest.mark.parametrize("style", ["paper", "range"])
def test_the_path_offset_option_observes_the_commanded_path_minus_the_pelvis(model, style):
    env = SineGaitEnv(compose(["sim=paper", f"style={style}", "task.observe_path_offset=true"]), model=model)
    obs, _ = env.reset(seed=0)
    size = 46 if style == "range" else 43  # the offset comes after the observed style's 3
    assert obs.shape == (size + 2,)
    np.testing.assert_allclose(obs[size:], [0.0, 0.0], atol=1e-6)  # the pelvis starts on the path
    env.data.qpos[0:2] = [-0.5, 0.2]
    mujoco.mj_forward(env.model, env.data)
    obs, *_ = env.step(np.zeros(10))
    pelvis = env.pelvis_position()
    # The path is [0.6 t, 0] after one 0.03 s step of the forward command.
    np.testing.assert_allclose(obs[size:], [0.018 - pelvis[0], -pelvis[1]], atol=1e-6)
    assert obs[size] > 0.5 and obs[size + 1] < -0.15


def test_the_last_action_option_observes_the_pd_target_offsets_the_last_step_set(model):
    env = SineGaitEnv(compose(["sim=paper", "task.observe_path_offset=true", "task.observe_last_action=true"]),
                      model=model)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (43 + 2 + 10,)  # after the path offset
    np.testing.assert_array_equal(obs[45:], 0.0)
    action = np.linspace(-1.0, 1.0, 10)  # beyond Cassie's action limit at both ends
    obs, *_ = env.step(action)
    limit = env.config.robot.action_limit
    np.testing.assert_allclose(obs[45:], np.clip(action, -limit, limit), atol=1e-6)
    np.testing.assert_allclose(env.data.ctrl[env.layout.motor_actuators] - env.config.robot.nominal_targets,
                               np.clip(action, -limit, limit), atol=1e-9)  # the targets the step set
    obs, _ = env.reset(seed=1)
    np.testing.assert_array_equal(obs[45:], 0.0)


def test_truncated_target_option_reproduces_the_authors_bug(model):
    terminated, info = _tracking_case(model, -1.19, truncate=True)
    np.testing.assert_allclose(info["target_pos"], [0.0, 0.0, 1.0])
    assert not terminated


def test_physics_blow_up_terminates_with_finite_observation(env):
    env.data.qvel[:] = 1e12
    obs, _, terminated, _, info = env.step(np.zeros(10))
    assert terminated and info["termination"] == UNSTABLE
    assert np.isfinite(obs).all()


def test_truncated_not_terminated_after_episode_steps(model):
    env = SineGaitEnv(compose(["sim=paper", "task.episode_steps=5"]), model=model)
    env.reset(seed=0)
    flags = [env.step(np.zeros(10))[2:4] for _ in range(5)]
    assert flags[:-1] == [(False, False)] * 4
    assert flags[-1] == (False, True)
    assert compose([]).task.episode_steps == 600


def test_info_keys(env):
    _, _, _, _, info = env.step(np.zeros(10))
    for key, size in (("h_ref", 2), ("h_foot", 2), ("command", 2), ("target_pos", 3)):
        assert np.shape(info[key]) == (size,)
    for key in ("phase", "r_imitation_nominal", "r_imitation", "r_performance", "r_regularization", "r_termination"):
        assert np.isfinite(info[key])


def test_paper_model_loads_through_robot_mjcf(model):
    from pathlib import Path

    paper = Path(__file__).resolve().parents[1].parent / "shared" / "models" / "cassie-mujoco-sim" / "cassie.xml"
    if not paper.is_file():
        pytest.skip("the paper's model is not beside this checkout")
    env = gaitlab.make_env(compose([f"robot.mjcf={paper}"]))
    obs, _ = env.reset(seed=0)
    assert obs[0] == pytest.approx(1.0059, abs=1e-3)
    obs, *_ = env.step(np.zeros(10))
    assert np.isfinite(obs).all()


def test_foot_vertical_velocity_is_the_rate_of_change_of_foot_height(env):
    rng = np.random.default_rng(2)
    for _ in range(4):
        env.step(rng.uniform(-0.5, 0.5, 10))
        height_before = env.foot_heights().copy()
        mujoco.mj_step(env.model, env.data)  # one 0.5 ms physics step
        mujoco.mj_kinematics(env.model, env.data)
        rate = (env.foot_heights() - height_before) / env.model.opt.timestep
        # Semi-implicit Euler moves the positions with the step's new velocities.
        np.testing.assert_allclose(env.foot_vertical_velocities(), rate, atol=0.002)


def test_both_feet_bear_the_robots_weight_between_them_while_it_sinks_slowly(env):
    for _ in range(20):  # zero action: the knees give way over about a second
        env.step(np.zeros(10))
    loads = env.foot_loads()
    assert env.foot_contacts().all() and loads == pytest.approx([0.5, 0.5], abs=0.02)


def test_loaded_double_support_counts_steps_with_both_feet_bearing_weight():
    from gaitlab import metrics

    time = np.array([1.0, 2.5, 3.0, 3.5, 4.0])  # the first is in the warm-up
    load = np.array([[0.5, 0.5], [0.5, 0.5], [0.97, 0.03], [0.9, 0.1], [1.0, 0.0]])
    assert metrics.loaded_double_support_fraction(load, time) == 0.5  # 0.03 is under the 5 % share
