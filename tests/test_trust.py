"""Runs you can trust: resume loads or refuses, records what it changed, and names never collide."""

import json
import shutil
import pandas as pd
import pytest

from gaitlab import plots, runs
from gaitlab.config import compose, load, save, to_yaml
from gaitlab.errors import ConfigError, RunFolderError
from gaitlab.evaluate import evaluate
from gaitlab.resume import planned_config, resume
from gaitlab.train import run_name, train
from tests.helpers import TINY


@pytest.fixture
def checkpointed(tmp_path):
    """A finished tiny run with three checkpoints (at 512, 768 and 1024 samples)."""
    return train(compose([*TINY, "train.total_timesteps=1024", "train.checkpoint_every=256",
                          f"run.root={tmp_path}", "run.name=c"]))


def _logs(run):
    return {path.name: path.read_bytes() for path in (run.episodes, run.progress, run.config, run.status)}


def test_a_run_whose_checkpoints_are_all_torn_is_refused_and_left_byte_identical(checkpointed):
    for _, path in runs.checkpoints(checkpointed):
        path.write_bytes(path.read_bytes()[:1000])
    before = _logs(checkpointed)
    with pytest.raises(RunFolderError, match="none of its 3 checkpoints loads, so nothing was changed"):
        resume(checkpointed.root, ["train.total_timesteps=2048"])
    assert _logs(checkpointed) == before


def test_a_torn_newest_checkpoint_falls_back_to_the_one_before_and_pruning_keeps_the_new_ones(checkpointed):
    found = runs.checkpoints(checkpointed)
    (fallback, _), (_, newest_path) = found[-2], found[-1]
    newest_path.write_bytes(b"torn")  # killed while writing it, before the run was marked completed
    runs.write_status(checkpointed, runs.INTERRUPTED, timesteps=runs.read_status(checkpointed)["timesteps"])
    resume(checkpointed.root, ["train.total_timesteps=2048"])
    episodes = runs.read_csv(checkpointed.episodes)
    kept = [timesteps for timesteps, _ in runs.checkpoints(checkpointed)]
    assert kept[-1] == 2048 and len(kept) == 3 and fallback not in kept  # the newest three, all new
    assert newest_path.with_name(newest_path.name + ".unreadable").read_bytes() == b"torn"
    resumed = runs.read_history(checkpointed)[-1]
    assert resumed["event"] == "resume" and resumed["timesteps"] == fallback
    assert episodes.timesteps.is_monotonic_increasing


def test_a_resume_that_would_change_the_experiment_is_refused_and_points_to_branching(checkpointed):
    before = _logs(checkpointed)
    newest = runs.checkpoints(runs.RunPaths(checkpointed.root))[-1][1]
    with pytest.raises(ConfigError, match=r"style.clearance: a resume continues the same experiment.*branch a new run: "
                                          rf"gaitlab train resume={newest} style.clearance=0.2 train.total_timesteps=2048$"):
        resume(checkpointed.root, ["style.clearance=0.2", "train.total_timesteps=2048"])
    with pytest.raises(ConfigError, match=r"^style=clearance_0.20: a resume .* keeps its config groups; .*"
                                          rf"gaitlab train resume={newest} style=clearance_0.20 "
                                          r"train.total_timesteps=<more than 1024>$"):  # the run is at its budget
        resume(checkpointed.root, ["style=clearance_0.20"])
    with pytest.raises(ConfigError, match="ppo.learning_rate"):
        resume(checkpointed.root, ["ppo.learning_rate=1e-4"])
    assert _logs(checkpointed) == before


def test_a_branch_that_changes_the_observation_is_refused_before_anything_is_made(checkpointed):
    from gaitlab.resume import branch

    newest = runs.checkpoints(checkpointed)[-1][1]
    for attempt in (planned_config, branch):
        with pytest.raises(ConfigError, match=r"task.observe_last_action=true train.total_timesteps=2048: the "
                                              r"checkpoint's policy observes 43 values and this config's env gives 53"):
            attempt(newest, ["task.observe_last_action=true", "train.total_timesteps=2048"])
    assert sorted(path.name for path in checkpointed.root.parent.iterdir()) == ["c"]
    shutil.rmtree(checkpointed.checkpoints)  # a run as the repository keeps it: its dry run is refused as its resume
    with pytest.raises(RunFolderError, match="is complete at 1024 samples and it keeps no readable checkpoint"):
        planned_config(checkpointed.root, ["train.total_timesteps=2048"])


