"""One policy, any style: ranges in the config, draws per episode, conditioning, evaluation anywhere."""

import dataclasses
import json
import math
import shutil

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from gaitlab import conditioning, config, metrics, render, reward, rollout_config, schema
from gaitlab.cli import app
from gaitlab.config import compose, load, save
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.errors import ConfigError, GaitlabError
from gaitlab.evaluate import episode_records
from gaitlab.criteria import goals, single_style_comparison, within_single_style
from gaitlab.grid import at_point, grid_points, random_points
from gaitlab.style_map import style_comparison_markdown
from tests.helpers import TINY

RANGED = ["sim=paper", "style=range", "command=range"]
DT = 0.03


@pytest.fixture
def ranged_env(model):
    environment = SineGaitEnv(compose(RANGED), model=model)
    yield environment
    environment.close()


def test_the_default_ranges_hold_the_papers_styles_and_commands():
    cfg = compose(RANGED)
    for option in ("paper", "clearance_0.20", "double_support_0.3", "period_0.72"):
        style = compose([f"style={option}"]).style
        for key in schema.STYLE_KEYS:
            low, high = schema.bounds(getattr(cfg.style, key))
            assert low < getattr(style, key) < high, (option, key)
    for option in ("forward", "lateral", "diagonal_back"):
        command = compose([f"command={option}"]).command
        for key in schema.COMMAND_KEYS:
            low, high = schema.bounds(getattr(cfg.command, key))
            assert low < getattr(command, key) < high, (option, key)


def test_the_observed_style_maps_the_default_range_to_unit_range():
    style = compose(["style=range"]).style
    ends = np.array([schema.bounds(getattr(style, key)) for key in schema.STYLE_KEYS]).T  # [lows, highs]
    low, high = (dataclasses.replace(style, **dict(zip(schema.STYLE_KEYS, end))) for end in ends)
    np.testing.assert_allclose(conditioning.style_observation(low), -1.0)
    np.testing.assert_allclose(conditioning.style_observation(high), 1.0)


@pytest.mark.parametrize("override, fragment", [
    ("style.clearance=[0.2,0.1]", "style.clearance=[0.2, 0.1]: an empty range"),
    ("style.clearance=[0.1]", "a range is [low, high], two numbers"),
    ("style.double_support_ratio=[0.5,1.0]", "style.double_support_ratio=[0.5, 1.0]: must be in [0, 1)"),
    ("style.period=[0.03,0.8]", "at least two control steps"),
    ("style.clearance=[-0.1,0.2]", "must be > 0"),
    ("command.vx=[0,fast]", "command.vx=[0, 'fast']: a range is [low, high], two numbers"),
    ("task.resample_every=0", "task.resample_every=0: must be a positive number"),
])
def test_an_empty_or_impossible_range_is_one_line_naming_the_key(override, fragment):
    with pytest.raises(ConfigError) as error:
        compose(["style=range", override])
    assert fragment in str(error.value) and "\n" not in str(error.value)


def test_each_episode_draws_its_style_and_command_within_the_ranges_and_observes_them(ranged_env):
    cfg = ranged_env.config
    drawn = set()
    for seed in range(8):
        obs, _ = ranged_env.reset(seed=seed)
        style, command = ranged_env.style, ranged_env.command
        for key in schema.STYLE_KEYS:
            low, high = schema.bounds(getattr(cfg.style, key))
            assert low <= getattr(style, key) <= high
        assert cfg.command.vx[0] <= command[0] <= cfg.command.vx[1]
        assert cfg.command.vy[0] <= command[1] <= cfg.command.vy[1]
        assert obs.shape == (43 + 3,)  # the paper's 43, then the style
        np.testing.assert_allclose(obs[41:43], command, rtol=1e-6)
        asked = np.array([style.clearance, style.double_support_ratio, style.period])
        np.testing.assert_allclose(obs[43:46], (asked - conditioning.STYLE_CENTRE) / conditioning.STYLE_HALF_SPAN,
                                   rtol=1e-5)
        drawn.add((round(style.clearance, 6), round(command[0], 6)))
    assert len(drawn) == 8  # another style and command every episode
    # The same reset seed draws the same task.
    ranged_env.reset(seed=3)
    first = (ranged_env.style, ranged_env.command.copy())
    ranged_env.reset(seed=3)
    assert ranged_env.style == first[0] and np.array_equal(ranged_env.command, first[1])


