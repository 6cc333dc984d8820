"""A robot is data (conf/robot/<name>.yaml): Cassie's rollouts stay bit-identical to those recorded
before robots became configurable, and another robot runs through the same env."""

from __future__ import annotations

import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from gaitlab import config, rollout_config
from gaitlab.config import compose
from gaitlab.errors import ConfigError, ModelLoadError
from tests.helpers import TINY

RECORDED = Path(__file__).parent / "data" / "cassie_rollout.npz"
# The default config and two that reach the other Cassie-specific paths: the paper's physics, a
# stepping pose at reset, a style-conditioned observation with the path offset.
CASES = {"default": [], "paper": ["sim=paper", "ppo=paper"],
         "stepping_conditioned": ["task.stepping_pose=0.2", "style=range", "command=range", "task.observe_path_offset=true"]}
STEPS = 120


def rollout(overrides: list[str]) -> dict[str, np.ndarray]:
    """Observations, rewards and foot heights of two seeded episodes with seeded random actions: small
    ones that it stands through, and large ones that it falls from."""
    from gaitlab.envs.biped import SineGaitEnv

    env = SineGaitEnv(compose(overrides))
    rng = np.random.default_rng(7)
    observations, rewards, feet = [], [], []
    for seed, size in ((0, 0.05), (1, 0.4)):
        obs, _ = env.reset(seed=seed)
        observations.append(obs)
        for _ in range(STEPS):
            obs, reward, terminated, truncated, info = env.step(rng.uniform(-size, size, env.action_space.shape))
            observations.append(obs)
            rewards.append(reward)
            feet.append(info["h_foot"])
            if terminated or truncated:
                break
    return {"observations": np.array(observations), "rewards": np.array(rewards), "feet": np.array(feet)}


@pytest.mark.parametrize("case", CASES)
def test_cassie_rollouts_are_the_recorded_ones(case):
    # Bit-identical on the machine that recorded them; another CPU may round MuJoCo's sums in the last
    # bit, hence 1e-9 (a changed equation or state is off by far more).
    recorded = np.load(RECORDED)
    now = rollout(CASES[case])
    for key, values in now.items():
        assert values.shape == recorded[f"{case}/{key}"].shape, f"{case}: {key}: the episodes ended elsewhere"
        np.testing.assert_allclose(values, recorded[f"{case}/{key}"], rtol=0, atol=1e-9, err_msg=f"{case}: {key}")


def test_a_cassie_config_saved_before_robots_were_data_loads_as_todays(tmp_path):
    today = config.to_container(compose([]))
    old = config.to_container(compose([]))
    robot = old["robot"]
    for key in ("base_body", "feet", "motors", "torque_limits", "observed_joints", "spring_joints", "hip_pitch_joints",
                "home_base", "home_joints", "min_base_height", "max_base_height", "nominal_base_height", "leg_scale"):
        del robot[key]
    for key in ("kp", "kd", "nominal_targets"):
        robot[key] = robot[key][:5]  # once per leg
    old["task"].update(min_pelvis_height=0.6, max_pelvis_height=1.2, nominal_pelvis_height=1.03)
    path = tmp_path / "config.yaml"
    path.write_text(__import__("yaml").safe_dump(old))
    assert config.to_container(config.load(path)) == today
    with pytest.raises(ConfigError, match="task.min_pelvis_height: renamed robot.min_base_height"):
        compose(["task.min_pelvis_height=0.5"])


BERKELEY = ["robot=berkeley_humanoid"]
HIP_HEIGHTS = 0.410 / 0.916  # Berkeley's hip-pitch height over Cassie's (conf/robot/berkeley_humanoid.yaml)


def test_a_style_option_is_scaled_to_the_robot_and_an_explicit_value_is_taken_as_given():
    cassie, berkeley = compose(["style=clearance_0.20"]), compose([*BERKELEY, "style=clearance_0.20"])
    assert berkeley.style.clearance == pytest.approx(cassie.style.clearance * HIP_HEIGHTS, abs=1e-3)
    assert berkeley.style.period == pytest.approx(cassie.style.period * HIP_HEIGHTS ** 0.5, abs=1e-3)
    assert berkeley.command.vx == pytest.approx(cassie.command.vx * HIP_HEIGHTS ** 0.5, abs=1e-3)
    assert berkeley.style.double_support_ratio == cassie.style.double_support_ratio  # a ratio has no scale
    given = compose([*BERKELEY, "style.clearance=0.07", "command.vx=0.5"])
    assert (given.style.clearance, given.command.vx) == (0.07, 0.5)
    ranged = compose([*BERKELEY, "style=range"])
    assert ranged.style.clearance == pytest.approx([v * HIP_HEIGHTS for v in compose(["style=range"]).style.clearance],
                                                   abs=1e-3)


