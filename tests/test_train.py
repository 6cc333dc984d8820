"""`gaitlab train` end to end with a tiny PPO preset: the run folder, its logs, failure and resumption."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from gaitlab import runs
from gaitlab.config import compose, load
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.errors import ConfigError, RunFailed, RunFolderError
from gaitlab.runs import checkpoints
from gaitlab.resume import resume
from gaitlab.train import train

EPISODE_COLUMNS = {"timesteps", "survival_steps", "imitation_nominal", "imitation", "performance", "return",
                   "terminated", "truncated"}


def _complete(run: runs.RunPaths, timesteps: int) -> None:
    for path in (run.config, run.episodes, run.progress, run.model, run.status, run.root / "command.txt"):
        assert path.is_file() and path.stat().st_size > 0, path
    assert checkpoints(run)
    status = runs.read_status(run)
    assert status["state"] == runs.COMPLETED and status["timesteps"] >= timesteps
    episodes = runs.read_csv(run.episodes)
    assert EPISODE_COLUMNS <= set(episodes.columns) and len(episodes) > 0
    assert (episodes.terminated | episodes.truncated).all()
    assert episodes.timesteps.is_monotonic_increasing
    progress = runs.read_csv(run.progress)
    assert progress["time/total_timesteps"].iloc[-1] == status["timesteps"]


def test_tiny_training_leaves_a_complete_run_folder(tiny_overrides):
    cfg = compose([*tiny_overrides, "style=clearance_0.20", "train.total_timesteps=2048"])
    run = train(cfg)
    _complete(run, 2048)
    assert run.root.name.startswith("clearance_0.20-forward-none-")
    assert load(run.config) == cfg
    from stable_baselines3 import PPO

    assert PPO.load(run.model).num_timesteps == runs.read_status(run)["timesteps"]


def test_resume_continues_without_duplicated_or_lost_rows(tiny_overrides):
    cfg = compose([*tiny_overrides, "train.total_timesteps=1024", "train.checkpoint_every=256", "run.name=r"])
    run = train(cfg)
    first = runs.read_csv(run.episodes)
    # Rows written after the last checkpoint (as if killed before the next) must not survive a resume.
    stray = first.iloc[[-1]].assign(timesteps=10**9)
    with run.episodes.open("a") as f:
        f.write(stray.to_csv(header=False, index=False))
        f.write("123,4.5,6")  # a torn last line
    resume(run.root, ["train.total_timesteps=2048"])
    _complete(run, 2048)
    episodes = runs.read_csv(run.episodes)
    assert episodes.timesteps.max() <= runs.read_status(run)["timesteps"]
    pd.testing.assert_frame_equal(episodes.iloc[: len(first)], first)
    assert len(episodes) > len(first)
    progress = runs.read_csv(run.progress)["time/total_timesteps"]
    assert progress.is_unique and progress.is_monotonic_increasing


def test_resume_of_a_finished_run_says_how_to_extend_it(tiny_overrides):
    run = train(compose([*tiny_overrides, "train.total_timesteps=256", "run.name=done"]))
    with pytest.raises(Exception, match="is complete, .*raise train.total_timesteps"):
        resume(run.root)


def test_a_finished_run_without_its_end_or_stopped_by_its_rule_is_not_resumed(tiny_overrides):
    run = train(compose([*tiny_overrides, "train.total_timesteps=512", "train.checkpoint_every=256", "run.name=kept"]))
    before = {path.name: path.read_bytes() for path in run.root.iterdir() if path.is_file()}
    final = checkpoints(run)[-1][1]
    final.write_bytes(b"torn")  # a torn final checkpoint: resuming from the one before would drop the end
    with pytest.raises(RunFolderError, match=r"is complete at 512 samples and its newest readable checkpoint is "
                                             r"at 256: .*gaitlab train resume=.*step_000000000256.zip$"):
        resume(run.root, ["train.total_timesteps=1024"])
    final.unlink()  # the repository keeps a finished run's policy, not its final checkpoint
    with pytest.raises(RunFolderError, match=r"is complete at 512 samples and its newest readable checkpoint is at 256"):
        resume(run.root, ["train.total_timesteps=1024"])
    for _, path in checkpoints(run):
        path.unlink()
    with pytest.raises(RunFolderError, match="is complete at 512 samples and it keeps no readable checkpoint"):
        resume(run.root, ["train.total_timesteps=1024"])
    assert {path.name: path.read_bytes() for path in run.root.iterdir() if path.is_file()} == before
    run.status.write_text('{"state": "compl')  # a corrupt status: complete or not is unknown
    with pytest.raises(RunFolderError, match=r"status.json: unreadable, so whether the run is complete is unknown"):
        resume(run.root, ["train.total_timesteps=1024"])
    run.status.unlink()  # as a shipped policy: a model and logs, no status and no checkpoint
    with pytest.raises(RunFolderError, match="keeps no checkpoint to continue from .* nothing was changed"):
        resume(run.root, ["train.total_timesteps=1024"])
    del before["status.json"]
    assert {path.name: path.read_bytes() for path in run.root.iterdir() if path.is_file()} == before
    runs.write_status(run, runs.INTERRUPTED, timesteps=384, checkpoint_timesteps=256)  # its checkpoints not kept
    with pytest.raises(RunFolderError, match="keeps no checkpoint to continue from .* nothing was changed"):
        resume(run.root, ["train.total_timesteps=1024"])
    assert before["episodes.csv"] == run.episodes.read_bytes() and before["progress.csv"] == run.progress.read_bytes()

    stopped = train(compose([*tiny_overrides, "train.total_timesteps=512", "train.eval_every=100000", "train.stop_after_in_style=4", "run.name=stopped"]))
    status = runs.read_status(stopped)
    runs.write_status(stopped, runs.COMPLETED, timesteps=status["timesteps"],
                      stopped="walked in style in 4 evaluations in a row")
    for kept in ([], ["train.stop_after_in_style=3"], ["train.stop_after_in_style=4"]):  # the rule would stop it again
        with pytest.raises(RunFolderError, match="is complete: walked in style in 4 evaluations in a row, .*"
                                                 r"train.stop_after_in_style=null \(or a K above 4\)"):
            resume(stopped.root, ["train.total_timesteps=1024", *kept])
    resume(stopped.root, ["train.total_timesteps=1024", "train.stop_after_in_style=null"])
    assert runs.read_status(stopped)["timesteps"] >= 1024


def test_a_run_stopped_after_its_last_sample_but_not_marked_completed_is_completed_by_resume(tiny_overrides):
    run = train(compose([*tiny_overrides, "train.total_timesteps=512", "train.checkpoint_every=256", "run.name=late"]))
    run.model.unlink()
    runs.write_status(run, runs.INTERRUPTED, timesteps=512, signal="SIGINT")  # Ctrl-C before it was marked completed
    resume(run.root)
    assert runs.read_status(run)["state"] == runs.COMPLETED and run.model.is_file()
    assert runs.read_status(run)["timesteps"] == 512
    assert runs.read_history(run)[-1]["event"] == "resume"


def test_a_crash_marks_the_run_failed_with_its_traceback(tiny_overrides, monkeypatch):
    calls = {"n": 0}
    original = SineGaitEnv.advance

    def failing(self, action):
        calls["n"] += 1
        if calls["n"] == 300:
            raise RuntimeError("simulated crash")
        return original(self, action)

    monkeypatch.setattr(SineGaitEnv, "advance", failing)
    with pytest.raises(RunFailed, match="simulated crash.*error.log"):
        train(compose([*tiny_overrides, "train.total_timesteps=2048", "run.name=crash"]))
    run = runs.RunPaths(Path(tiny_overrides[-1].split("=", 1)[1]) / "crash")
    assert runs.read_status(run)["state"] == runs.FAILED
    assert "RuntimeError: simulated crash" in run.error_log.read_text()
    assert runs.read_csv(run.episodes) is not None


def _gaitlab(*args, cwd):
    return subprocess.Popen([sys.executable, "-m", "gaitlab.cli", *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_real_signal_checkpoints_and_resume_finishes(tmp_path, signum):
    from tests.helpers import TINY

    args = [*TINY, "train.total_timesteps=200000", "run.name=sig", f"run.root={tmp_path}"]
    process = _gaitlab("train", *args, cwd=tmp_path)
    run = runs.RunPaths(tmp_path / "sig")
    deadline = time.monotonic() + 300  # a busy machine is slow to start training
    while time.monotonic() < deadline and not (run.episodes.exists() and len(run.episodes.read_text()) > 2000):
        time.sleep(0.2)
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == 130
    assert "interrupted at" in stderr and "resume=" in stderr and "Traceback" not in stderr
    status = runs.read_status(run)
    assert status["state"] == runs.INTERRUPTED and status["signal"] == signal.Signals(signum).name
    interrupted_at = status["timesteps"]
    assert checkpoints(run)[-1][0] == interrupted_at
    assert runs.read_csv(run.episodes).timesteps.max() <= interrupted_at
    resume(run.root, [f"train.total_timesteps={interrupted_at + 512}"])
    assert runs.read_status(run)["state"] == runs.COMPLETED


def test_cli_train_writes_the_run_and_prints_its_folder(tmp_path):
    from tests.helpers import TINY

    process = _gaitlab("train", *TINY, "style=clearance_0.20", "train.total_timesteps=512", f"run.root={tmp_path}",
                       cwd=tmp_path)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 0, stderr
    folder = Path(stdout.strip().splitlines()[-1])
    assert folder.parent == tmp_path and json.loads((folder / "status.json").read_text())["state"] == "completed"


@pytest.mark.parametrize("args, fragment", [
    (["style=fancy"], "style=fancy: unknown option; style has:"),
    (["style.double_support_ratio=1.2"], "style.double_support_ratio=1.2: must be in [0, 1)"),
    (["style.period=-1"], "style.period=-1.0: must be > 0"),
    (["resume=nowhere"], "nowhere: no such run folder"),
    (["resume=nowhere/checkpoints/step_000000000512.zip"], "no such checkpoint"),
    (["resume=nowhere/model.zip"], "not a checkpoint"),
])
def test_cli_bad_input_is_one_line_exit_2_and_no_run_folder(tmp_path, monkeypatch, args, fragment):
    from typer.testing import CliRunner

    from gaitlab.cli import app

    monkeypatch.chdir(tmp_path)  # in process: a subprocess (below) costs seconds of imports per case
    result = CliRunner().invoke(app, ["train", *args, f"run.root={tmp_path / 'runs'}"])
    assert result.exit_code == 2, result.output
    assert result.stderr.count("\n") == 1 and fragment in result.stderr
    assert not (tmp_path / "runs").exists()


def test_a_real_process_says_bad_input_in_one_line_and_exits_2(tmp_path):
    process = _gaitlab("train", "style=fancy", f"run.root={tmp_path / 'runs'}", cwd=tmp_path)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 2
    assert stderr.count("\n") == 1 and "style=fancy: unknown option" in stderr and "Traceback" not in stderr
    assert not (tmp_path / "runs").exists()


def test_kl_adaptive_learning_rate_option_follows_the_updates_kl(tiny_overrides):
    cfg = compose([*tiny_overrides, "train.total_timesteps=2048", "ppo.desired_kl=0.0001", "run.name=kl"])
    assert compose([]).ppo.desired_kl is None  # the paper's constant learning rate by default
    run = train(cfg)
    progress = runs.read_csv(run.progress).dropna(subset=["train/approx_kl"])
    rates = progress["train/learning_rate"].to_numpy()
    kls = progress["train/approx_kl"].to_numpy()
    # Each logged rate is the one the update used; it follows the previous update's KL.
    for previous_kl, before, after in zip(kls[:-1], rates[:-1], rates[1:]):
        if previous_kl > 2e-4:
            assert after == pytest.approx(max(1e-5, before / 1.5))
        elif previous_kl < 5e-5:
            assert after == pytest.approx(min(1e-2, before * 1.5))
    assert rates[-1] < rates[0]
    from stable_baselines3 import PPO

    # SB3 logs an update's figures with the next rollout, so the last update is not in progress.csv:
    # it ran (and the model keeps) the rate that followed the last logged KL.
    assert PPO.load(run.model).learning_rate.value == pytest.approx(rates[-1] / 1.5 if kls[-1] > 2e-4 else rates[-1])


def test_a_branch_with_desired_kl_switches_a_constant_rate_run_to_the_adaptive_rate(tiny_overrides):
    from stable_baselines3 import PPO

    from gaitlab.schedules import KLAdaptiveRate
    from gaitlab.resume import branch

    run = train(compose([*tiny_overrides, "train.total_timesteps=1024", "run.name=switch"]))
    assert PPO.load(run.model).learning_rate == pytest.approx(3e-4)
    branched = branch(checkpoints(run)[-1][1], ["train.total_timesteps=2048", "ppo.desired_kl=0.0001"])
    rates = runs.read_csv(branched.progress).dropna(subset=["train/approx_kl"])
    resumed = rates[rates["time/total_timesteps"] > 1024]["train/learning_rate"].to_numpy()
    assert isinstance(PPO.load(branched.model).learning_rate, KLAdaptiveRate)
    assert resumed.min() < 3e-4  # the tiny nets' KL is far above 1e-4, so the rate shrank
    assert load(branched.config).ppo.desired_kl == pytest.approx(1e-4)
    assert runs.read_history(branched)[0]["changed"] == {
        "ppo.desired_kl": [None, 1e-4], "train.total_timesteps": [1024, 2048], "run.name": ["switch", "switch-from-1024"]}


def test_a_branch_starts_a_new_run_from_a_checkpoint_and_leaves_the_source_as_it_was(tiny_overrides):
    from gaitlab.config import to_yaml
    from gaitlab.resume import branch, planned_config

    source = train(compose([*tiny_overrides, "train.total_timesteps=1024", "train.checkpoint_every=512",
                            "run.name=source"]))
    before = {path: path.read_bytes() for path in source.root.rglob("*") if path.is_file()}
    start, checkpoint = checkpoints(source)[0]
    assert start < 1024
    planned = planned_config(checkpoint, ["train.total_timesteps=1536", "ppo.desired_kl=0.0001"])  # --dry-run's
    assert not (source.root.parent / f"source-from-{start}").exists()
    run = branch(checkpoint, ["train.total_timesteps=1536", "ppo.desired_kl=0.0001"])
    assert run.root.name == f"source-from-{start}" and run.root.parent == source.root.parent
    assert {path: path.read_bytes() for path in source.root.rglob("*") if path.is_file()} == before
    assert to_yaml(load(run.config)) == to_yaml(planned)
    assert [entry["event"] for entry in runs.read_history(run)] == ["branch"]  # its start, once
    _complete(run, 1536)
    source_rows, rows = runs.read_csv(source.episodes), runs.read_csv(run.episodes)
    inherited = source_rows[source_rows.timesteps <= start]
    pd.testing.assert_frame_equal(rows.iloc[: len(inherited)], inherited)
    assert rows.timesteps.iloc[len(inherited):].min() > start
    assert load(run.config).ppo.desired_kl == pytest.approx(1e-4) and load(source.config).ppo.desired_kl is None
    with pytest.raises(Exception, match="already exists"):
        branch(checkpoint, ["train.total_timesteps=1536"])


def test_a_branch_trains_with_its_own_ppo_settings_and_keeps_the_policy_network(tiny_overrides):
    from stable_baselines3 import PPO

    from gaitlab.resume import branch
    from gaitlab.train import seed_from

    source = train(compose([*tiny_overrides, "train.total_timesteps=512", "run.name=settings"]))
    start, checkpoint = checkpoints(source)[-1]
    run = branch(checkpoint, ["train.total_timesteps=768", "ppo.n_epochs=1", "ppo.clip_range=0.1", "ppo.gamma=0.9",
                              "train.seed=7"])
    model = PPO.load(run.model)  # SB3's load alone would have kept the source's 2 epochs, 0.2 and 0.99
    assert (model.n_epochs, model.clip_range(1.0), model.gamma) == (1, pytest.approx(0.1), pytest.approx(0.9))
    assert model.seed == seed_from(load(run.config), start) != seed_from(load(run.config), 0) == 7
    assert model._n_updates == PPO.load(checkpoint)._n_updates + 1  # one update since, of one epoch
    with pytest.raises(ConfigError, match="ppo.policy_kwargs.net_arch.pi: a branch keeps the checkpoint's policy network"):
        branch(checkpoint, ["train.total_timesteps=768", "ppo.policy_kwargs.net_arch.pi=[8,8]", "run.name=wider"])
    assert not (source.root.parent / "wider").exists()


def test_a_branch_that_sets_a_span_begun_before_it_says_how_far_along_it_starts(capsys):
    from gaitlab.resume import _note_spans_begun
    trained = compose(["robot=booster_t1"])
    ramped = compose(["robot=booster_t1", "robot.foot_height_ramp=[0,1000000]"])
    _note_spans_begun(trained, ramped, 250000)
    assert capsys.readouterr().err == ("gaitlab: note: robot.foot_height_ramp=[0, 1000000] counts samples from the "
                                       "source run's start: the branch starts at 250000, 25% of the way along it\n")
    _note_spans_begun(ramped, ramped, 250000)  # the source's own ramp (and curriculum): nothing new
    _note_spans_begun(trained, compose(["robot=booster_t1", "robot.foot_height_ramp=[500000,1000000]"]), 250000)
    assert capsys.readouterr().err == ""  # a ramp still ahead of the branch


def test_a_branch_needs_a_checkpoint_file(trained_run):
    from gaitlab.errors import RunFolderError
    from gaitlab.resume import branch

    with pytest.raises(RunFolderError, match="not a checkpoint"):
        branch(trained_run / "model.zip")


def test_a_learning_rate_half_life_halves_the_rate_every_that_many_samples(tiny_overrides):
    from gaitlab.errors import ConfigError
    from gaitlab.schedules import learning_rate

    rate = learning_rate(compose(["ppo.learning_rate_half_life=1000", "train.total_timesteps=4000"]))
    assert [rate(1 - samples / 4000) for samples in (0, 1000, 3000)] == pytest.approx([3e-4, 1.5e-4, 3.75e-5])
    with pytest.raises(ConfigError, match="both set the learning rate; set one of them to null"):
        compose(["ppo.learning_rate_half_life=1000", "ppo.desired_kl=0.01"])
    run = train(compose([*tiny_overrides, "train.total_timesteps=1024", "ppo.learning_rate_half_life=512",
                         "run.name=half"]))
    logged = runs.read_csv(run.progress).dropna(subset=["train/learning_rate"])
    for samples, logged_rate in zip(logged["time/total_timesteps"], logged["train/learning_rate"]):
        # SB3 logs each update's rate with the next rollout: the rate of the update before these samples
        assert logged_rate == pytest.approx(3e-4 * 0.5 ** ((samples - 256) / 512), rel=1e-6)


def test_the_action_std_stays_under_its_halving_ceiling_and_above_its_floor(tiny_overrides):
    from stable_baselines3 import PPO

    run = train(compose([*tiny_overrides, "train.total_timesteps=2048", "ppo.std_half_life=512",
                         "ppo.std_floor=0.3", "run.name=std"]))
    logged = runs.read_csv(run.progress).dropna(subset=["train/std"])
    # each logged std is that of the update before the logged samples, bounded at its rollout's start
    for samples, std in zip(logged["time/total_timesteps"], logged["train/std"]):
        assert std <= max(0.3, 0.5 ** ((samples - 512) / 512)) * 1.01
    assert logged["train/std"].iloc[-1] == pytest.approx(0.3, abs=0.01)
    assert PPO.load(run.model).policy.log_std.exp().min().item() >= 0.3 - 1e-6


def test_rotation_keeps_a_checkpoint_that_an_evaluation_names(tiny_overrides, tmp_path):
    from gaitlab.evaluate import evaluate

    run = train(compose([*tiny_overrides, "train.total_timesteps=1024", "train.checkpoint_every=256", "run.name=kept"]))
    oldest = checkpoints(run)[0]
    evaluate(run.root, episodes=1, checkpoint=oldest[1])
    resume(run.root, ["train.total_timesteps=2048"])
    kept = [timesteps for timesteps, _ in checkpoints(run)]
    assert kept == [oldest[0], 1536, 1792, 2048]


def test_tensorboard_logs_beside_the_csv_logs_with_the_evaluations(tiny_overrides):
    run = train(compose([*tiny_overrides, "train.total_timesteps=512", "train.tensorboard=true", "train.eval_every=256",
                         "train.eval_episodes_during=1", "run.name=tb"]))
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    [events] = (run.root / "tensorboard").rglob("events.out.tfevents.*")
    tags = EventAccumulator(str(events)).Reload().Tags()["scalars"]
    assert {"eval/survival_steps", "eval/in_style", "train/approx_kl", "time/fps"} <= set(tags)
    assert runs.read_csv(run.progress)["time/total_timesteps"].tolist() == [256, 512]  # the CSV logs as before


@pytest.mark.parametrize("checkpoint, schedule", [
    ("assets/recipe/default-seed1/checkpoints/step_000004980752.zip", "HalvingRate"),  # pickled as gaitlab.train.*
    ("assets/finetune/paper-forward-fast-kl0.01-from-4.5M/checkpoints/step_000009772832.zip", "KLAdaptiveRate"),
])
def test_committed_checkpoints_that_pickled_the_old_module_paths_still_load(checkpoint, schedule):
    from stable_baselines3 import PPO

    from gaitlab import schedules

    model = PPO.load(Path(__file__).resolve().parents[1] / checkpoint)
    assert type(model.learning_rate) is getattr(schedules, schedule)


def test_a_branch_from_a_checkpoint_at_its_budget_is_refused_before_anything_is_made(tiny_overrides):
    from gaitlab.resume import branch

    run = train(compose([*tiny_overrides, "train.total_timesteps=256", "run.name=short"]))
    [(_, checkpoint)] = checkpoints(run)[-1:]
    with pytest.raises(Exception, match="already has 256 of train.total_timesteps=256; give the branch a larger"):
        branch(checkpoint, ["style=clearance_0.20", "run.name=br"])
    assert not (run.root.parent / "br").exists()


def test_tensorboard_without_its_package_is_refused_before_a_run_folder_is_made(tiny_overrides, monkeypatch):
    import importlib.util

    from gaitlab.errors import ConfigError

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "tensorboard" else real(name, *a))
    with pytest.raises(ConfigError, match="^train.tensorboard=true needs the tensorboard package"):
        train(compose([*tiny_overrides, "train.tensorboard=true", "run.name=tb"]))
    assert not (Path(tiny_overrides[-1].split("=", 1)[1]) / "tb").exists()


def test_cli_train_says_where_whole_rollouts_stop_and_ends_with_the_final_evaluations_metrics(tmp_path):
    from typer.testing import CliRunner

    from gaitlab.cli import app
    from tests.helpers import TINY

    result = CliRunner().invoke(app, ["train", *TINY, "train.eval_episodes=1", "task.episode_steps=20",
                                      "train.total_timesteps=600", f"run.root={tmp_path}", "run.name=r"])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip().splitlines()[-1] == str(tmp_path / "r")
    assert "at 0 of 600 samples (PPO learns in rollouts of 256 samples: it stops at most at 768)" in result.stderr
    assert runs.read_status(runs.RunPaths(tmp_path / "r"))["timesteps"] == 768
    assert "final policy, 1 deterministic episode on dynamics=nominal (" in result.stderr and "(reference 0.12)" in result.stderr


def test_training_on_cuda_without_a_cuda_device_is_refused_in_one_line(monkeypatch):
    import torch

    from gaitlab.errors import ConfigError
    from gaitlab.train import check_can_train

    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    with pytest.raises(ConfigError, match=r"^train.device=cuda: this torch \(.*\) sees no CUDA device; use train.device=cpu"):
        check_can_train(compose(["train.device=cuda"]))
    with pytest.raises(ConfigError, match=r"^train.device=tpu: not a device this torch can use \(.*tpu"):
        check_can_train(compose(["train.device=tpu"]))
    check_can_train(compose([]))


def test_cli_train_dry_run_prints_the_config_and_creates_nothing(tmp_path):
    from typer.testing import CliRunner

    from gaitlab.cli import app

    result = CliRunner().invoke(app, ["train", "style=clearance_0.20", f"run.root={tmp_path / 'runs'}", "--dry-run"])
    assert result.exit_code == 0, result.output
    (tmp_path / "config.yaml").write_text(result.stdout)
    assert load(tmp_path / "config.yaml") == compose(["style=clearance_0.20", f"run.root={tmp_path / 'runs'}"])
    assert result.stdout.splitlines()[-1].startswith(f"# the run's folder: {tmp_path / 'runs'}/clearance_0.20-forward-none-seed0-")
    assert not (tmp_path / "runs").exists()


def test_cli_train_dry_run_of_a_resume_names_the_folder_it_would_write(tiny_overrides, tmp_path):
    import shutil

    from typer.testing import CliRunner

    from gaitlab.cli import app

    run = train(compose([*tiny_overrides, "train.total_timesteps=512", "run.name=moved"]))
    moved = tmp_path / "elsewhere"  # a copy: its config still names the run's first folder
    shutil.copytree(run.root, moved)
    result = CliRunner().invoke(app, ["train", f"resume={moved}", "train.total_timesteps=1024", "--dry-run"])
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[-1] == f"# the run's folder: {moved}"


def test_a_run_goes_on_only_on_the_robot_it_was_trained_on(tiny_overrides):
    from gaitlab.resume import branch

    run = train(compose([*tiny_overrides, "train.total_timesteps=512", "train.checkpoint_every=256", "run.name=cassie"]))
    before = sorted(run.root.parent.iterdir())
    for attempt in (lambda: resume(run.root, ["robot=unitree_h1", "train.total_timesteps=1024"]),
                    lambda: branch(checkpoints(run)[0][1], ["robot=unitree_h1", "train.total_timesteps=1024"])):
        with pytest.raises(ConfigError, match="^robot=unitree_h1: this run's policy was trained on robot=cassie, .*"
                                              "train robot=unitree_h1 from scratch: gaitlab train robot=unitree_h1$"):
            attempt()
    assert sorted(run.root.parent.iterdir()) == before


def test_a_best_set_aside_twice_from_the_same_samples_keeps_both(tmp_path):
    from gaitlab.resume import _discard_later_best

    run = runs.RunPaths(tmp_path)
    for _ in range(2):  # resumed twice from a checkpoint before the same best/
        run.best.mkdir()
        (run.best / runs.BEST_EVALUATION).write_text(json.dumps({"evaluation": {"timesteps": 4096}}))
        _discard_later_best(run, 2048)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["best.from-4096.set-aside", "best.from-4096.set-aside-2"]
