"""dynamics=randomized (conf/dynamics): each env draws its own physics per episode from its seeded
RNG, latency and pushes act as they say on real MuJoCo states, and dynamics=nominal draws nothing."""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import pytest

from gaitlab.config import compose
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.errors import ConfigError
from gaitlab.rules import check_ramps_end
from gaitlab.vec_env import ThreadedVecEnv

RANDOMIZED = ["dynamics=randomized"]


def test_the_default_is_nominal_and_draws_nothing():
    cfg = compose([])
    assert cfg.dynamics.name == "nominal" and cfg.dynamics.is_nominal
    assert SineGaitEnv(cfg)._randomizer is None  # tests/test_robots.py: its rollouts are the recorded ones


def test_each_env_draws_its_own_physics_per_episode_and_a_seed_repeats_it():
    venv = ThreadedVecEnv.from_config(compose(RANDOMIZED), 3, threads=1)
    venv.seed(5)
    venv.reset()
    models = [env.model for env in venv.envs]
    assert len({id(model) for model in models}) == 3
    frictions = [model.geom_friction[0, 0] for model in models]
    masses = [model.body_mass.sum() for model in models]
    assert len(set(frictions)) == 3 and all(0.4 <= f <= 1.0 for f in frictions)
    nominal = SineGaitEnv(compose([])).model.body_mass.sum()
    assert len(set(masses)) == 3 and all(0.9 * nominal - 1 <= m <= 1.1 * nominal + 1 for m in masses)
    again = SineGaitEnv(compose(RANDOMIZED))
    again.reset(seed=6)
    assert again.model.geom_friction[0, 0] == frictions[1]  # env i of a vec env seeded 5 is reset with seed 5 + i
    first = again.model.body_mass.copy()
    again.reset()
    assert not np.array_equal(first, again.model.body_mass)  # a new episode, a new draw


def test_latency_keeps_the_last_targets_for_its_substeps():
    cfg = compose([*RANDOMIZED, "dynamics.friction=null", "dynamics.mass_scale=null", "dynamics.payload=null",
                   "dynamics.com_offset=null", "dynamics.damping_scale=null", "dynamics.gain_scale=null",
                   "dynamics.encoder_offset=null", "dynamics.observation_noise=0.0", "dynamics.push_interval=null",
                   "dynamics.push_velocity=null", "dynamics.latency=[4,4]"])
    env = SineGaitEnv(cfg)
    env.reset(seed=0)
    model, data = env.model, copy.copy(env.data)
    action = np.full(10, 0.3)
    mujoco.mj_step(model, data, nstep=4)  # the nominal targets of the reset, for 4 substeps
    data.ctrl[env.layout.motor_actuators] = np.asarray(cfg.robot.nominal_targets) + action
    mujoco.mj_step(model, data, nstep=env.substeps - 4)
    env.step(action)
    np.testing.assert_array_equal(env.data.qpos, data.qpos)


def test_a_push_kicks_the_pelvis_by_its_size_and_a_force_is_held_for_its_duration():
    env = SineGaitEnv(compose([*RANDOMIZED, "dynamics.push_interval=[1.0,1.0]", "dynamics.push_velocity=[0.8,0.8]"]))
    env.reset(seed=0)
    episode, before = env._episode_dynamics, env.pelvis_velocity()[:2].copy()
    env._randomizer.push(env.data, episode, 1.0, env.control_period, env.np_random)
    assert np.linalg.norm(env.pelvis_velocity()[:2] - before) == pytest.approx(0.8)
    assert episode.next_push == pytest.approx(2.0)
    held = SineGaitEnv(compose([*RANDOMIZED, "dynamics.push_interval=[1.0,1.0]", "dynamics.push_velocity=null",
                                "dynamics.push_force=[50,50]", "dynamics.push_duration=0.06"]))
    held.reset(seed=0)
    episode = held._episode_dynamics
    pelvis = held.layout.pelvis_body
    for step, on in enumerate([True, True, False]):
        held._randomizer.push(held.data, episode, 1.0 + step * held.control_period, held.control_period, held.np_random)
        assert np.linalg.norm(held.data.xfrc_applied[pelvis, :3]) == pytest.approx(50.0 if on else 0.0)


def test_after_a_push_the_commanded_path_follows_the_pelvis_then_goes_on_from_there():
    pushed = [*RANDOMIZED, "dynamics.push_interval=[0.6,0.6]", "dynamics.push_velocity=[0.5,0.5]"]
    env = SineGaitEnv(compose([*pushed, "dynamics.push_recovery=0.15"]))
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape)

    def target() -> np.ndarray:  # eq. 9's commanded path, as the termination judges it
        return env.step(zero)[4]["target_pos"][:2]

    while env.time < 0.6 - 1e-9:  # before the push: the command integrated from the start
        np.testing.assert_allclose(target(), env.command * env.time)
    for _ in range(4):  # the push comes at the step from 0.6 s; its recovery ends at 0.75 s
        np.testing.assert_array_equal(target(), env.pelvis_position()[:2])
    left_at, where = env.time, env.pelvis_position()[:2].copy()
    for _ in range(3):
        np.testing.assert_allclose(target(), where + env.command * (env.time - left_at))
    assert np.linalg.norm(where - env.command * left_at) > 0.01  # the push moved the path
    never = SineGaitEnv(compose([*pushed, "dynamics.push_recovery=null"]))  # as runs saved before the key
    never.reset(seed=0)
    for _ in range(30):
        np.testing.assert_allclose(never.step(zero)[4]["target_pos"][:2], never.command * never.time)
    assert compose([]).dynamics.push_recovery is None