@pytest.fixture(scope="module")
def berkeley():
    from gaitlab.envs.biped import SineGaitEnv

    env = SineGaitEnv(compose(BERKELEY))
    yield env
    env.close()


def test_berkeley_stands_in_its_home_pose_with_its_observation_and_actions(berkeley):
    obs, _ = berkeley.reset(seed=0)
    assert obs.shape == (15 + 2 * 12,) and berkeley.action_space.shape == (12,)
    assert berkeley.pelvis_position()[2] == pytest.approx(0.515)
    np.testing.assert_allclose(berkeley.foot_heights(), 0.0, atol=0.005)  # soles on the ground
    knee = berkeley.model.joint("LL_KFE").id
    assert obs[5 + berkeley.config.robot.observed_joints.index("LL_KFE")] == pytest.approx(0.983)
    assert berkeley.data.qpos[berkeley.model.jnt_qposadr[knee]] == pytest.approx(0.983)


def test_berkeley_imitation_reward_is_eq_2_with_its_tolerance_in_its_scale(berkeley):
    """Feet 0.05 m off cost Cassie exp(-1); on the Berkeley Humanoid, 0.05 m x leg_scale off do."""
    berkeley.reset(seed=0)
    scale = berkeley.config.robot.leg_scale
    for _ in range(20):
        *_, info = berkeley.step(np.zeros(berkeley.action_space.shape))
    error = np.sum((info["h_ref"] - info["h_foot"]) ** 2)
    assert error > 1e-4  # the reference has risen from the standing feet
    assert info["r_imitation_nominal"] == pytest.approx(np.exp(-error / (0.05 * scale) ** 2), rel=1e-9)
    assert info["r_imitation_nominal"] < np.exp(-error / 0.05**2)


def test_berkeley_pd_law_uses_its_gains_and_its_joints_torque_limits(berkeley):
    berkeley.reset(seed=0)
    rng = np.random.default_rng(3)
    for _ in range(3):
        berkeley.step(rng.uniform(-0.5, 0.5, 12))
    model, data, robot = berkeley.model, berkeley.data, berkeley.config.robot
    target = np.asarray(robot.nominal_targets) + rng.uniform(-0.5, 0.5, 12)
    data.ctrl[berkeley.layout.motor_actuators] = target
    mujoco.mj_forward(model, data)
    q = np.array([data.joint(name).qpos[0] for name in robot.motors])
    qdot = np.array([data.joint(name).qvel[0] for name in robot.motors])
    limit = np.array([20, 20, 30, 30, 20, 5] * 2)  # actuatorfrcrange of berkeley_humanoid.xml
    expected = np.clip(np.asarray(robot.kp) * (target - q) - np.asarray(robot.kd) * qdot, -limit, limit)
    np.testing.assert_allclose([data.actuator(name).force[0] for name in robot.motors], expected, atol=1e-9)


def test_berkeley_trains_a_few_thousand_samples(tmp_path):
    from gaitlab.train import train

    run = train(compose([*BERKELEY, *TINY, "train.total_timesteps=2048", f"run.root={tmp_path}", "run.name=b"]))
    assert (run.root / "model.zip").is_file() and config.load(run.config).robot.name == "berkeley_humanoid"


def test_a_model_without_the_robots_names_says_which_are_missing():
    cassie = Path(__import__("mujoco_menagerie").get("agility_cassie").xml("scene"))
    with pytest.raises(ModelLoadError, match=r"not a model of robot=berkeley_humanoid; it has no LL_HR, LL_HAA") as error:
        from gaitlab.envs.robot import build_model

        cfg = compose([*BERKELEY, f"robot.mjcf={cassie}"])
        build_model(cfg.robot, cfg.sim)
    assert str(error.value).count("LL_HR") == 1  # a motor's joint and actuator share its name: each missing name once
    with pytest.raises(ConfigError, match="robot=nao: unknown option; robot has: berkeley_humanoid, booster_t1, cassie, unitree_h1"):
        compose(["robot=nao"])