def test_the_reward_follows_the_episodes_own_style_and_command(ranged_env):
    _, info = ranged_env.reset(seed=5)
    style, command, offset = ranged_env.style, ranged_env.command, info["phase"]
    for step in range(1, 6):
        _, _, _, _, info = ranged_env.step(np.zeros(10))
        phase = 2 * math.pi * step * DT / style.period + offset
        h, dh = style.clearance / (1 - style.double_support_ratio), style.double_support_ratio * style.clearance / (
            1 - style.double_support_ratio)
        expected = [max(0.0, h * math.sin(phase) - dh), max(0.0, h * math.sin(phase + math.pi) - dh)]
        np.testing.assert_allclose(info["h_ref"], expected, atol=1e-12)
        velocity = ranged_env.pelvis_velocity()[:3]
        p_v = reward.velocity_penalty(velocity, command)
        p_o = reward.orientation_penalty(ranged_env.pelvis_quaternion())
        assert info["r_performance"] == pytest.approx(reward.performance(p_v, p_o), rel=1e-12)
        np.testing.assert_allclose(info["target_pos"][:2], command * step * DT, atol=1e-12)


def test_fixed_styles_keep_the_papers_43_observations_and_draw_only_the_starting_foot(env):
    assert env.observation_space.shape == (43,)
    for seed in range(3):
        env.reset(seed=seed)
        # The reset drew phi0 and nothing else, as before conditioning existed: fixed-style training
        # sees the same episodes number for number.
        expected = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
        expected.integers(2)
        assert env.np_random.bit_generator.state == expected.bit_generator.state


def test_a_switch_keeps_the_phase_and_the_commanded_path_continuous(ranged_env):
    ranged_env.reset(seed=0)
    for _ in range(5):
        _, _, _, _, info = ranged_env.step(np.zeros(10))
    phase, target = ranged_env.phase, info["target_pos"][:2]
    new_style = dataclasses.replace(ranged_env.style, period=0.72)
    ranged_env.switch(new_style, np.array([0.0, 0.3]))
    assert ranged_env.phase == pytest.approx(phase, abs=1e-12)
    _, _, _, _, info = ranged_env.step(np.zeros(10))
    assert ranged_env.phase - phase == pytest.approx(2 * math.pi * DT / 0.72, rel=1e-12)
    np.testing.assert_allclose(info["target_pos"][:2], target + np.array([0.0, 0.3]) * DT, atol=1e-12)
    assert info["style"] == new_style
    np.testing.assert_allclose(ranged_env.observation()[41:43], [0.0, 0.3])


def test_resample_every_draws_a_new_task_mid_episode_without_a_jump_in_phase(model):
    env = SineGaitEnv(compose([*RANGED, "task.resample_every=4"]), model=model)
    _, info = env.reset(seed=1)
    styles, phases = [], [info["phase"]]
    for _ in range(12):
        _, _, terminated, _, info = env.step(np.zeros(10))
        assert not terminated
        styles.append(info["style"])
        phases.append(info["phase"])
    # Steps 1-4 share the episode's first draw, 5-8 the next, 9-12 the third.
    assert styles[0] == styles[3] != styles[4] == styles[7] != styles[8] == styles[11]
    for step in range(12):
        assert phases[step + 1] - phases[step] == pytest.approx(2 * math.pi * DT / styles[step].period, rel=1e-9)