def test_the_policy_sees_the_joints_through_offset_encoders():
    env = SineGaitEnv(compose([*RANDOMIZED, "dynamics.observation_noise=0.0", "dynamics.encoder_offset=0.05"]))
    obs, _ = env.reset(seed=3)
    offsets = obs[5:19] - env.data.qpos[env.layout.joint_qpos]
    np.testing.assert_allclose(offsets, env._episode_dynamics.encoder_offsets, atol=1e-6)
    assert np.abs(offsets).max() <= 0.05 + 1e-6 and np.abs(offsets).min() > 0


def test_a_push_needs_one_kind_of_push_in_one_line():
    with pytest.raises(ConfigError, match="dynamics.push_interval=.*needs one of dynamics.push_velocity"):
        compose([*RANDOMIZED, "dynamics.push_velocity=null"])
    with pytest.raises(ConfigError, match=r"dynamics.push_force=\[10.0, 20.0\]: held forces and dynamics.push_velocity"):
        compose([*RANDOMIZED, "dynamics.push_force=[10,20]", "dynamics.push_velocity=[0.5,1.0]"])
    held = compose([*RANDOMIZED, "dynamics.push_force=[10,20]"]).dynamics  # instead of the kicks
    assert held.push_force == [10.0, 20.0] and held.push_velocity is None


def test_a_randomized_vec_env_on_threads_equals_it_stepped_one_by_one():
    actions = np.random.default_rng(1).uniform(-0.5, 0.5, (30, 3, 10)).astype(np.float32)

    def rollout(threads):
        venv = ThreadedVecEnv.from_config(compose([*RANDOMIZED, "dynamics.push_interval=[0.1,0.3]"]), 3, threads)
        venv.seed(0)
        observations = [venv.reset()]
        for action in actions:
            observations.append(venv.step(action)[0])
        venv.close()
        return np.array(observations)

    np.testing.assert_array_equal(rollout(2), rollout(1))


def test_a_randomized_run_trains_and_says_so_in_its_name(tmp_path):
    from gaitlab import config
    from gaitlab.train import train
    from tests.helpers import TINY

    run = train(compose([*RANDOMIZED, *TINY, "train.total_timesteps=2048", f"run.root={tmp_path}"]))
    assert "dynamics_randomized" in run.root.name and (run.root / "model.zip").is_file()
    assert config.load(run.config).dynamics == compose(RANDOMIZED).dynamics


def test_bad_dynamics_are_one_line_each():
    cases = {"dynamics.push_duration=0": "must be > 0", "dynamics.latency=[0,16]": "at most one control step (15",
             "dynamics.mass_scale=[0,1]": "0 < low", "dynamics.push_interval=null": "needs dynamics.push_interval",
             "dynamics.push_recovery=-1": "must be >= 0"}
    for override, message in cases.items():
        with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace("[", r"\[")):
            compose([*RANDOMIZED, override])


def test_a_draw_updates_the_constants_that_follow_the_masses():
    env = SineGaitEnv(compose([*RANDOMIZED, "dynamics.mass_scale=[1.2,1.2]", "dynamics.payload=null"]))
    env.reset(seed=0)
    np.testing.assert_allclose(env.model.body_subtreemass[0], env.model.body_mass.sum())
    assert env._weight == pytest.approx(env.model.body_mass.sum() * 9.81)


def test_a_ramps_strength_moves_every_draw_from_nominal_to_its_range_with_the_same_random_numbers():
    full, half, none = (SineGaitEnv(compose(RANDOMIZED)) for _ in range(3))
    nominal = SineGaitEnv(compose([]))
    half.follow_dynamics_strength(0.5)
    none.follow_dynamics_strength(0.0)
    for env in (full, half, none):
        env.reset(seed=3)
    for name in ("geom_friction", "body_mass", "body_ipos", "dof_damping", "actuator_gainprm"):
        value, drawn, middle, start = (getattr(env.model, name) for env in (nominal, full, half, none))
        np.testing.assert_allclose(middle, (value + drawn) / 2, rtol=1e-12, atol=1e-15)
        np.testing.assert_array_equal(start, value)
    assert not np.array_equal(full.model.geom_friction, nominal.model.geom_friction)
    np.testing.assert_allclose(half._episode_dynamics.encoder_offsets, full._episode_dynamics.encoder_offsets / 2)
    assert half._episode_dynamics.latency == round(full._episode_dynamics.latency / 2)
    assert none._episode_dynamics.latency == 0 and not none._episode_dynamics.encoder_offsets.any()
    np.testing.assert_array_equal(none._randomizer.noise, 0.0)
    np.testing.assert_allclose(half._randomizer.noise, full._randomizer.noise / 2)
    kicked = {}
    for env in (full, half):
        before = env.pelvis_velocity()[:2].copy()
        env._randomizer.push(env.data, env._episode_dynamics, env._episode_dynamics.next_push, env.control_period,
                             env.np_random)
        kicked[env] = np.linalg.norm(env.pelvis_velocity()[:2] - before)
    assert kicked[half] == pytest.approx(kicked[full] / 2)