# robot: (motors, held actuators, where the file puts their torque limits: a motor's ctrlrange or the joint's)
HUMANOIDS = {
    "unitree_h1": (10, ["torso", "left_shoulder_pitch", "left_shoulder_roll", "left_shoulder_yaw", "left_elbow",
                        "right_shoulder_pitch", "right_shoulder_roll", "right_shoulder_yaw", "right_elbow"], "ctrlrange"),
    "booster_t1": (12, ["AAHead_yaw", "Head_pitch", "Left_Shoulder_Pitch", "Left_Shoulder_Roll", "Left_Elbow_Pitch",
                        "Left_Elbow_Yaw", "Right_Shoulder_Pitch", "Right_Shoulder_Roll", "Right_Elbow_Pitch",
                        "Right_Elbow_Yaw", "Waist"], "actfrcrange"),
}


@pytest.mark.parametrize("name", sorted(HUMANOIDS))
def test_a_humanoid_holds_the_joints_the_policy_does_not_drive_at_its_standing_pose(name):
    from gaitlab.envs.biped import SineGaitEnv

    motors, expected_held, limits = HUMANOIDS[name]
    env = SineGaitEnv(compose([f"robot={name}"]))
    obs, _ = env.reset(seed=0)
    robot, model, data = env.config.robot, env.model, env.data
    assert obs.shape == (15 + 2 * motors,) and env.action_space.shape == (motors,)
    held = [model.actuator(i).name for i in env.layout.held_actuators]
    assert held == expected_held  # each actuator drives the joint of its name
    pose = np.array([robot.home_joints.get(joint, [0.0])[0] for joint in held])  # the standing pose (T1's arms: not 0)
    np.testing.assert_allclose([data.joint(joint).qpos[0] for joint in held], pose)
    rng = np.random.default_rng(0)
    for _ in range(5):
        env.step(rng.uniform(-0.3, 0.3, motors))
    q = np.array([data.joint(joint).qpos[0] for joint in held])
    qdot = np.array([data.joint(joint).qvel[0] for joint in held])
    mujoco.mj_forward(model, data)
    force = np.array([data.actuator(joint).force[0] for joint in held])
    law = robot.held_kp * (pose - q) - robot.held_kd * qdot
    limit = np.abs(np.array([model.actuator(joint).ctrlrange if limits == "ctrlrange"
                             else model.jnt_actfrcrange[model.joint(joint).id] for joint in held])).max(axis=1)
    np.testing.assert_allclose(force, np.clip(law, -limit, limit), atol=1e-9)
    assert np.abs(law).max() > 0.1  # the joints moved, so the law was tested away from its target
    assert SineGaitEnv(compose([])).layout.held_actuators.size == 0  # Cassie drives every actuator


if __name__ == "__main__" and sys.argv[1:] == ["--record"]:
    # Run once, before a change that must keep Cassie's rollouts: python tests/test_robots.py --record
    np.savez_compressed(RECORDED, **{f"{case}/{key}": values for case, overrides in CASES.items()
                                      for key, values in rollout(overrides).items()})


def test_an_old_runs_own_heights_survive_the_migration(tmp_path):
    old = config.to_container(compose([]))
    for key in ("min_base_height", "max_base_height", "nominal_base_height", "motors"):
        del old["robot"][key]
    old["task"].update(min_pelvis_height=0.5, max_pelvis_height=1.3, nominal_pelvis_height=0.95)
    path = tmp_path / "config.yaml"
    path.write_text(__import__("yaml").safe_dump(old))
    robot = config.load(path).robot
    assert (robot.min_base_height, robot.max_base_height, robot.nominal_base_height) == (0.5, 1.3, 0.95)


def test_an_option_added_to_a_saved_config_is_scaled_to_its_robot():
    saved = config.to_container(compose(BERKELEY))
    later = config.from_container(saved, ["style=clearance_0.20", "command=lateral"], allow_groups=True)
    assert later.style == compose([*BERKELEY, "style=clearance_0.20"]).style
    assert later.command == compose([*BERKELEY, "command=lateral"]).command


