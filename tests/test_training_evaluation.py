"""Evaluations during training: eval.csv, the best policy in best/, and stopping once a run walks."""

import json

import pytest

from gaitlab import callbacks, criteria, metrics, policies, runs
from gaitlab.config import compose, load, save
from gaitlab.errors import ConfigError
from gaitlab.resume import resume
from gaitlab.train import train
from tests.helpers import TINY

EVAL = ["train.eval_every=512", "train.eval_episodes_during=2"]


def test_evaluations_are_logged_every_eval_every_samples_and_at_the_end(tmp_path):
    run = train(compose([*TINY, *EVAL, "train.total_timesteps=2048", f"run.root={tmp_path}", "run.name=e"]))
    rows = runs.read_csv(run.eval_csv)
    assert list(rows.columns) == callbacks.EVAL_COLUMNS
    assert rows.timesteps.tolist() == [512, 1024, 1536, 2048]
    assert (rows.survival_min <= rows.survival_steps).all() and not rows.walks.any()
    assert (rows.eval_s > 0).all() and rows.wall_s.is_monotonic_increasing
    # before any walk, the best is the longest mean survival
    kept = json.loads((run.best / runs.BEST_EVALUATION).read_text())
    assert kept["evaluation"]["survival_steps"] == rows.survival_steps.max()
    assert kept["evaluation"]["timesteps"] == rows.timesteps[rows.survival_steps.idxmax()]
    policy, source = policies.load(run.best)
    assert source.timesteps == kept["evaluation"]["timesteps"]
    assert load(run.best / "config.yaml") == load(run.config)


@pytest.mark.parametrize("better, worse", [
    ((True, True, 600, 0.09), (False, True, 600, 0.05)),  # in style beats walking with a lower error
    ((False, True, 600, 0.09), (False, False, 600, 0.05)),  # walking beats a lower error without walking
    ((True, True, 600, 0.05), (True, True, 600, 0.08)),
    ((False, False, 300, 0.9), (False, False, 200, 0.1)),  # before any walk, survival decides
    ((False, False, 600, 0.19), (False, False, 600, 0.22)),  # and then, all survived, the velocity error
])
def test_the_best_policy_walks_in_style_first_then_walks_then_tracks_the_command_best(better, worse):
    assert callbacks._score(*better) > callbacks._score(*worse)


def test_the_progress_line_shows_the_stride_period_beside_the_asked_one_and_what_is_off_style():
    mean = {"survival_steps": 600.0, "velocity_error": 0.0812, "stride_period": 0.3125}
    off = ["stride 0.31 s of 0.84"]
    assert (callbacks.evaluation_summary(mean, 0.84, 600, walked=True, off_style=off)
            == "eval 600/600 steps, 0.08 m/s, stride 0.31 s of 0.84 walks, off style: stride 0.31 s of 0.84")
    styled = {**mean, "stride_period": 0.8375}
    assert (callbacks.evaluation_summary(styled, 0.84, 600, walked=True, off_style=[])
            == "eval 600/600 steps, 0.08 m/s, stride 0.84 s of 0.84 walks in style")
    # no complete stride yet: no stride period to show
    fallen = {**mean, "survival_steps": 41.6, "stride_period": float("nan")}
    assert callbacks.evaluation_summary(fallen, 0.84, 600, walked=False, off_style=off) == "eval 42/600 steps, 0.08 m/s"
    assert (callbacks.evaluation_summary(fallen, 0.84, 600, walked=False, off_style=off, ever_walked=False)
            == "eval 42/600 steps, 0.08 m/s (no evaluation has walked yet)")
    # fallen within the warm-up: no velocity error either
    early = {**fallen, "velocity_error": float("nan")}
    assert callbacks.evaluation_summary(early, 0.84, 600, walked=False, off_style=off) == "eval 42/600 steps"


def test_walks_needs_every_episode_to_last_and_a_small_velocity_error():
    def result(survivals, error):
        return {"episodes": [{"survival_steps": s} for s in survivals], "mean": {"velocity_error": error}}

    assert criteria.walks(result([600, 600], 0.1), 600)
    assert not criteria.walks(result([600, 599], 0.05), 600)
    assert not criteria.walks(result([600, 600], 0.11), 600)
    assert not criteria.walks(result([600, 600], float("nan")), 600)


