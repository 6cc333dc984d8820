"""Every reward term against its equation (eq. 1-10): hand-worked cases, then real MuJoCo states."""

import copy
import math

import mujoco
import numpy as np
import pytest

from gaitlab import reward
from gaitlab.config import compose
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.schema import AblationConfig

NONE = AblationConfig(name="none", imitation_weight=0.5, performance_weight=0.5, normalize_imitation=True)


def test_nominal_imitation_by_hand():
    assert reward.nominal_imitation([0.1, 0.0], [0.1, 0.0], 0.05) == pytest.approx(1.0)
    # One foot 5 cm off: exp(-0.05^2 / 0.05^2) = exp(-1).
    assert reward.nominal_imitation([0.1, 0.0], [0.05, 0.0], 0.05) == pytest.approx(math.exp(-1))
    assert reward.nominal_imitation([0.05, 0.05], [0.0, 0.0], 0.05) == pytest.approx(math.exp(-2))
    # a robot half Cassie's size: half the tolerance, so 2.5 cm off costs what 5 cm costs Cassie
    assert reward.imitation_tolerance(1.0) == 0.05
    assert reward.nominal_imitation([0.05, 0.0], [0.025, 0.0], reward.imitation_tolerance(0.5)) == pytest.approx(math.exp(-1))


def test_normalized_imitation_is_zero_at_the_lower_bound_and_negative_below():
    assert reward.normalized_imitation(0.4) == pytest.approx(0.0)
    assert reward.normalized_imitation(1.0) == pytest.approx(1.0)
    assert reward.normalized_imitation(0.1) == pytest.approx(-0.5)


def test_velocity_penalty_by_hand():
    # |v - c|^2 / max(0.1^2, 0.5 |c|^2): command 0.6 m/s -> scale 0.18.
    assert reward.velocity_penalty([0.3, 0.0, 0.0], [0.6, 0.0]) == pytest.approx(0.09 / 0.18)
    # A zero command uses the 0.1 m/s floor.
    assert reward.velocity_penalty([0.1, 0.0, 0.0], [0.0, 0.0]) == pytest.approx(1.0)
    # The authors' code also counts vz^2, only when asked.
    assert reward.velocity_penalty([0.6, 0.0, 0.3], [0.6, 0.0]) == pytest.approx(0.0)
    assert reward.velocity_penalty([0.6, 0.0, 0.3], [0.6, 0.0], penalize_vertical=True) == pytest.approx(0.09 / 0.18)
    # A ceiling on the scale (not in the paper) weighs a fast command's error as a slow one's ...
    assert reward.velocity_penalty([0.3, 0.0, 0.0], [0.6, 0.0], max_scale=0.1) == pytest.approx(0.09 / 0.01)
    assert reward.velocity_penalty([0.3, 0.0, 0.0], [0.6, 0.0], max_scale=0.2) == pytest.approx(0.09 / 0.04)
    # ... and leaves a command whose scale is below it as it was.
    assert reward.velocity_penalty([0.1, 0.0, 0.0], [0.1, 0.0], max_scale=0.2) == pytest.approx(0.0)
    assert reward.velocity_penalty([0.0, 0.0, 0.0], [0.2, 0.0], max_scale=0.2) == pytest.approx(0.04 / 0.02)


def test_orientation_penalty_by_hand():
    assert reward.orientation_penalty([1.0, 0.0, 0.0, 0.0]) == pytest.approx(0.0)
    # A 90 degree yaw: sin^2(45 deg) / 0.1 = 5.
    half = math.radians(45)
    assert reward.orientation_penalty([math.cos(half), 0, 0, math.sin(half)]) == pytest.approx(5.0)
    # q and -q are the same orientation.
    assert reward.orientation_penalty([-math.cos(half), 0, 0, -math.sin(half)]) == pytest.approx(5.0)


def test_performance_regularization_and_termination_by_hand():
    assert reward.performance(0.0, 0.0) == pytest.approx(1.0)
    assert reward.performance(1.0, 2.0) == pytest.approx(0.75 * math.exp(-1) + 0.25 * math.exp(-2))
    assert reward.regularization([0.0, 0.0]) == pytest.approx(0.1)
    assert reward.regularization([0.01, 0.02]) == pytest.approx(0.1 * math.exp(-0.0005 / 0.001))
    assert reward.termination(True) == -10.0
    assert reward.termination(False) == 0.0


def test_total_with_each_ablation():
    no_imitation = AblationConfig(name="no_imitation", imitation_weight=0.0, performance_weight=1.0,
                                  normalize_imitation=True)
    unnormalized = AblationConfig(name="unnormalized", imitation_weight=0.5, performance_weight=0.5,
                                  normalize_imitation=False)
    nominal, performance, regularization = 0.7, 0.6, 0.05
    assert reward.total(reward.imitation(nominal, NONE), performance, regularization, -10.0, NONE) == pytest.approx(
        0.5 * (0.7 - 0.4) / 0.6 + 0.5 * 0.6 + 0.05 - 10)
    assert reward.total(reward.imitation(nominal, no_imitation), performance, regularization, 0.0,
                        no_imitation) == pytest.approx(0.6 + 0.05)
    assert reward.total(reward.imitation(nominal, unnormalized), performance, regularization, 0.0,
                        unnormalized) == pytest.approx(0.5 * 0.7 + 0.5 * 0.6 + 0.05)