def test_a_conditioned_runs_config_loads_at_one_point_and_refuses_one_outside_its_range(tmp_path, model):
    path = tmp_path / "config.yaml"
    config.save(compose(RANGED), path)
    point = ["style.clearance=0.15", "style.double_support_ratio=0.25", "style.period=0.78",
             "command.vx=0.3", "command.vy=0.1"]
    cfg = config.load(path, point)
    assert (cfg.style.clearance, cfg.style.double_support_ratio, cfg.style.period) == (0.15, 0.25, 0.78)
    assert (cfg.command.vx, cfg.command.vy) == (0.3, 0.1) and cfg.style.observed
    env = SineGaitEnv(cfg, model=model)
    obs, _ = env.reset(seed=0)
    assert env.style.clearance == 0.15 and obs.shape == (46,)
    np.testing.assert_allclose(obs[41:43], [0.3, 0.1], rtol=1e-6)
    with pytest.raises(ConfigError, match=r"style.clearance=0.3: outside the range the run was trained on, "
                                          r"\[0.08, 0.22\]"):
        config.load(path, ["style.clearance=0.3"])
    with pytest.raises(ConfigError, match="command.vy=\\[-0.5, 0.0\\]: outside the range"):
        config.load(path, ["command.vy=[-0.5,0.0]"])
    # A branch, a new experiment, may widen the range.
    assert config.load(path, ["style.clearance=[0.05,0.3]"], within_ranges=False).style.clearance == [0.05, 0.3]
    # A fixed-style run has no range to stay in: another style is an experiment, as before.
    config.save(compose(["style=paper"]), path)
    assert config.load(path, ["style.clearance=0.3"]).style.clearance == 0.3


def test_the_grid_holds_the_papers_styles_and_commands_inside_the_range():
    points = grid_points(compose(RANGED))
    assert len(points) == 27 * 3
    assert {"style.clearance": 0.12, "style.double_support_ratio": 0.2, "style.period": 0.84,
            "command.vx": 0.6, "command.vy": 0.0} in points
    narrow = compose([*RANGED, "style.clearance=[0.1,0.14]", "command=forward"])
    assert {p["style.clearance"] for p in grid_points(narrow)} == {0.12}
    assert {(p["command.vx"], p["command.vy"]) for p in grid_points(narrow)} == {(0.6, 0.0)}


def test_a_points_config_is_the_one_that_loading_the_run_with_its_values_gives(tmp_path):
    path = tmp_path / "config.yaml"
    config.save(compose([*RANGED, "dynamics=randomized"]), path)
    nominal = load(path, rollout_config.as_deployed([]), allow_groups=True)
    for point in [*grid_points(nominal)[::40], *random_points(nominal, 2)]:
        overrides = rollout_config.as_deployed([f"{key}={value}" for key, value in point.items()])
        assert at_point(nominal, point) == load(path, overrides, allow_groups=True), point
    with pytest.raises(ConfigError, match="double_support_ratio"):
        at_point(nominal, {"style.double_support_ratio": 1.5})


def test_points_off_the_grid_are_drawn_inside_the_ranges_the_same_for_a_seed():
    cfg = compose([*RANGED, "style.period=0.8"])
    points = random_points(cfg, 50)
    assert points == random_points(cfg, 50) and points != random_points(cfg, 50, seed=1)
    assert {p["style.period"] for p in points} == {0.8}  # a fixed key draws nothing
    for key in ("style.clearance", "style.double_support_ratio", "command.vx", "command.vy"):
        group, name = key.split(".")
        low, high = schema.bounds(getattr(getattr(cfg, group), name))
        values = [p[key] for p in points]
        assert low <= min(values) and max(values) <= high and max(values) - min(values) > 0.8 * (high - low), key


def test_points_drawn_from_a_range_with_finer_ends_than_the_rounding_stay_inside_it():
    cfg = compose([*RANGED, "style.clearance=[0.0805,0.0815]"])
    assert {p["style.clearance"] for p in random_points(cfg, 30)} <= {0.0805, 0.081, 0.0815}


