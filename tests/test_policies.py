"""Policy files: what a path means, policy-only files, and unreadable ones."""

import json
import shutil
import zipfile

import numpy as np
import pytest

import gaitlab
from gaitlab import config, policies, runs
from gaitlab.errors import ConfigError, RunFolderError


def _actions(policy, seed=0):
    obs = np.random.default_rng(seed).normal(size=(8, 43)).astype(np.float32)
    return policy.predict(obs, deterministic=True)[0]


def test_a_policy_only_file_acts_like_the_checkpoint_it_came_from_without_optimizer_state(trained_run, tmp_path):
    policy, source = policies.load(trained_run / "model.zip")
    assert source.timesteps == runs.read_status(runs.RunPaths(trained_run))["timesteps"]
    policies.save_policy(policy, tmp_path / "model.zip", source.timesteps)
    again, copied = policies.load(tmp_path)
    np.testing.assert_array_equal(_actions(again), _actions(policy))
    assert copied.timesteps == source.timesteps and copied.sha256 != source.sha256
    with zipfile.ZipFile(trained_run / "model.zip") as archive:
        assert "policy.optimizer.pth" in archive.namelist()
    assert (tmp_path / "model.zip").stat().st_size < 0.7 * (trained_run / "model.zip").stat().st_size


def test_the_library_loader_takes_a_run_folder(trained_run):
    np.testing.assert_array_equal(_actions(gaitlab.load_policy(trained_run)),
                                  _actions(policies.load(trained_run / "model.zip")[0]))


def test_a_run_without_model_zip_uses_its_newest_readable_checkpoint_and_says_so(tiny_run, capsys):
    (tiny_run / "model.zip").unlink()
    found = runs.checkpoints(runs.RunPaths(tiny_run))
    _, source = policies.load(tiny_run)
    assert source.path == found[-1][1]
    assert f"using its newest checkpoint {found[-1][1].name}" in capsys.readouterr().err


def test_a_torn_file_is_one_clear_error(tmp_path, trained_run):
    torn = tmp_path / "model.zip"
    torn.write_bytes((trained_run / "model.zip").read_bytes()[:5000])
    with pytest.raises(RunFolderError, match="not a readable policy"):
        policies.load(torn)
    with pytest.raises(RunFolderError, match="no such run folder or model file"):
        policies.load(tmp_path / "missing")
    empty = tmp_path / "empty"
    shutil.copytree(trained_run, empty, ignore=shutil.ignore_patterns("model.zip", "checkpoints", "best"))
    with pytest.raises(RunFolderError, match="no model.zip, readable checkpoint or best/ policy"):
        policies.load(empty)


def test_ship_copies_the_best_policy_and_the_logs_up_to_it_and_refuses_to_overwrite(tiny_run, tmp_path):
    run = runs.RunPaths(tiny_run)
    policy, _ = policies.load(run.model)
    best = runs.RunPaths(run.best)
    best.root.mkdir(exist_ok=True)
    policies.save_policy(policy, best.model, 1024)
    shutil.copy(run.config, best.config)
    run.eval_csv.write_text("timesteps,walks\n1024,0\n2048,0\n")
    with pytest.raises(RunFolderError, match="best/'s evaluation did not walk; .* or ship it anyway with --force"):
        policies.ship(tiny_run, tmp_path / "policies" / "tiny")
    (best.root / runs.BEST_EVALUATION).write_text(json.dumps({"evaluation": {"timesteps": 1024, "walks": True}}))
    shipped = policies.ship(tiny_run, tmp_path / "policies" / "tiny")
    assert (shipped.root / runs.HISTORY_FILE).read_text() == (run.root / runs.HISTORY_FILE).read_text()
    np.testing.assert_array_equal(_actions(gaitlab.load_policy(shipped.root)), _actions(policy))
    assert policies.load(shipped.root)[1].timesteps == 1024
    assert runs.read_csv(shipped.eval_csv).timesteps.tolist() == [1024]
    assert runs.read_csv(shipped.episodes).timesteps.max() <= 1024 < runs.read_csv(run.episodes).timesteps.max()
    assert shipped.config.read_text() == run.config.read_text()
    with pytest.raises(RunFolderError, match="exists already"):
        policies.ship(tiny_run, shipped.root)
    shutil.rmtree(best.root)
    with pytest.raises(RunFolderError, match="no best/ policy yet"):
        policies.ship(tiny_run, tmp_path / "policies" / "other")


def test_ship_another_model_file_of_the_run_as_the_policy_alone(tiny_run, tmp_path):
    run = runs.RunPaths(tiny_run)
    policy, source = policies.load(run.model)  # the final model: a full PPO archive
    with pytest.raises(RunFolderError, match="no evaluation during training walked"):
        policies.ship(tiny_run, tmp_path / "final", model=run.model)
    shipped = policies.ship(tiny_run, tmp_path / "final", model=run.model, force=True)
    np.testing.assert_array_equal(_actions(gaitlab.load_policy(shipped.root)), _actions(policy))
    assert not policies._is_algorithm_archive(shipped.model.read_bytes())  # no optimizer state
    assert json.loads((shipped.root / policies.SHIPPED_FROM).read_text())["sha256"] == source.sha256
    assert runs.read_csv(shipped.episodes).timesteps.max() <= source.timesteps
    with pytest.raises(RunFolderError, match="no such model file"):
        policies.ship(tiny_run, tmp_path / "missing", model=tmp_path / "nothing.zip", force=True)
    assert not (tmp_path / "missing").exists()
    foreign = shutil.copy(run.model, tmp_path / "foreign.zip")  # another run's file would get this run's config
    with pytest.raises(RunFolderError, match="not a model file of"):
        policies.ship(tiny_run, tmp_path / "foreign", model=foreign, force=True)
    config.save(config.load(run.config, ["style=range"], allow_groups=True), run.config)
    with pytest.raises(ConfigError, match="the policy observes 43 values, the env of this config gives 46"):
        policies.ship(tiny_run, tmp_path / "unfit", model=run.model, force=True)
    assert not (tmp_path / "foreign").exists() and not (tmp_path / "unfit").exists()


def test_a_policy_on_another_robot_or_observation_is_one_line_naming_the_parts(trained_run):
    policy, _ = policies.load(trained_run / "model.zip")  # Cassie's 43 observations
    with pytest.raises(ConfigError, match=r"observes 43 values, the env of this config gives 39 \(39 of "
                                          r"robot=berkeley_humanoid\): a policy runs only on the robot"):
        policies.check_fits(policy, config.compose(["robot=berkeley_humanoid"]))
    with pytest.raises(ConfigError, match=r"gives 48 \(43 of robot=cassie, 3 of the style \(style.observed=true\), "
                                          r"2 of the path offset"):
        policies.check_fits(policy, config.compose(["style=range", "task.observe_path_offset=true"]))
    with pytest.raises(ConfigError, match=r"gives 53 \(43 of robot=cassie, 10 of the last action"):
        policies.check_fits(policy, config.compose(["task.observe_last_action=true"]))
    with pytest.raises(ConfigError, match=r"gives 41 \(41 of robot=cassie; the policy's 2 more may be "
                                          r"task.observe_path_offset=true\): a policy"):  # one joint fewer observed
        policies.check_fits(policy, config.compose(["robot.observed_joints=" + "[" + ",".join(
            config.compose([]).robot.observed_joints[:-1]) + "]"]))
    policies.check_fits(policy, config.compose([]))