def test_vectorised_terms_equal_scalar_loop():
    rng = np.random.default_rng(0)
    h_ref, h_foot = rng.uniform(0, 0.12, (20, 2)), rng.uniform(0, 0.12, (20, 2))
    velocity, command = rng.normal(0, 0.5, (20, 3)), rng.normal(0, 0.5, (20, 2))
    quat = rng.normal(size=(20, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    np.testing.assert_allclose(reward.nominal_imitation(h_ref, h_foot, 0.05),
                               [reward.nominal_imitation(a, b, 0.05) for a, b in zip(h_ref, h_foot)])
    np.testing.assert_allclose(reward.velocity_penalty(velocity, command),
                               [reward.velocity_penalty(v, c) for v, c in zip(velocity, command)])
    np.testing.assert_allclose(reward.orientation_penalty(quat), [reward.orientation_penalty(q) for q in quat])


def _expected_terms(env: SineGaitEnv, steps: int, phase_offset: float) -> dict[str, float]:
    """The paper's equations evaluated on the env's MuJoCo state, read by name."""
    model, data = env.model, copy.copy(env.data)
    mujoco.mj_kinematics(model, data)
    cfg = env.config
    t = steps * 0.03
    # eq. 11 from the style's clearance h - dh and ratio dh/h: h = clearance / (1 - ratio), dh = ratio h
    clearance, ratio, period = cfg.style.clearance, cfg.style.double_support_ratio, cfg.style.period
    h = clearance / (1 - ratio)
    dh = ratio * h
    phase = 2 * math.pi * t / period + phase_offset
    h_ref = [max(0.0, h * math.sin(phase) - dh), max(0.0, h * math.sin(phase + math.pi) - dh)]
    h_foot = [data.body("left-foot").xpos[2] - 0.055, data.body("right-foot").xpos[2] - 0.055]
    nominal = math.exp(-((h_ref[0] - h_foot[0]) ** 2 + (h_ref[1] - h_foot[1]) ** 2) / 0.05**2)
    vx, vy = data.qvel[0], data.qvel[1]  # free joint: world-frame linear velocity
    cx, cy = cfg.command.vx, cfg.command.vy
    p_v = ((vx - cx) ** 2 + (vy - cy) ** 2) / max(0.1**2, 0.5 * (cx**2 + cy**2))
    w, x, y, z = data.body("cassie-pelvis").xquat
    p_o = (x * x + y * y + z * z) / 0.1
    shin = [data.joint("left-shin").qpos[0], data.joint("right-shin").qpos[0]]
    return {
        "phase": phase,
        "r_imitation_nominal": nominal,
        "r_imitation": (nominal - 0.4) / 0.6,
        "r_performance": 0.75 * math.exp(-p_v) + 0.25 * math.exp(-p_o),
        "r_regularization": 0.1 * math.exp(-(shin[0] ** 2 + shin[1] ** 2) / 0.001),
        "h_ref": h_ref,
        "h_foot": h_foot,
    }


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_info_terms_match_the_equations_on_real_states(env, seed):
    _, info = env.reset(seed=seed)
    phase_offset = info["phase"]
    assert phase_offset in (0.0, math.pi)
    rng = np.random.default_rng(seed)
    for step in range(1, 16):
        _, total, terminated, _, info = env.step(rng.uniform(-0.3, 0.3, 10))
        expected = _expected_terms(env, step, phase_offset)
        for key in ("phase", "r_imitation_nominal", "r_imitation", "r_performance", "r_regularization"):
            assert info[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-12), key
        np.testing.assert_allclose(info["h_ref"], expected["h_ref"], atol=1e-12)
        np.testing.assert_allclose(info["h_foot"], expected["h_foot"], atol=1e-12)
        assert info["r_termination"] == (-10.0 if terminated else 0.0)
        # Gymnasium's rule: the reward is the weighted sum of the terms in info (eq. 1).
        assert total == pytest.approx(0.5 * info["r_imitation"] + 0.5 * info["r_performance"]
                                      + info["r_regularization"] + info["r_termination"])
        if terminated:
            break


def _one_step_with_and_without(model, option):
    """The info of one step from the same state and action, with the paper's reward and with `option`,
    and the pelvis velocity [vx, vy, vz] reached."""
    infos = []
    for overrides in (["sim=paper"], ["sim=paper", option]):
        environment = SineGaitEnv(compose(overrides), model=model)
        environment.reset(seed=3)
        infos.append(environment.step(np.full(10, 0.2))[4])
    return infos[0], infos[1], environment.data.qvel[:3].copy()


def test_authors_vertical_velocity_option_changes_only_performance(model):
    a, b, (vx, vy, vz) = _one_step_with_and_without(model, "task.penalize_vertical_velocity=true")
    error = (vx - 0.6) ** 2 + vy**2
    assert vz != 0
    np.testing.assert_allclose(b["r_performance"] - a["r_performance"],
                               0.75 * (math.exp(-(error + vz**2) / 0.18) - math.exp(-error / 0.18)), atol=1e-12)
    assert a["r_imitation_nominal"] == b["r_imitation_nominal"]


def test_velocity_scale_ceiling_option_changes_only_performance(model):
    a, b, (vx, vy, _) = _one_step_with_and_without(model, "task.max_velocity_scale=0.1")
    error = (vx - 0.6) ** 2 + vy**2  # the forward command, 0.6 m/s: the paper's scale is 0.18, the cap's 0.01
    np.testing.assert_allclose(b["r_performance"] - a["r_performance"],
                               0.75 * (math.exp(-error / 0.01) - math.exp(-error / 0.18)), atol=1e-12)
    assert a["r_imitation_nominal"] == b["r_imitation_nominal"]
    assert a["r_regularization"] == b["r_regularization"]