def test_every_start_and_resume_is_in_the_history_with_what_it_changed(checkpointed):
    before = _logs(checkpointed)
    planned = planned_config(checkpointed.root, ["train.total_timesteps=1536", "train.eval_every=0"])  # --dry-run's
    assert _logs(checkpointed) == before and (planned.train.total_timesteps, planned.train.eval_every) == (1536, 0)
    with pytest.raises(ConfigError, match="style.clearance: a resume continues the same experiment"):
        planned_config(checkpointed.root, ["style.clearance=0.2"])
    resume(checkpointed.root, ["train.total_timesteps=1536", "train.eval_every=0"])
    history = runs.read_history(checkpointed)
    assert [entry["event"] for entry in history] == ["train", "resume"]
    assert history[1]["timesteps"] == 1024
    assert history[1]["changed"] == {"train.total_timesteps": [1024, 1536]}
    assert load(checkpointed.config).train.total_timesteps == 1536
    assert to_yaml(load(checkpointed.config)) == to_yaml(planned)


def test_generated_run_names_hold_the_seed_and_overrides_and_never_collide(tmp_path):
    name = run_name(compose(["style.clearance=0.16", "train.seed=2", "train.threads=1"]))
    assert name.startswith("paper-forward-none-") and "-seed2-clearance0.16-" in name and "threads" not in name
    first = runs.create_run_folder(tmp_path, "same", unique=True)
    second = runs.create_run_folder(tmp_path, "same", unique=True)
    assert first.root != second.root and second.root.name == "same-2"
    with pytest.raises(RunFolderError, match="already exists; pick another run.name, or continue that run"):
        runs.create_run_folder(tmp_path, "same")


def test_an_explicit_name_held_by_a_live_run_is_not_offered_for_resuming(tmp_path):
    run = runs.create_run_folder(tmp_path, "live")
    runs.write_status(run, runs.RUNNING)
    status = json.loads(run.status.read_text())
    status["pid"] = 1  # init: alive, on this host
    run.status.write_text(json.dumps(status))
    with pytest.raises(RunFolderError, match="process 1 is training it") as error:
        runs.create_run_folder(tmp_path, "live")
    assert "resume=" not in str(error.value)


def test_plot_groups_only_equal_configs_and_labels_what_differs(trained_run, tmp_path):
    folder = tmp_path / "mixed"
    for name, overrides in {"a": ["style=clearance_0.20"], "b": [], "c": ["style.clearance=0.16"]}.items():
        run = runs.RunPaths(shutil.copytree(trained_run, folder / name))
        save(load(run.config, overrides, allow_groups=True), run.config)
    plots.plot_path(folder, tmp_path / "out")
    summary = pd.read_csv(tmp_path / "out" / "summary.csv")
    assert dict(zip(summary.run, summary.comparison)) == {
        "a": "clearance_0.20, style.clearance=0.2",
        "b": "paper, style.clearance=0.12",
        "c": "paper, style.clearance=0.16",
    }


def test_an_evaluation_records_what_it_evaluated(tiny_run, capsys):
    (tiny_run / "model.zip").unlink()
    result = evaluate(tiny_run, episodes=1, overrides=["task.episode_steps=10"])
    newest = runs.checkpoints(runs.RunPaths(tiny_run))[-1]
    assert result["model"]["path"] == str(newest[1]) and result["model"]["timesteps"] == newest[0]
    assert len(result["model"]["sha256"]) == 64 and result["overrides"] == ["task.episode_steps=10"]
    assert "using its newest checkpoint" in capsys.readouterr().err
    written = json.loads((tiny_run / "eval" / "task.episode_steps=10" / "metrics.json").read_text())
    assert written["model"] == result["model"] and written["gaitlab"]
