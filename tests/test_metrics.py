"""Style metrics on synthetic traces whose answers are known by construction."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from gaitlab import metrics, reference
from gaitlab.schema import StyleConfig

PAPER = StyleConfig(name="paper", clearance=0.12, double_support_ratio=0.2, period=0.84)
DT = 0.03  # s per control step
STANDING_STEPS = 66  # t = 0.03 ... 1.98 s: the 2 s warm-up exactly
PERIOD_STEPS = 28  # 0.84 s
LEFT_SWING, RIGHT_SWING = range(2, 12), range(16, 26)  # airborne steps within a period
LEFT_PEAK, RIGHT_PEAK = 0.10, 0.14  # m


def walking_trace(periods: int) -> dict[str, np.ndarray]:
    """2 s of standing, then `periods` periods of 28 steps: each foot swings 10 steps; 8 of 28 steps have both down."""
    n = STANDING_STEPS + periods * PERIOD_STEPS
    contact = np.ones((n, 2), dtype=bool)
    height = np.zeros((n, 2))
    for start in range(STANDING_STEPS, n, PERIOD_STEPS):
        for foot, (swing, peak) in enumerate(((LEFT_SWING, LEFT_PEAK), (RIGHT_SWING, RIGHT_PEAK))):
            steps = [start + k for k in swing]
            contact[steps, foot] = False
            height[steps, foot] = peak / 2
            height[steps[4], foot] = peak
    return {"t": DT * np.arange(1, n + 1), "contact": contact, "height": height}


def steps_frame(trace: dict[str, np.ndarray], episode: int = 0, error: float = 0.0,
                style: StyleConfig = PAPER) -> pd.DataFrame:
    """A steps DataFrame (gaitlab.evaluate's columns) of a trace, commanded 0.6 m/s forward in `style`."""
    n = len(trace["t"])
    frame = {"episode": episode, "step": np.arange(1, n + 1), "t": trace["t"], "phase": 0.0}
    for foot, side in enumerate(metrics.SIDES):
        frame[f"h_foot_{side}"] = trace["height"][:, foot]
        frame[f"h_ref_{side}"] = trace["height"][:, foot] + error
        frame[f"contact_{side}"] = trace["contact"][:, foot]
        frame[f"v_foot_{side}"] = 0.0
    return pd.DataFrame({**frame, "pelvis_x": 0.0, "pelvis_y": 0.0, "pelvis_z": 1.0, "pelvis_vx": 0.6,
                         "pelvis_vy": 0.0, "command_vx": 0.6, "command_vy": 0.0, **metrics.style_columns(style)})


def test_swings_are_complete_airborne_runs_only():
    #                          0  1  2  3  4  5  6  7  8
    contact = np.array([0, 1, 0, 0, 1, 0, 1, 1, 0], dtype=bool)
    height = np.where(contact, 0.0, 0.05)
    # steps 0 (cut by the start) and 8 (cut by the end) are not complete swings
    assert metrics.swings(contact, height) == [slice(2, 4), slice(5, 6)]
    assert metrics.swings(np.ones(5, dtype=bool), np.zeros(5)) == []
    assert metrics.swings(np.zeros(5, dtype=bool), np.full(5, 0.05)) == []


def test_a_stance_foot_rocking_off_the_ground_for_a_moment_is_not_a_step():
    trace = walking_trace(periods=5)
    contact, time, height = trace["contact"].copy(), trace["t"], trace["height"].copy()
    # The left foot leaves the ground by 3 mm for one step in the middle of each of its stances.
    for start in range(STANDING_STEPS, len(time), PERIOD_STEPS):
        contact[start + 20, 0], height[start + 20, 0] = False, 0.003
    assert metrics.clearance(height, contact) == pytest.approx((LEFT_PEAK + RIGHT_PEAK) / 2)
    assert metrics.stride_period(contact, height, time) == pytest.approx(28 * DT)
    # Just under MIN_SWING_HEIGHT is still rocking; at it, a step.
    height[STANDING_STEPS + 20, 0] = metrics.MIN_SWING_HEIGHT
    assert len(metrics.swings(contact[:, 0], height[:, 0])) == 5 + 1


def test_walking_trace_gives_the_gait_it_was_built_with():
    trace = walking_trace(periods=5)
    contact, time, height = trace["contact"], trace["t"], trace["height"]
    # Mean peak over both feet's swings, equally many of each.
    assert metrics.clearance(height, contact) == pytest.approx((LEFT_PEAK + RIGHT_PEAK) / 2)
    # Both feet down in 8 of every 28 steps after the standing warm-up (which would raise it).
    assert metrics.double_support_fraction(contact, time) == pytest.approx(8 / 28)
    assert contact.all(axis=1).mean() > 8 / 28
    # Touch-downs of each foot are one period apart.
    assert metrics.stride_period(contact, height, time) == pytest.approx(28 * DT)


def test_foot_speeds_are_the_fastest_rise_and_fall_of_each_swing_and_the_fall_at_touch_down():
    trace = walking_trace(periods=3)
    velocity = np.full_like(trace["height"], 9.0)  # in stance (and standing): not part of any swing
    left_rises, right_rise = iter([1.0, 2.0, 3.0]), 4.0
    for start in range(STANDING_STEPS, len(velocity), PERIOD_STEPS):
        for foot, (swing, rise) in enumerate(((LEFT_SWING, next(left_rises)), (RIGHT_SWING, right_rise))):
            steps = [start + k for k in swing]
            velocity[steps[:5], foot] = [0.5 * rise, rise, 0.5 * rise, 0.2, 0.0]  # up to the peak
            velocity[steps[5:], foot] = [-0.1, -0.3, -1.5 * rise, -0.4, -0.25 * rise]  # down, then landing
    args = (velocity, trace["contact"], trace["height"])
    assert metrics.peak_lift_speed(*args) == pytest.approx(np.mean([1.0, 2.0, 3.0, 4.0, 4.0, 4.0]))
    assert metrics.peak_drop_speed(*args) == pytest.approx(1.5 * np.mean([1.0, 2.0, 3.0, 4.0, 4.0, 4.0]))
    assert metrics.landing_speed(*args) == pytest.approx(0.25 * np.mean([1.0, 2.0, 3.0, 4.0, 4.0, 4.0]))
    standing = (np.zeros((10, 2)), np.ones((10, 2), dtype=bool), np.zeros((10, 2)))
    for speed in (metrics.peak_lift_speed, metrics.peak_drop_speed, metrics.landing_speed):
        assert math.isnan(speed(*standing))


def test_mean_pelvis_height_is_over_the_steps_after_the_warm_up():
    time = DT * np.arange(1, 101)
    height = np.where(time > metrics.WARMUP_S, 0.9, 1.0)
    assert metrics.mean_pelvis_height(height, time) == pytest.approx(0.9)


def test_final_path_error_is_the_distance_from_the_integrated_command_at_the_end():
    time = DT * np.arange(1, 101)
    command = np.tile([0.6, -0.2], (100, 1))
    drifting = command * time[:, None] + np.outer(time / time[-1], [0.3, 0.4])  # 0.5 m off by the end
    assert metrics.final_path_error(drifting, command, time) == pytest.approx(0.5)
    switched = command.copy()
    switched[50:] = [0.3, 0.0]
    assert math.isnan(metrics.final_path_error(drifting, switched, time))


def test_velocity_error_is_the_mean_norm_after_the_warm_up():
    time = DT * np.arange(1, 201)
    command = np.array([0.6, 0.0])
    velocity = np.where(time[:, None] > 2.0, command + [0.3, 0.4], [5.0, 5.0])
    assert metrics.velocity_error(velocity, command, time) == pytest.approx(0.5)


def test_period_velocity_error_averages_the_sway_out_of_each_gait_period():
    time = DT * np.arange(1, 28 * 6 + 1)  # T = 28 steps: 2 s of warm-up, then ~4 whole periods
    command = np.array([0.6, 0.0])
    sway = 0.2 * np.column_stack([np.sin(2 * np.pi * time / PAPER.period), np.cos(2 * np.pi * time / PAPER.period)])
    velocity = command + [0.03, 0.04] + sway
    assert metrics.period_velocity_error(velocity, command, time, PAPER.period) == pytest.approx(0.05)
    assert metrics.velocity_error(velocity, command, time) > 0.15  # the sway, step by step
    # Only whole periods count: the cut-off rest of the trace (sway that does not cancel) is left out.
    cut = slice(0, len(time) - 21)
    assert metrics.period_velocity_error(velocity[cut], command, time[cut], PAPER.period) == pytest.approx(0.05)
    assert math.isnan(metrics.period_velocity_error(velocity[:70], command, time[:70], PAPER.period))


def test_imitation_rmse_over_both_feet():
    height = np.zeros((10, 2))
    target = np.column_stack([np.full(10, 0.02), np.full(10, -0.02)])
    assert metrics.imitation_rmse(height, target) == pytest.approx(0.02)


def test_following_the_reference_exactly_meets_its_clearance_and_period():
    time = DT * np.arange(1, 201)
    heights = reference.reference_heights(time, PAPER)
    contact = heights == 0.0
    # T = 28 control steps, so the peaks (a quarter period in) are sampled exactly.
    assert metrics.clearance(heights, contact) == pytest.approx(PAPER.clearance)
    assert metrics.stride_period(contact, heights, time) == pytest.approx(PAPER.period)
    assert metrics.imitation_rmse(heights, heights) == 0.0


def test_episode_too_short_for_a_swing_gives_nan_and_json_null():
    short = {"t": DT * np.arange(1, 21), "contact": np.ones((20, 2), dtype=bool), "height": np.zeros((20, 2))}
    values = metrics.episode_metrics(steps_frame(short))
    for key in ("velocity_error", "period_velocity_error", "clearance", "double_support_fraction", "stride_period"):
        assert math.isnan(values[key]), key
    assert values["survival_steps"] == 20
    loaded = json.loads(metrics.to_json({"episodes": [values], "mean": values}))
    assert loaded["mean"]["clearance"] is None and loaded["episodes"][0]["survival_steps"] == 20


def test_summary_has_the_same_keys_per_episode_and_in_the_mean_with_targets_beside():
    walking = steps_frame(walking_trace(periods=5), episode=0, error=0.01)
    short = steps_frame({"t": DT * np.arange(1, 21), "contact": np.ones((20, 2), dtype=bool),
                         "height": np.zeros((20, 2))}, episode=1)
    result = metrics.summarize(pd.concat([walking, short]))
    assert [list(e) for e in result["episodes"]] == [list(metrics.METRIC_KEYS)] * 2
    assert list(result["mean"]) == list(metrics.METRIC_KEYS)
    mean = result["mean"]
    assert mean["survival_steps"] == pytest.approx((len(walking) + 20) / 2)
    # Only the walking episode has swings: the mean is its value, not dragged down by the other.
    assert mean["clearance"] == pytest.approx((LEFT_PEAK + RIGHT_PEAK) / 2)
    assert mean["imitation_rmse"] == pytest.approx((0.01 + 0.0) / 2)
    assert mean["clearance_target"] == 0.12 and mean["stride_period_target"] == 0.84
    assert mean["double_support_fraction_target"] == pytest.approx(4 * math.asin(0.2) / (2 * math.pi))


def test_first_success_is_when_the_rolling_mean_survival_reaches_300():
    import pandas as pd

    from gaitlab.criteria import first_success

    # 64 episodes of 100 steps, then episodes of 600: the mean of the last 64 reaches 300 once
    # 64 * 300 = 19200 steps are in the window, i.e. (19200 - 6400) / 500 = 25.6 -> 26 long episodes.
    survival = [100] * 64 + [600] * 40
    episodes = pd.DataFrame({"survival_steps": survival, "timesteps": np.arange(104) * 1000,
                             "wall_s": np.arange(104) * 10.0})
    samples, seconds = first_success(episodes)
    assert (samples, seconds) == (89_000.0, 890.0)  # row 64 + 26 - 1 = 89
    assert all(np.isnan(first_success(episodes.iloc[:80])))
    assert all(np.isnan(first_success(episodes.iloc[:10])))


def test_each_episode_is_measured_against_its_own_asked_style():
    clearance_0_20 = StyleConfig(name="", clearance=0.20, double_support_ratio=0.3, period=0.72)
    result = metrics.summarize(pd.concat([steps_frame(walking_trace(periods=5), episode=0),
                                          steps_frame(walking_trace(periods=5), episode=1, style=clearance_0_20)]))
    first, second = result["episodes"]
    assert (first["clearance_target"], first["stride_period_target"]) == (0.12, 0.84)
    assert (second["clearance_target"], second["stride_period_target"]) == (0.20, 0.72)
    assert second["double_support_fraction_target"] == pytest.approx(4 * math.asin(0.3) / (2 * math.pi))
    # The same measured gait: only the targets beside it differ.
    assert first["clearance"] == second["clearance"]


def test_a_style_of_ranges_asks_for_no_one_value():
    ranged = StyleConfig(name="range", clearance=[0.08, 0.22], double_support_ratio=0.2, period=0.84)
    assert all(math.isnan(value) for value in metrics.style_targets(ranged).values())
