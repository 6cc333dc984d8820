"""`gaitlab eval` on a tiny trained run: the steps log, metrics.json, overrides and model fallback."""

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from gaitlab import metrics, policies, reference, rollout_config
from gaitlab.cli import app
from gaitlab.config import compose, load
from gaitlab.errors import RunFolderError
from gaitlab.evaluate import STEP_COLUMNS, episode_records, evaluate
from gaitlab.runs import RunPaths
from gaitlab.runs import checkpoints
from gaitlab.train import train
from tests.helpers import TINY

SHIPPED = Path(__file__).resolve().parents[1] / "assets" / "policies" / "paper-forward"


def test_evaluation_writes_one_row_per_step_and_the_metrics(tiny_run):
    result = evaluate(tiny_run, episodes=2, overrides=["task.episode_steps=15"])
    folder = RunPaths(tiny_run).eval / "task.episode_steps=15"  # an evaluation with overrides has its own
    steps = pd.read_parquet(folder / "steps.parquet")
    assert tuple(steps.columns) == STEP_COLUMNS
    episode_lengths = steps.groupby("episode").size()
    assert list(episode_lengths.index) == [0, 1]
    assert [e["survival_steps"] for e in result["episodes"]] == list(episode_lengths)
    first = steps[steps.episode == 0]
    np.testing.assert_allclose(first.t, 0.03 * first.step)
    assert first.step.tolist() == list(range(1, len(first) + 1))
    style = load(RunPaths(tiny_run).config).style
    expected = reference.foot_height_targets(steps.phase.to_numpy(), style)
    np.testing.assert_allclose(metrics.feet(steps, "h_ref"), expected)
    assert steps.contact_left.dtype == bool and (steps[["command_vx", "command_vy"]] == [0.6, 0.0]).all().all()
    assert steps.pelvis_z.between(0.6, 1.2).all()
    written = json.loads((folder / "metrics.json").read_text())
    assert list(written) == ["episodes", "mean", "verdict", "model", "overrides", "dynamics", "gaitlab"]
    assert written["verdict"] == ("does not walk: 2 of 2 episodes lasted all 15 steps, velocity error unmeasured "
                                  "(no episode ran past the first 2 s) (walking: all of them, and at most 0.1 m/s)")
    assert list(written["mean"]) == list(metrics.METRIC_KEYS) == list(written["episodes"][0])[:-1]
    assert written["episodes"][1]["asked"] == {"style_clearance": 0.12, "style_double_support_ratio": 0.2,
                                               "style_period": 0.84, "command_vx": 0.6, "command_vy": 0.0}
    # 15 steps (0.45 s) end before the 2 s warm-up: no velocity error, written as null.
    assert written["mean"]["velocity_error"] is None and written["mean"]["clearance_target"] == 0.12
    assert load(folder / "eval_config.yaml").task.episode_steps == 15


def test_overrides_change_what_is_evaluated_and_out_moves_the_files(tiny_run, tmp_path):
    out = tmp_path / "lateral"
    result = evaluate(tiny_run, episodes=1, overrides=["command=lateral", "style=clearance_0.20",
                                                       "task.episode_steps=5"], out=out)
    steps = pd.read_parquet(out / "steps.parquet")
    assert (steps[["command_vx", "command_vy"]] == [0.0, 0.3]).all().all()
    assert result["mean"]["clearance_target"] == 0.20
    assert not RunPaths(tiny_run).eval.exists()


def test_without_model_zip_the_newest_readable_checkpoint_is_used(tiny_run, capsys):
    run = RunPaths(tiny_run)
    policy, origin = policies.load(run.model)
    policies.save_policy(policy, run.best / "model.zip", origin.timesteps)
    run.model.unlink()
    (run.checkpoints / "step_999999999999.zip").write_bytes(b"torn")
    evaluate(tiny_run, episodes=1, overrides=["task.episode_steps=3"])
    assert "not a readable policy" in capsys.readouterr().err
    assert (run.eval / "task.episode_steps=3" / "metrics.json").is_file()
    for _, path in checkpoints(run):
        path.unlink()
    # a finished run as the repository keeps it: best/ alone, evaluated beside (not over) the final policy's
    final = (run.eval / "task.episode_steps=3" / "metrics.json").read_bytes()
    evaluate(tiny_run, episodes=1, overrides=["task.episode_steps=3"])
    assert "using its best/ policy" in capsys.readouterr().err
    provenance = json.loads((run.eval / "best" / "task.episode_steps=3" / "metrics.json").read_text())
    assert Path(provenance["model"]["path"]) == run.best / "model.zip"
    assert (run.eval / "task.episode_steps=3" / "metrics.json").read_bytes() == final
    shutil.rmtree(run.best)
    with pytest.raises(RunFolderError, match="no model.zip, readable checkpoint or best/ policy"):
        evaluate(tiny_run, episodes=1)


def test_checkpoint_evaluates_another_model_with_the_runs_config_and_says_so(tiny_run, tmp_path, capsys):
    walker = Path(__file__).resolve().parents[1] / "assets" / "policies" / "paper-forward" / "model.zip"
    own = evaluate(tiny_run, episodes=1, overrides=["task.episode_steps=60"], out=tmp_path / "own",
                   checkpoint=checkpoints(RunPaths(tiny_run))[-1][1])
    assert "was trained by" not in capsys.readouterr().err
    other = evaluate(tiny_run, episodes=1, overrides=["task.episode_steps=60"], out=tmp_path / "other",
                     checkpoint=walker)
    assert own["mean"]["survival_steps"] < 60 == other["mean"]["survival_steps"]  # the tiny policy falls
    warning = capsys.readouterr().err.splitlines()[0]
    assert warning.startswith(f"gaitlab: warning: {walker} was trained by {walker.parent}, whose config differs in ")
    assert "ppo.n_steps" in warning and warning.endswith(f"it is evaluated with {tiny_run}'s")
    (tmp_path / "torn.zip").write_bytes(b"torn")
    with pytest.raises(RunFolderError, match="not a readable policy"):
        evaluate(tiny_run, episodes=1, checkpoint=tmp_path / "torn.zip")
    with pytest.raises(RunFolderError, match="nowhere.zip: no such run folder or model file"):
        evaluate(tiny_run, episodes=1, checkpoint=tmp_path / "nowhere.zip")