def test_goals_without_two_measured_ratios_say_so_instead_of_a_slope():
    grid = pd.DataFrame({"survival_min": [600], "velocity_error": [0.05], "clearance": [0.12],
                         "clearance_target": [0.12], "stride_period": [0.84], "stride_period_target": [0.84],
                         "style_double_support_ratio": [0.2], "double_support_fraction": [math.nan]})
    assert goals(grid, compose([]))[5] == "double-support fraction against Δh/h: no slope (measured at fewer than two Δh/h)"


def test_goals_count_the_points_that_meet_each_goal():
    grid = pd.DataFrame({
        "survival_min": [600, 600, 599, 600],
        "velocity_error": [0.05, 0.1, 0.02, 0.3],
        "clearance": [0.12, 0.141, 0.22, math.nan], "clearance_target": [0.12, 0.12, 0.2, 0.2],
        "stride_period": [0.84, 0.80, 0.76, 0.756], "stride_period_target": [0.84, 0.84, 0.72, 0.72],
        "style_double_support_ratio": [0.2, 0.2, 0.3, 0.3],
        "double_support_fraction": [0.1, 0.2, 0.3, math.nan],
    })
    lines = goals(grid, compose([]))
    assert lines[0].endswith(": 3 of 4 points (75%)")
    assert lines[1] == "velocity error <= 0.1 m/s: 3 of 4 points (75%); median 0.075 m/s"
    assert lines[2].endswith(": 2 of 4 points (50%)")  # 0.021 m off and unmeasured miss; 0.02 m off is within
    assert lines[3].endswith(": 3 of 4 points (75%)")  # 0.76 of 0.72 is 5.6 % off; 4.8 % and exactly 5 % are within
    assert lines[4] == "in style (all four): 1 of 4 points (25%)"  # the first: then clearance, survival, velocity miss
    assert lines[5] == "double-support fraction against Δh/h: slope +1.50 (0.2: 0.150, 0.3: 0.300)"


def test_goals_judge_the_clearance_at_the_robots_scale_as_each_point_is():
    grid = pd.DataFrame({"survival_min": [600], "velocity_error": [0.05], "clearance": [0.065],
                         "clearance_target": [0.0537], "stride_period": [0.56], "stride_period_target": [0.562],
                         "style_double_support_ratio": [0.2], "double_support_fraction": [0.2]})
    small = compose(["robot=berkeley_humanoid"])  # 0.0113 m off: within Cassie's 0.02 m, not within 0.02 x 0.447
    assert goals(grid, compose([]))[2].endswith(": 1 of 1 points (100%)")
    assert goals(grid, small)[2] == f"clearance within {0.02 * small.robot.leg_scale:.3g} m of the asked: 0 of 1 points (0%)"


@pytest.mark.parametrize("metric, conditioned, single, within", [
    ("velocity_error", 0.03, 0.05, True),   # better by any amount
    ("velocity_error", 0.054, 0.05, True),  # 8 % worse
    ("velocity_error", 0.056, 0.05, False),  # 12 % worse
    ("survival_steps", 600.0, 400.0, True),
    ("survival_steps", 500.0, 600.0, False),
    ("clearance", 0.13, 0.12, True),  # the style must match either way
    ("clearance", 0.10, 0.12, False),
    ("stride_period", 0.94, 0.84, False),
    ("velocity_error", math.nan, 0.05, False),  # unmeasured
])
def test_the_comparison_counts_only_the_worse_side_of_survival_and_velocity_error(metric, conditioned, single, within):
    assert within_single_style(metric, conditioned, single) is within


