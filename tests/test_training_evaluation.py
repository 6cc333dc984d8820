"""Evaluations during training: eval.csv, the best policy in best/, and stopping once a run walks."""

import json

import pytest

from gaitlab import callbacks, metrics, policies, runs
from gaitlab.config import compose, load
from gaitlab.errors import ConfigError
from gaitlab.train import resume, train
from tests.helpers import TINY

EVAL = ["train.eval_every=512", "train.eval_episodes_during=2"]


def test_evaluations_are_logged_every_eval_every_samples_and_at_the_end(tmp_path):
    run = train(compose([*TINY, *EVAL, "train.total_timesteps=2048", f"run.root={tmp_path}", "run.name=e"]))
    rows = runs.read_csv(run.evaluations)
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
    ((True, 600, 0.09), (False, 600, 0.05)),  # walking beats a lower error without walking
    ((True, 600, 0.05), (True, 600, 0.08)),
    ((False, 300, 0.9), (False, 200, 0.1)),  # before any walk, survival decides
    ((False, 600, 0.19), (False, 600, 0.22)),  # and then, all survived, the velocity error
])
def test_the_best_policy_walks_first_then_tracks_the_command_best(better, worse):
    assert callbacks._score(*better) > callbacks._score(*worse)


def test_the_progress_line_shows_the_stride_period_beside_the_asked_one_once_measured():
    mean = {"survival_steps": 600.0, "velocity_error": 0.0812, "stride_period": 0.3125}
    assert callbacks.evaluation_summary(mean, 0.84, 600, walked=True) == "eval 600/600 steps, 0.08 m/s, stride 0.31 s of 0.84 walks"
    # no complete stride yet: no stride period to show
    fallen = {**mean, "survival_steps": 41.6, "stride_period": float("nan")}
    assert callbacks.evaluation_summary(fallen, 0.84, 600, walked=False) == "eval 42/600 steps, 0.08 m/s"
    # fallen within the warm-up: no velocity error either
    early = {**fallen, "velocity_error": float("nan")}
    assert callbacks.evaluation_summary(early, 0.84, 600, walked=False) == "eval 42/600 steps"


def test_walks_needs_every_episode_to_last_and_a_small_velocity_error():
    def result(survivals, error):
        return {"episodes": [{"survival_steps": s} for s in survivals], "mean": {"velocity_error": error}}

    assert metrics.walks(result([600, 600], 0.1), 600)
    assert not metrics.walks(result([600, 599], 0.05), 600)
    assert not metrics.walks(result([600, 600], 0.11), 600)
    assert not metrics.walks(result([600, 600], float("nan")), 600)


def test_stop_after_walking_ends_the_run_after_that_many_walking_evaluations(tmp_path, monkeypatch):
    monkeypatch.setattr(metrics, "walks", lambda result, steps: True)
    run = train(compose([*TINY, "train.eval_every=256", "train.eval_episodes_during=1", "train.stop_after_walking=2",
                         "train.total_timesteps=100000", f"run.root={tmp_path}", "run.name=stop"]))
    status = runs.read_status(run)
    rows = runs.read_csv(run.evaluations)
    assert status["state"] == runs.COMPLETED and "walked in 2 evaluations in a row" in status["stopped"]
    assert rows.walks.tolist() == [1, 1] and status["timesteps"] < 2000
    assert run.model.is_file()


def test_stop_after_walking_needs_evaluations():
    with pytest.raises(ConfigError, match="train.stop_after_walking=3: needs evaluations"):
        compose(["train.stop_after_walking=3", "train.eval_every=0"])


def test_resume_drops_evaluations_after_its_checkpoint(tmp_path):
    run = train(compose([*TINY, *EVAL, "train.total_timesteps=1024", "train.checkpoint_every=512",
                         f"run.root={tmp_path}", "run.name=r"]))
    with run.evaluations.open("a") as f:
        f.write("999999,1.0,30,30,,,,0.05,0,0.1\n")  # as if logged after the last checkpoint
    resume(run.root, ["train.total_timesteps=2048"])
    rows = runs.read_csv(run.evaluations)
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