def test_training_evaluates_at_its_end(tmp_path):
    cfg = compose([*TINY, "train.eval_episodes=2", "task.episode_steps=10", "train.total_timesteps=256",
                   f"run.root={tmp_path}"])
    run = train(cfg)
    written = json.loads((run.eval / "metrics.json").read_text())
    assert len(written["episodes"]) == 2


def test_cli_eval_prints_the_means_and_the_folder(tiny_run):
    result = CliRunner().invoke(app, ["eval", str(tiny_run), "--episodes", "1", "task.episode_steps=4"])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip().splitlines()[-1] == str(RunPaths(tiny_run).eval / "task.episode_steps=4")
    assert "clearance" in result.stderr and "(reference 0.12)" in result.stderr
    assert f"evaluated {tiny_run / 'model.zip'} (2048 samples, sha256 " in result.stderr
    assert "in 1 episode on dynamics=nominal, with task.episode_steps=4" in result.stderr and "replacing" not in result.stderr
    again = CliRunner().invoke(app, ["eval", str(tiny_run), "--episodes", "1", "task.episode_steps=4"])
    assert f"replacing the evaluation in {RunPaths(tiny_run).eval / 'task.episode_steps=4'}" in again.stderr


@pytest.mark.parametrize("args, message", [
    (["eval", "runs/nowhere"], "runs/nowhere: no such run folder"),
    (["eval", "{run}", "style=fancy"], "style=fancy: unknown option"),
    (["eval", "{run}", "task.nope=1"], "task.nope=1: unknown key"),
    (["eval", "{run}", "ppo=paper"], "ppo=paper: a training setting, which a trained policy's rollouts do not use"),
    (["eval", "{run}", "train.total_timesteps=5"], "train.total_timesteps=5: a training setting"),
    (["eval", "{run}", "robot.foot_height_ramp=[0,5]"], "robot.foot_height_ramp=[0,5]: a training setting"),
    (["eval", "{run}", "dynamics.ramp=[0,5]"], "dynamics.ramp=[0,5]: a training setting"),
])
def test_cli_eval_errors_are_one_line_with_exit_code_2(tiny_run, args, message):
    result = CliRunner().invoke(app, [arg.format(run=tiny_run) for arg in args])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and message in result.stderr and "Traceback" not in result.stderr


def test_an_episode_runs_the_policy_on_one_torch_thread_and_gives_the_threads_back(tiny_run, env):
    import torch

    from gaitlab import policies

    policy, _ = policies.load(RunPaths(tiny_run).model)
    threads = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        records = episode_records(env, policy, seed=0)
        next(records)
        assert torch.get_num_threads() == 1  # two evaluations side by side would fight over the cores
        for _ in records:
            pass
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(threads)


def test_an_evaluation_beyond_the_training_warns_and_leaves_the_runs_own_evaluation_alone(tiny_run, capsys):
    own = evaluate(tiny_run, episodes=1, overrides=[], out=None)
    before = (RunPaths(tiny_run).eval / "metrics.json").read_text()
    evaluate(tiny_run, episodes=1, overrides=["style.clearance=0.3", "task.episode_steps=5"])
    assert capsys.readouterr().err.count("gaitlab: warning: style.clearance=0.3: the policy trained at 0.12 only\n") == 1
    assert (RunPaths(tiny_run).eval / "metrics.json").read_text() == before and own["overrides"] == []
    assert (RunPaths(tiny_run).eval / "style.clearance=0.3_task.episode_steps=5" / "metrics.json").is_file()


def test_keys_left_to_be_drawn_are_named():
    trained = compose(["style=range", "command=range"])
    evaluated = compose(["style=range", "command=range", "style.clearance=0.15"])
    from gaitlab.evaluate import untrained_values

    [line] = untrained_values(trained, evaluated)
    assert line.startswith("style.double_support_ratio, style.period, command.vx, command.vy: drawn per episode")
    assert untrained_values(compose([]), compose([])) == []
    # a range asked of a policy that trained at one value: no trained range to draw from
    assert untrained_values(compose([]), compose(["style.clearance=[0.1,0.2]"])) == [
        "style.clearance=[0.1, 0.2]: drawn per episode from this range; the policy trained at 0.12 only"]


def test_an_evaluation_runs_on_the_nominal_model_unless_it_asks_for_other_dynamics(tmp_path):
    from gaitlab import config

    run = tmp_path / "randomized-run"  # the shipped policy, as if trained with dynamics=randomized
    run.mkdir()
    (run / "model.zip").write_bytes((SHIPPED / "model.zip").read_bytes())
    config.save(config.load(SHIPPED / "config.yaml", ["dynamics=randomized"], allow_groups=True),
                run / "config.yaml")
    short = ["task.episode_steps=20"]
    assert evaluate(run, 1, short, out=tmp_path / "a")["dynamics"] == "nominal"
    assert evaluate(run, 1, [*short, "dynamics=randomized"], out=tmp_path / "b")["dynamics"] == "randomized"
    assert rollout_config.as_deployed(["dynamics.friction=[0.3,0.3]"]) == ["dynamics=nominal", "robot.foot_height_ramp=null",
                                                                     "dynamics.friction=[0.3,0.3]"]