def test_a_conditioned_grid_is_compared_with_fixed_style_policies_at_their_points():
    grid = pd.DataFrame([
        {"style_clearance": 0.12, "style_double_support_ratio": 0.2, "style_period": 0.84, "command_vx": 0.6,
         "command_vy": 0.0, "survival_steps": 600.0, "velocity_error": 0.2, "clearance": 0.13, "stride_period": 0.84},
        {"style_clearance": 0.2, "style_double_support_ratio": 0.2, "style_period": 0.84, "command_vx": 0.6,
         "command_vy": 0.0, "survival_steps": 600.0, "velocity_error": 0.05, "clearance": 0.21, "stride_period": 0.84},
    ])
    single = {"paper": (compose(["style=paper"]), {"survival_steps": 600.0, "velocity_error": 0.04,
                                                   "clearance": 0.12, "stride_period": 0.84}),
              "clearance": (compose(["style=clearance_0.20"]), {"survival_steps": 600.0, "velocity_error": 0.08,
                                                                "clearance": 0.2, "stride_period": 0.75}),
              "lateral": (compose(["command=lateral"]), {"survival_steps": 600.0, "velocity_error": 0.05,
                                                         "clearance": 0.12, "stride_period": 0.84})}
    table = single_style_comparison(grid, single).set_index("policy")
    assert list(table.index) == ["paper", "clearance"]  # the lateral command is not a point of this grid
    assert table.loc["paper", "velocity_error_any"] == 0.2 and table.loc["paper", "velocity_error_single"] == 0.04
    assert not table.loc["paper", "velocity_error_within"] and table.loc["paper", "clearance_within"]  # 8.3 % off
    # a lower velocity error is within by any amount (0.05 against 0.08); a stride period 12 % off is not
    assert table.loc["clearance", "velocity_error_within"] and not table.loc["clearance", "stride_period_within"]
    text = style_comparison_markdown(table.reset_index(), "any")
    assert "| paper | 0.12, 0.2, 0.84 | 0.6, 0 | 600 / 600 | 0.2 / 0.04 ✗ | 0.13 / 0.12 | 0.84 / 0.84 |" in text


def test_a_schedule_switches_style_during_an_evaluation_episode(model):
    import torch
    from stable_baselines3.common.policies import ActorCriticPolicy

    cfg = compose([*RANGED, "style.clearance=0.1", "style.double_support_ratio=0.2", "style.period=0.84",
                   "command.vx=0.6", "command.vy=0.0", "task.episode_steps=20"])
    env = SineGaitEnv(cfg, model=model)
    policy = ActorCriticPolicy(env.observation_space, env.action_space, lambda _: 0.0)
    switches = [(0.3, {"style.clearance": 0.2, "style.period": 0.72}), (0.45, {"command.vy": 0.2})]
    with torch.no_grad():
        rows = list(episode_records(env, policy, seed=0, switches=switches))
    frame = pd.DataFrame(rows)
    before, after = frame[frame.t <= 0.3 + 1e-9], frame[frame.t > 0.3 + 1e-9]
    assert set(before.style_clearance) == {0.1} and set(after.style_clearance) == {0.2}
    assert set(after.style_period) == {0.72}
    assert set(frame.style_double_support_ratio) == {0.2}  # a key no switch names stays as it was
    assert set(frame.loc[frame.t > 0.45 + 1e-9, "command_vy"]) == {0.2}
    assert set(frame.loc[frame.t > 0.45 + 1e-9, "command_vx"]) == {0.6}
    assert set(frame.loc[frame.t > 0.45 + 1e-9, "style_period"]) == {0.72}  # the first switch still holds
    # An episode that switched style asked for no one target.
    assert math.isnan(metrics.episode_metrics(frame.assign(episode=0))["stride_period_target"])
    assert np.all(np.diff(frame.phase) > 0) and np.diff(frame.phase).max() < 2 * math.pi * DT / 0.72 + 1e-9
    fixed = SineGaitEnv(compose(["sim=paper"]), model=model)
    with pytest.raises(ConfigError, match="the policy observes 46 values, the env of this config gives 43"):
        next(episode_records(fixed, policy, seed=0))