def test_a_ramped_run_draws_each_episode_at_the_strength_of_its_samples_from_the_first(tmp_path, monkeypatch):
    from gaitlab.envs.dynamics import Randomizer
    from gaitlab.train import train
    from tests.helpers import TINY

    strengths = []
    draw = Randomizer.draw
    monkeypatch.setattr(Randomizer, "draw", lambda self, *args: strengths.append(self.strength) or draw(self, *args))
    cfg = compose([*RANDOMIZED, *TINY, "dynamics.ramp=[512,1536]", "train.total_timesteps=2048", f"run.root={tmp_path}"])
    train(cfg)
    rollout = cfg.ppo.n_steps * cfg.train.n_envs
    expected = {min(max((n - 512) / 1024, 0.0), 1.0) for n in range(0, 2048, rollout)}
    assert strengths[:cfg.train.n_envs] == [0.0] * cfg.train.n_envs  # SB3's first reset: nominal
    assert set(strengths) == expected and len(expected) > 2
    with pytest.raises(ConfigError, match=r"dynamics.ramp.*must be \[start, end\]"):
        compose([*RANDOMIZED, "dynamics.ramp=[5,5]"])
    with pytest.raises(ConfigError, match="dynamics.ramp.*ramps nothing on the nominal model"):
        compose(["dynamics.ramp=[0,5]"])
    with pytest.raises(ConfigError, match=r"dynamics.ramp.*must end by 4096 samples, where the last rollout"):
        compose([*RANDOMIZED, "dynamics.ramp=[0,5000]", "train.total_timesteps=8192"])


def test_a_ramp_must_end_by_the_last_rollout_of_a_resume_from_within_a_rollout():
    cfg = compose([*RANDOMIZED, "dynamics.ramp=[0,98304]", "train.total_timesteps=100000"])  # rollouts of 4096
    check_ramps_end(cfg, 0)  # from 0 the last rollout starts at 98304
    # An interrupt's checkpoint at 6096: rollouts go on from there, the last starting at 96208.
    with pytest.raises(ConfigError, match=r"dynamics.ramp=\[0, 98304\]: must end by 96208 samples, where the last "
                                          r"rollout of train.total_timesteps=100000 from the checkpoint at 6096 starts"
                                          r".*give train.total_timesteps=104400"):
        check_ramps_end(cfg, 6096)
    check_ramps_end(compose([*RANDOMIZED, "dynamics.ramp=[0,98304]", "train.total_timesteps=104400"]), 6096)


def test_a_push_of_no_strength_leaves_the_commanded_path_on_its_way():
    env = SineGaitEnv(compose([*RANDOMIZED, "dynamics.push_interval=[1.0,1.0]"]))
    env.follow_dynamics_strength(0.0)
    env.reset(seed=0)
    before = env.pelvis_velocity()[:2].copy()
    env._randomizer.push(env.data, env._episode_dynamics, 1.0, env.control_period, env.np_random)
    np.testing.assert_array_equal(env.pelvis_velocity()[:2], before)
    assert not env._episode_dynamics.recovering(1.0)


def test_each_ramps_share_is_on_the_progress_line_until_it_is_whole():
    import io

    from gaitlab.progress import Progress
    from gaitlab.train import _followers

    class Envs:
        def __init__(self):
            self.calls = []

        def env_method(self, method, value):
            self.calls.append((method, value))

    bar, envs = Progress(1000, stream=io.StringIO()), Envs()
    feet, ramp = _followers(compose([*RANDOMIZED, "dynamics.ramp=[100,300]", "ppo.style_curriculum=null",
                                     "robot=booster_t1", "robot.foot_height_ramp=[0,400]"]), bar)
    for follower in (feet, ramp):
        follower.follow(envs, 200)
    assert envs.calls == [("follow_sole_share", 0.5), ("follow_dynamics_strength", 0.5)]
    assert ", foot height 50% at the sole, randomization at 50%" in bar.line()
    for follower in (feet, ramp):
        follower.follow(envs, 300)
    assert envs.calls[-1] == ("follow_dynamics_strength", 1.0) and "randomization" not in bar.line()
    assert "foot height 75% at the sole" in bar.line()  # one ramp whole, the other still shown