def test_a_robots_gains_and_clearance_are_checked_and_a_study_shows_its_values_at_the_robots_size():
    from gaitlab.sweep import dry_run

    with pytest.raises(ConfigError, match=r"^robot.held_kp=-5.0: must be >= 0$"):
        compose(["robot=unitree_h1", "robot.held_kp=-5"])
    with pytest.raises(ConfigError, match=r"^style.clearance=0.5: must be below the robot's hip \(0.41 m: robot.leg_scale"):
        compose([*BERKELEY, "style.clearance=0.5"])
    text = dry_run(["style=clearance", *BERKELEY, "seeds=1"])
    lines = text.splitlines()
    assert lines[1].startswith("robot=berkeley_humanoid: the style and command options are at its size (robot.leg_scale=0.4477: ")
    scaled = compose([*BERKELEY, "style=clearance_0.20"])
    assert any(f"(clearance {scaled.style.clearance} m" in line and f"command ({scaled.command.vx}, 0.0) m/s)" in line
               for line in lines)


@pytest.mark.parametrize("name", ["berkeley_humanoid", "booster_t1", "unitree_h1"])  # a box and a cylinder; a box; capsules
def test_a_humanoids_foot_height_is_its_soles_lowest_point_as_mujoco_measures_it(name):
    from gaitlab.envs.biped import SineGaitEnv
    from gaitlab.envs.robot import foot_ground_distances

    env = SineGaitEnv(compose([f"robot={name}"]))
    assert env.config.robot.foot_height_at == "sole"
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(20):  # the legs swung, the base tilted up to 0.8 rad and lifted, so that neither foot touches
        qpos = env.layout.home_qpos.copy()
        qpos[env.layout.joint_qpos] += rng.uniform(-0.4, 0.4, env.layout.joint_qpos.size)
        axis, angle = np.r_[rng.normal(size=2), 0.0], rng.uniform(-0.8, 0.8)
        axis /= np.linalg.norm(axis)
        qpos[env.layout.root_qpos.start + 3:env.layout.root_qpos.stop] = np.r_[np.cos(angle / 2), np.sin(angle / 2) * axis]
        qpos[env.layout.root_qpos.start + 2] += 0.2
        env.data.qpos[:] = qpos
        mujoco.mj_kinematics(env.model, env.data)
        origin = env.data.xpos[env.layout.foot_bodies, 2]
        np.testing.assert_allclose(env.foot_heights(), foot_ground_distances(env.model, qpos, env.layout), atol=1e-6)
        assert np.all(env.foot_heights() < origin)


def test_a_humanoid_run_saved_before_soles_keeps_its_origin_heights_and_a_bad_point_is_refused(tmp_path):
    saved = config.to_container(compose(BERKELEY))
    del saved["robot"]["foot_height_at"]
    saved["robot"]["foot_height_offset"] = 0.0505
    path = tmp_path / "config.yaml"
    path.write_text(__import__("yaml").safe_dump(saved))
    assert (config.load(path).robot.foot_height_at, config.load(path).robot.foot_height_offset) == ("origin", 0.0505)
    with pytest.raises(ConfigError, match="robot.foot_height_at.*origin, sole"):
        compose([*BERKELEY, "robot.foot_height_at=toe"])
    with pytest.raises(ConfigError, match="robot.foot_height_offset.*within 0.01 m of 0 with robot.foot_height_at=sole"):
        compose(["robot.foot_height_at=sole"])  # Cassie's origin offset, 0.055 m, left on its sole


@pytest.mark.parametrize("name", ["berkeley_humanoid", "unitree_h1"])  # a box and a cylinder; capsules
def test_each_sole_shapes_lowest_point_is_its_distance_to_the_ground_in_any_orientation(name):
    from gaitlab.envs.biped import SineGaitEnv
    from gaitlab.envs.robot import _lowest_point

    env = SineGaitEnv(compose([f"robot={name}"]))
    model, data, floor = env.model, env.data, env.model.geom("floor").id
    rng = np.random.default_rng(2)
    for _ in range(10):  # the whole robot turned every way, 3 m up
        quaternion = rng.normal(size=4)
        data.qpos[env.layout.root_qpos] = np.r_[0.0, 0.0, 3.0, quaternion / np.linalg.norm(quaternion)]
        mujoco.mj_kinematics(model, data)
        for geom in np.concatenate(env.layout.sole_geoms):
            distance = mujoco.mj_geomDistance(model, data, int(geom), floor, 10.0, None)
            assert _lowest_point(model, data, np.array([geom])) == pytest.approx(distance, abs=1e-6)