def test_a_fixed_style_policy_is_not_evaluated_as_a_conditioned_one(tiny_run):
    result = CliRunner().invoke(app, ["eval", str(tiny_run), "style=range"])
    assert result.exit_code == 2 and result.stderr.count("\n") == 1
    assert "the policy observes 43 values, the env of this config gives 46" in result.stderr


@pytest.mark.parametrize("text, parsed", [
    ("6:style.clearance=0.2,style.period=0.72", (6.0, ["style.clearance=0.2", "style.period=0.72"])),
    ("0.5:command.vx=0.3", (0.5, ["command.vx=0.3"])),
])
def test_render_schedule_entries_parse(text, parsed):
    assert render.parse_at(text) == parsed


@pytest.mark.parametrize("text", ["style.clearance=0.2", "six:style.clearance=0.2", "6:", "6:style.clearance"])
def test_badly_written_render_schedule_entries_are_refused(text):
    with pytest.raises(GaitlabError, match="--at"):
        render.parse_at(text)


def test_render_switches_add_up_and_are_checked_before_rendering(tmp_path):
    path = tmp_path / "config.yaml"
    save(compose(["style=range", "command=range"]), path)
    cfg = load(path)
    schedule = [(9.0, ["command.vx=0.3"]), (3.0, ["style.clearance=0.2", "style.period=0.72"]),
                (6.0, ["style.clearance=0.1"])]
    switches, warnings = render._switches(path, cfg, [], schedule)
    assert len(warnings) == 1 and "drawn per episode from the trained ranges" in warnings[0]  # as eval says
    assert [time for time, _ in switches] == [3.0, 6.0, 9.0]
    assert switches[1][1] == {"style.clearance": 0.1}
    assert switches[2][1] == {"command.vx": 0.3}
    for bad, message in (((3.0, ["train.seed=1"]), "only command.vx"),
                         ((3.0, ["style.observed=false"]), "only command.vx"),
                         ((18.0, ["style.period=0.8"]), "the episode ends at 18 s"),
                         ((3.0, ["style.clearance=[0.1,0.2]"]), "numbers, not ranges"),
                         ((3.0, ["style.clearance=0.5"]), "outside the range")):
        with pytest.raises(GaitlabError, match=message):
            render._switches(path, cfg, [], [bad])
    with pytest.raises(GaitlabError, match="task.resample_every"):
        render._switches(path, load(path, ["task.resample_every=100"]), [], schedule)
    fixed = tmp_path / "fixed.yaml"  # a fixed-style policy: each value it never trained at is said once
    save(compose([]), fixed)
    _, warnings = render._switches(fixed, load(fixed, ["command.vx=0.3"], allow_groups=True), ["command.vx=0.3"],
                                   [(3.0, ["style.clearance=0.2"]), (6.0, ["style.period=0.72"])])
    assert warnings == ["command.vx=0.3: the policy trained at 0.6 only",
                        "--at 3:style.clearance=0.2: style.clearance=0.2: the policy trained at 0.12 only",
                        "--at 6:style.period=0.72: style.period=0.72: the policy trained at 0.84 only"]