def test_stop_after_in_style_ends_the_run_after_that_many_evaluations_in_style(tmp_path, monkeypatch):
    monkeypatch.setattr(criteria, "walks", lambda result, steps: True)
    styles = iter([["stride 0.40 s of 0.84"], [], [], []])  # the first walks off style, the rest in it
    monkeypatch.setattr(criteria, "off_style", lambda result, leg_scale=1.0: next(styles))
    run = train(compose([*TINY, "train.eval_every=256", "train.eval_episodes_during=1", "train.stop_after_in_style=2",
                         "train.total_timesteps=100000", f"run.root={tmp_path}", "run.name=stop"]))
    status = runs.read_status(run)
    rows = runs.read_csv(run.eval_csv)
    assert status["state"] == runs.COMPLETED and "walked in style in 2 evaluations in a row" in status["stopped"]
    assert rows.walks.tolist() == [1, 1, 1] and rows.in_style.tolist() == [0, 1, 1]
    assert run.model.is_file()


def test_stop_after_in_style_needs_evaluations():
    with pytest.raises(ConfigError, match="train.stop_after_in_style=3: needs evaluations"):
        compose(["train.stop_after_in_style=3", "train.eval_every=0"])


def test_the_old_stopping_key_is_refused_with_its_successor_and_read_from_old_configs(tmp_path):
    with pytest.raises(ConfigError, match="^train.stop_after_walking: renamed train.stop_after_in_style .*"
                                          "use train.stop_after_in_style=3$"):
        compose(["train.stop_after_walking=3"])
    saved = tmp_path / "config.yaml"
    save(compose([]), saved)
    saved.write_text(saved.read_text().replace("stop_after_in_style: null", "stop_after_walking: 4"))
    assert load(saved).train.stop_after_in_style == 4


@pytest.mark.parametrize("clearance, stride, expected", [
    (0.205, 0.84, []),
    (0.219, 0.799, []),  # inside both bands
    (0.150, 0.84, ["clearance 0.150 m of 0.200"]),
    (0.20, 0.405, ["stride 0.41 s of 0.84"]),  # a second touch-down per swing
    (float("nan"), float("nan"), ["clearance unmeasured of 0.200", "stride unmeasured of 0.84"]),
])
def test_off_style_names_what_misses_the_asked_clearance_and_period(clearance, stride, expected):
    episode = {key: float("nan") for key in metrics.METRIC_KEYS}
    episode.update(clearance=clearance, clearance_target=0.2, stride_period=stride, stride_period_target=0.84)
    result = {"episodes": [episode, episode], "mean": {"velocity_error": 0.05}}
    assert criteria.off_style(result) == expected
    episode["survival_steps"] = 600
    assert criteria.in_style(result, 600) == (not expected)


def test_old_evaluations_are_judged_in_style_from_their_clearance_and_stride():
    import pandas as pd

    style = compose(["style=clearance_0.20"]).style
    old = pd.DataFrame({"walks": [1, 1, 0], "clearance": [0.15, 0.205, 0.20], "stride_period": [0.84, 0.83, 0.84]})
    assert criteria.evaluations_in_style(old, style).tolist() == [False, True, False]
    mixed = old.assign(in_style=[1, float("nan"), float("nan")])  # a log that gained the column on resume
    assert criteria.evaluations_in_style(mixed, style).tolist() == [True, True, False]


def test_resume_drops_evaluations_after_its_checkpoint(tmp_path):
    run = train(compose([*TINY, *EVAL, "train.total_timesteps=1024", "train.checkpoint_every=512",
                         f"run.root={tmp_path}", "run.name=r"]))
    with run.eval_csv.open("a") as f:
        f.write("999999,1.0,30,30,,,,0.05,0,0.1\n")  # as if logged after the last checkpoint
    resume(run.root, ["train.total_timesteps=2048"])
    rows = runs.read_csv(run.eval_csv)
    assert rows.timesteps.tolist() == [512, 1024, 1536, 2048]


def test_status_shows_the_samples_trained_between_checkpoints(tmp_path, monkeypatch):
    written = []
    original = callbacks.write_status

    def recording(run, state, **fields):
        written.append((state, fields.get("timesteps")))
        original(run, state, **fields)

    monkeypatch.setattr(callbacks, "write_status", recording)
    monkeypatch.setattr(callbacks.StatusUpdater, "STATUS_INTERVAL_S", 0.0)
    train(compose([*TINY, "train.total_timesteps=1024", "train.checkpoint_every=100000", f"run.root={tmp_path}"]))
    assert [timesteps for state, timesteps in written if state == runs.RUNNING] == [0, 256, 512, 768]