def test_a_foot_height_ramp_moves_training_from_the_origin_to_the_sole_and_evaluations_measure_the_sole(tmp_path, monkeypatch):
    from gaitlab.envs.biped import SineGaitEnv
    from gaitlab.train import train

    env = SineGaitEnv(compose(["robot=booster_t1"]))
    env.reset(seed=0)
    standing = env.foot_heights().copy()
    env.follow_sole_share(0.0)
    np.testing.assert_allclose(env.foot_heights(), standing, atol=1e-9)  # a flat-standing foot reads the same
    ankle = env.model.joint("Left_Ankle_Pitch").qposadr[0]
    env.data.qpos[ankle] += 0.3  # the left foot pitched: its toe or heel lower than its origin moved
    mujoco.mj_kinematics(env.model, env.data)
    origin = env.data.xpos[env.layout.foot_bodies[0], 2] - env.layout.origin_over_sole[0]
    env.follow_sole_share(1.0)
    sole = env.foot_heights()[0]
    assert sole < origin - 0.02
    for share in (0.0, 0.25):
        env.follow_sole_share(share)
        assert env.foot_heights()[0] == pytest.approx(share * sole + (1 - share) * origin, abs=1e-9)

    events = []  # ("follow", share) as the training envs are moved, ("measure", share) at each h_foot
    follow, heights = SineGaitEnv.follow_sole_share, SineGaitEnv.foot_heights
    monkeypatch.setattr(SineGaitEnv, "follow_sole_share",
                        lambda self, share: events.append(("follow", share)) or follow(self, share))
    monkeypatch.setattr(SineGaitEnv, "foot_heights", lambda self: events.append(("measure", self.sole_share)) or heights(self))
    cfg = compose(["robot=booster_t1", *TINY, "robot.foot_height_ramp=[512,1536]", "train.total_timesteps=2048",
                   "train.eval_every=1024", "train.eval_episodes=1", "task.episode_steps=10", f"run.root={tmp_path}"])
    train(cfg)
    rollout = cfg.ppo.n_steps * cfg.train.n_envs
    along = [min(max((n - 512) / 1024, 0.0), 1.0) for n in range(0, 2048, rollout)]
    distinct = [share for i, share in enumerate(along) if i == 0 or share != along[i - 1]]
    assert [share for kind, share in events if kind == "follow"] == [s for s in distinct for _ in range(cfg.train.n_envs)]
    assert len(distinct) > 2 and distinct[0] == 0.0 and distinct[-1] == 1.0
    assert events[:cfg.train.n_envs] == [("follow", 0.0)] * cfg.train.n_envs  # before any step: at the origin
    assert ("measure", 0.5) in events  # training measures along the ramp ...
    # ... while the evaluation at 1024 samples measures at the sole, the training envs halfway.
    assert events.index(("measure", 1.0)) < events.index(("follow", 1.0))
    # Its policy is measured at the origin as any other (a rollout follows no ramp).
    run = next(tmp_path.iterdir())
    at_origin = config.load(run / "config.yaml", rollout_config.as_deployed(["robot.foot_height_at=origin",
                                                                      "robot.foot_height_offset=0.03"]), allow_groups=True)
    assert (at_origin.robot.foot_height_at, at_origin.robot.foot_height_ramp) == ("origin", None)
    with pytest.raises(ConfigError, match=r"robot.foot_height_ramp.*must be \[start, end\]"):
        compose(["robot=booster_t1", "robot.foot_height_ramp=[5,5]"])
    with pytest.raises(ConfigError, match="robot.foot_height_ramp.*give robot.foot_height_at=sole"):
        compose(["robot.foot_height_ramp=[0,5]"])  # Cassie imitates at the origin
    # The training envs follow the ramp at each rollout's start: it must end by the last one's (2048 - 256).
    compose(["robot=booster_t1", *TINY, "robot.foot_height_ramp=[0,1792]", "train.total_timesteps=2048"])
    with pytest.raises(ConfigError, match=r"robot.foot_height_ramp.*must end by 1792 samples, where the last "
                                          r"rollout of train.total_timesteps=2048 starts"):
        compose(["robot=booster_t1", *TINY, "robot.foot_height_ramp=[0,1793]", "train.total_timesteps=2048"])