def test_conditioned_training_eval_at_a_point_grid_style_map_and_comparison(tmp_path, trained_run):
    runner = CliRunner()
    root = tmp_path / "runs"
    trained = runner.invoke(app, ["train", *TINY, "style=range", "command=range", "train.total_timesteps=2048",
                                  "task.episode_steps=30",
                                  f"run.root={root}", "run.name=any"])
    assert trained.exit_code == 0, trained.output
    run = root / "any"
    point = ["style.clearance=0.15", "style.double_support_ratio=0.25", "style.period=0.78",
             "command.vx=0.3", "command.vy=0.1"]
    result = runner.invoke(app, ["eval", str(run), "--episodes", "1", *point])
    assert result.exit_code == 0, result.output
    assert "(reference 0.15)" in result.stderr and "(reference 0.78)" in result.stderr
    refused = runner.invoke(app, ["eval", str(run), "style.clearance=0.5"])
    assert refused.exit_code == 2 and refused.stderr.count("\n") == 1
    assert "style.clearance=0.5: outside the range the run was trained on" in refused.stderr
    widened = runner.invoke(app, ["train", f"resume={run}", "style.clearance=[0.05,0.3]"])
    assert widened.exit_code == 2 and "train resume=" in widened.stderr and "outside" not in widened.stderr
    # A style option inside the range is one point too: the policy still observes its style.
    at_paper = runner.invoke(app, ["eval", str(run), "--episodes", "1", "style=clearance_0.20"])
    assert at_paper.exit_code == 0 and "(reference 0.2)" in at_paper.stderr, at_paper.output

    gridded = runner.invoke(app, ["eval", str(run), "--grid", "--episodes", "1"])
    assert gridded.exit_code == 0, gridded.output
    grid = pd.read_csv(run / "eval" / "grid.csv")
    assert len(grid) == 81 and (grid.episodes == 1).all()
    paper = grid[(grid.style_clearance == 0.12) & (grid.style_period == 0.84) & (grid.style_double_support_ratio == 0.2)
                 & (grid.command_vx == 0.6)]
    assert len(paper) == 1 and paper.clearance_target.iloc[0] == 0.12 and paper.stride_period_target.iloc[0] == 0.84
    assert "survive 30 steps in every episode:" in gridded.stderr
    assert json.loads((run / "eval" / "grid.json").read_text())["goals"][0] in gridded.stderr
    off = runner.invoke(app, ["eval", str(run), "--off-grid", "4", "--episodes", "1"])
    assert off.exit_code == 0, off.output
    drawn = pd.read_csv(run / "eval" / "off_grid" / "grid.csv")
    assert len(drawn) == 4 and not drawn.style_clearance.isin([0.12, 0.16, 0.20]).any()
    # Another model file of the run (e.g. its best/) at the same points, written elsewhere.
    other = tmp_path / "other.zip"
    shutil.copy(run / "model.zip", other)
    elsewhere = runner.invoke(app, ["eval", str(run), "--off-grid", "4", "--episodes", "1", "--checkpoint", str(other),
                                    "--out", str(tmp_path / "other-grid")])
    assert elsewhere.exit_code == 0, elsewhere.output
    assert json.loads((tmp_path / "other-grid" / "grid.json").read_text())["model"]["path"] == str(other)
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "other-grid" / "grid.csv"), drawn)  # the same weights
    both = runner.invoke(app, ["eval", str(run), "--grid", "--off-grid", "4"])
    assert both.exit_code == 2 and both.stderr.count("\n") == 1

    plotted = runner.invoke(app, ["plot", str(run)])
    assert plotted.exit_code == 0, plotted.output
    assert (run / "plots" / "style_map.png").is_file()
    assert "- survive 30 steps in every episode:" in (run / "plots" / "style_map.md").read_text()
    assert not (run / "plots" / "reference_curves.png").exists()  # a range has no one reference

    # Beside an evaluated fixed-style policy of a grid point, the folder's plot compares the two there.
    fixed = shutil.copytree(trained_run, root / "paper-forward")
    assert runner.invoke(app, ["eval", str(fixed), "--episodes", "1"]).exit_code == 0
    compared = runner.invoke(app, ["plot", str(root)])  # where the fixed-style policy fell, its metrics are null
    assert compared.exit_code == 0, compared.output
    table = pd.read_csv(root / "plots" / "style_comparison.csv")
    assert table.policy.tolist() == ["paper-forward"]
    assert table[["style_clearance", "style_double_support_ratio", "style_period", "command_vx"]].values.tolist() \
        == [[0.12, 0.2, 0.84, 0.6]]
    assert "| paper-forward |" in (root / "plots" / "style_comparison.md").read_text()
