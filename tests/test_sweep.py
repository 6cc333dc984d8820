"""`gaitlab sweep`: study files, expansion, validation, resumption, the summary, and tiny real studies
through the local, parallel and submitit-local launchers."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

import gaitlab.resume
import gaitlab.train
from gaitlab import config as config_module
from gaitlab import launchers, policies, runs, studies, sweep
from gaitlab.cli import app
from gaitlab.errors import ConfigError, Interrupted, RunFailed, RunFolderError
from gaitlab.launchers import LaunchOptions
from gaitlab.train import EPISODE_COLUMNS

LOCAL = LaunchOptions("local")  # in this process, where the fakes below stand in for training

# The tiny study: two variants x two seeds of a few thousand samples (sim=fast: 4x fewer
# physics steps, to keep this file quick on two busy cores).
TINY_STUDY = ["ablation=normalization", "ppo=tiny", "sim=fast", "train.n_envs=4", "train.eval_episodes=0",
              "train.total_timesteps=2048", "seeds=2"]
RUN_NAMES = ["none-seed0", "unnormalized-seed0", "none-seed1", "unnormalized-seed1"]


# --- study files and expansion --------------------------------------------------------------------


def test_expansion_is_seeds_times_variants_with_the_overrides_of_every_run():
    study = studies.load_study("ablation=normalization")
    jobs = studies.expand(study, ("train.total_timesteps=4096",), seeds=2)
    assert [job.name for job in jobs] == RUN_NAMES
    assert [(job.variant, job.seed) for job in jobs] == [("none", 0), ("unnormalized", 0), ("none", 1),
                                                         ("unnormalized", 1)]
    assert jobs[1].overrides == ("ablation=unnormalized", "train.total_timesteps=4096", "train.seed=0")
    configs = studies.compose_jobs(jobs)
    assert configs["unnormalized-seed1"].ablation.name == "unnormalized"
    assert configs["unnormalized-seed1"].train.seed == 1
    assert {cfg.train.total_timesteps for cfg in configs.values()} == {4096}
    assert configs["none-seed0"].ppo is not configs["none-seed1"].ppo  # each job's config its own
    bad_seed = dataclasses.replace(study, seeds=(0, -1))  # a study file's seed list; each seed is checked
    with pytest.raises(ConfigError, match="train.seed=-1"):
        studies.compose_jobs(studies.expand(bad_seed))


def test_study_overrides_come_first_and_seeds_default_to_the_studys():
    jobs = studies.expand(studies.load_study("style=clearance"))
    assert [job.name for job in jobs] == ["clearance_0.12-seed0", "clearance_0.20-seed0"]
    assert jobs[1].overrides == ("command=forward", "style=clearance_0.20", "train.seed=0")


def test_every_shipped_study_composes():
    assert studies.available_studies() == ["ablation=imitation", "ablation=normalization", "ablation=stepping_pose",
                                           "command=paper", "dynamics=randomization", "recipe=robust", "recipe=robust_parts", "recipe=schedule",
                                           "recipe=screen", "recipe=style",
                                           "style=clearance", "style=double_support",
                                           "style=period"]
    for spec in studies.available_studies():
        study = studies.load_study(spec)
        assert study.description
        configs = studies.compose_jobs(studies.expand(study))
        distinct = {tuple((key, value) for key, value in config_module.flatten(cfg).items()
                          if key != "train.seed" and not key.startswith("run.")) for cfg in configs.values()}
        assert len(distinct) == len(study.variants), spec


def test_an_override_that_makes_two_variants_one_experiment_is_refused():
    jobs = studies.expand(studies.load_study("style=clearance"), ("style.clearance=0.1",))
    with pytest.raises(ConfigError, match="^variants clearance_0.12 and clearance_0.20 would be the same experiment"):
        studies.compose_jobs(jobs)
    studies.compose_jobs(studies.expand(studies.load_study("style=clearance"), ("style.period=0.72",)))  # still two
    with pytest.raises(ConfigError, match="'seeds' must be a positive count or a list of distinct integers"):
        studies._study_from_data("style", "x", {"variants": {"a": ["ablation=none"]}, "seeds": [0, 0]}, "x.yaml")


def test_request_splits_study_overrides_seeds_and_resume():
    request = studies.parse_request(["style=period", "sim=fast", "seeds=3", "resume=runs/x", "run.root=/r"])
    assert request == studies.Request("style=period", ("sim=fast",), 3, Path("runs/x"), Path("/r"))


@pytest.mark.parametrize("args, fragment", [
    (["ablation=nope"], "unknown study; available: ablation=imitation, ablation=normalization"),
    (["normalization"], "unknown study"),
    ([], "name a study as KIND=NAME"),
    (["ablation=normalization", "seeds=0"], "seeds=0: must be a positive integer"),
    (["ablation=normalization", "seeds=1", "seeds=2"], "seeds= given more than once"),
    (["ablation=normalization", "ablation=none"], "varies ablation itself"),
    (["ablation=normalization", "train.seed=3"], "seeds=N"),
    (["ablation=normalization", "run.name=x"], "runs are named"),
    (["ablation=normalization", "style.clearanc=0.2"], "style.clearanc=0.2: unknown key"),
    (["ablation=normalization", "style=high"], "style=high: unknown option"),
])
def test_bad_input_is_one_line(args, fragment):
    with pytest.raises(ConfigError, match=fragment) as error:
        sweep.plan(args)
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("content, fragment", [
    ("variants: {a: [ablation=none]}\nseed: 2\n", "unknown key 'seed'"),
    ("variants: {}\n", "'variants' must map"),
    ("variants: {a: ablation=none}\n", "must be a list of key=value"),
    ("variants: {'a b': [ablation=none]}\n", "may hold only"),
    ("variants: {a: [ablation=none]}\nseeds: -1\n", "'seeds' must be"),
])
def test_malformed_study_files_are_one_line(tmp_path, monkeypatch, content, fragment):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "study.yaml").write_text(content)
    monkeypatch.setattr(studies, "studies_dir", lambda: tmp_path)
    with pytest.raises(ConfigError, match=fragment):
        studies.load_study("mine=study")


def test_a_bad_override_leaves_nothing_behind(tmp_path):
    with pytest.raises(ConfigError):
        sweep.run_study(["ablation=normalization", "command.vx=fast", f"run.root={tmp_path}"], LOCAL)
    assert list(tmp_path.iterdir()) == []


def test_threads_are_set_by_the_launcher_within_the_cores(monkeypatch):
    monkeypatch.setattr(launchers, "default_threads", lambda: 8)
    parallel = LaunchOptions("parallel", threads_per_job=3)
    assert parallel.jobs_at_once(10) == 2 and parallel.jobs_at_once(1) == 1
    assert parallel.thread_overrides() == ("train.threads=3", "train.torch_threads=3")
    assert LaunchOptions("local").thread_overrides() == ()
    with pytest.raises(ConfigError, match="--threads-per-job"):
        sweep.plan(["ablation=normalization", "train.threads=2"], LaunchOptions("parallel"))


def test_slurm_options_become_submitit_parameters():
    options = LaunchOptions("slurm", threads_per_job=8, partition="cpu", time_min=600,
                            slurm=("account=abc", "array_parallelism=4"))
    assert options.submitit_parameters() == {"name": "gaitlab", "timeout_min": 600, "cpus_per_task": 8,
                                             "slurm_partition": "cpu", "slurm_account": "abc",
                                             "slurm_array_parallelism": 4}
    with pytest.raises(ConfigError, match="--slurm partion=x: expected KEY=VALUE"):
        LaunchOptions("slurm", slurm=("partion=x",)).submitit_parameters()
    assert "a SLURM array of 4 jobs, 8 thread(s) each, 600 min limit, partition cpu" in sweep.dry_run(
        ["ablation=normalization"], options)  # planned anywhere; running needs srun


def test_dry_run_lists_the_jobs_and_the_cost_with_its_rate(tmp_path):
    text = sweep.dry_run(["ablation=normalization", "train.total_timesteps=4096", "seeds=2"])
    assert all(name in text for name in RUN_NAMES)
    assert "ablation=unnormalized train.total_timesteps=4096 train.seed=1" in text
    assert text.endswith("folder: runs/ablation-normalization-<date-time>")
    rate = sweep.MEASURED_SAMPLES_PER_SECOND[("fast", "stable")]  # the defaults
    assert (f"cost: 16,384 samples, under a machine-minute at sim=fast ppo=stable: {rate:g} samples/s, gaitlab "
            "bench's training rate") in text and "ppo=paper" not in text  # the rate its jobs train at, alone
    hours = 5_000_000 * 4 / rate / 3600  # the default train.total_timesteps, 2 variants x the study's 2 seeds
    assert f"about {hours:.1f} machine-hours" in sweep.dry_run(["ablation=normalization"])
    text = sweep.dry_run(["ablation=normalization", "train.total_timesteps=36000", "seeds=1"], samples_per_second=10.0)
    assert "72,000 samples, about 2.0 machine-hours at 10 samples/s (--samples-per-second)" in text
    text = sweep.dry_run(["ablation=normalization", "sim=paper", "train.total_timesteps=4096"])
    assert "at sim=paper ppo=stable (no measurement; counted as sim=paper ppo=paper): 581 samples/s" in text
    assert list(tmp_path.iterdir()) == []


# --- dispatch, summary and resumption with a stand-in for training ---------------------------------


class FakeTraining:
    """Stands in for gaitlab.train's train/resume: writes what a finished run leaves, or fails."""

    def __init__(self, fail: set[str] = frozenset()):
        self.fail, self.trained, self.resumed = set(fail), [], []

    def train(self, cfg):
        self.trained.append(cfg.run.name)
        if cfg.run.name in self.fail:
            raise RuntimeError("simulated crash\nsecond line")
        run = runs.create_run_folder(Path(cfg.run.root), cfg.run.name)
        config_module.save(cfg, run.config)
        self._finish(run, cfg.train.total_timesteps)
        return run

    def resume(self, path, overrides=()):
        self.resumed.append(Path(path).name)
        run = runs.open_run(path)
        self._finish(run, config_module.load(run.config).train.total_timesteps)
        return run

    @staticmethod
    def _finish(run, timesteps):
        log = runs.CsvLog(run.episodes, EPISODE_COLUMNS)
        for i in range(100):  # the summary must average the last 64 only
            late = i >= 100 - sweep.RECENT_EPISODES
            log.append({"timesteps": i, "survival_steps": 50 if late else 10,
                        "imitation_nominal": 0.5 if late else 0.1, "performance": 0.25 if late else 0.0})
        log.close()
        runs.write_status(run, runs.COMPLETED, timesteps=timesteps, wall_s=12.34)


@pytest.fixture
def fake(monkeypatch):
    def install(**kwargs):
        training = FakeTraining(**kwargs)
        # launchers imports these from gaitlab.train and gaitlab.resume when a job runs
        monkeypatch.setattr(gaitlab.train, "train", training.train)
        monkeypatch.setattr(gaitlab.resume, "resume", training.resume)
        return training
    return install


def _study_folder(root: Path) -> Path:
    (folder,) = [path for path in root.iterdir() if path.is_dir()]
    return folder


def test_a_failed_run_is_recorded_and_the_others_run(tmp_path, fake):
    training = fake(fail={"none-seed1"})
    with pytest.raises(RunFailed, match="1 of 4 runs did not complete \\(none-seed1\\).*resume="):
        sweep.run_study([*TINY_STUDY, f"run.root={tmp_path}"], LOCAL)
    assert training.trained == RUN_NAMES
    folder = _study_folder(tmp_path)
    assert folder.name.startswith("ablation-normalization-")
    assert [job.name for job in sweep.read_jobs(folder)] == RUN_NAMES
    summary = pd.read_csv(folder / "jobs.csv").set_index("run")
    assert list(summary.index) == RUN_NAMES
    assert list(summary.columns) == sweep.JOB_COLUMNS[1:]
    done = summary.loc["unnormalized-seed1"]
    assert (done.variant, done.seed, done.state, done.samples) == ("unnormalized", 1, "completed", 2048)
    assert (done.survival_steps, done.imitation_nominal, done.performance, done.wall_s) == (50, 0.5, 0.25, 12.3)
    failed = summary.loc["none-seed1"]
    assert (failed.state, failed.error, failed.samples) == ("failed", "simulated crash", 0)
    assert math.isnan(failed.survival_steps)


def test_resume_skips_completed_runs_and_resumes_the_others(tmp_path, fake):
    fake(fail={"none-seed1"})
    with pytest.raises(RunFailed):
        sweep.run_study([*TINY_STUDY, f"run.root={tmp_path}"], LOCAL)
    folder = _study_folder(tmp_path)
    runs.write_status(runs.RunPaths(folder / "unnormalized-seed0"), runs.INTERRUPTED, timesteps=512)
    (folder / "jobs.csv").rename(folder / "summary.csv")  # a study begun before jobs.csv had its name
    plan = sweep.dry_run([*TINY_STUDY, f"resume={folder}"])
    assert "train.seed=0  [1,536 samples to train]" in plan and "cost: 3,584 samples" in plan
    training = fake()
    assert sweep.run_study([*TINY_STUDY, f"resume={folder}"], LOCAL) == folder
    assert training.trained == ["none-seed1"]  # it failed before making its folder
    assert training.resumed == ["unnormalized-seed0"]
    assert set(pd.read_csv(folder / "jobs.csv").state) == {"completed"}
    assert not (folder / "summary.csv").exists()  # its table moved to jobs.csv, not left as a stale copy


def test_an_interruption_stops_the_study_with_its_jobs_table_and_the_way_to_continue(tmp_path, fake, monkeypatch):
    training = fake()

    def interrupted_second(cfg):
        if cfg.run.name == RUN_NAMES[1]:
            raise Interrupted("interrupted at 0 samples")  # what train() raises on SIGINT
        return FakeTraining.train(training, cfg)

    monkeypatch.setattr(gaitlab.train, "train", interrupted_second)
    with pytest.raises(Interrupted, match="study interrupted; .*continue with: gaitlab sweep .* resume="):
        sweep.run_study([*TINY_STUDY, f"run.root={tmp_path}"], LOCAL)
    assert training.trained == RUN_NAMES[:1]
    summary = pd.read_csv(_study_folder(tmp_path) / "jobs.csv")
    assert list(summary.state) == ["completed", "not started", "not started", "not started"]


def test_resume_of_another_study_or_other_overrides_is_refused(tmp_path, fake):
    fake()
    folder = sweep.run_study([*TINY_STUDY, f"run.root={tmp_path}"], LOCAL)
    with pytest.raises(RunFolderError, match="differ; repeat the command"):
        sweep.run_study([*TINY_STUDY[:-1], "seeds=1", f"resume={folder}"])
    with pytest.raises(RunFolderError, match="has other overrides"):
        sweep.run_study([*TINY_STUDY, "sim=fast", f"resume={folder}"], LOCAL)
    with pytest.raises(RunFolderError, match="not a gaitlab study folder"):
        sweep.run_study([*TINY_STUDY, f"resume={tmp_path}"], LOCAL)
    # --dry-run checks the same before it prices anything
    with pytest.raises(RunFolderError, match="has other overrides"):
        sweep.dry_run([*TINY_STUDY, "sim=fast", f"resume={folder}"], LOCAL)
    with pytest.raises(RunFolderError, match="not a gaitlab study folder"):
        sweep.dry_run([*TINY_STUDY, f"resume={tmp_path / 'nope'}"], LOCAL)


def test_cli_forwards_arguments_and_options_to_one_library_call(monkeypatch, tmp_path):
    received = {}

    def fake_run_study(args, options):
        received.update(args=args, options=options)
        (tmp_path / "jobs.csv").write_text("run,variant,seed,state,samples,survival_steps,imitation_nominal,"
                                           "performance,wall_s,error\nnone-seed0,none,0,completed,4096,22.6,0.3,0.3,4.3,\n")
        return tmp_path

    monkeypatch.setattr(sweep, "run_study", fake_run_study)
    result = CliRunner().invoke(app, ["sweep", "ablation=normalization", "seeds=2", "--launcher", "parallel",
                                      "--threads-per-job", "2"])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == str(tmp_path)
    assert result.stderr.split()[-5:] == ["none-seed0", "completed", "4096", "22.6", "4.3"]  # jobs.csv, then the folder
    assert received == {"args": ["ablation=normalization", "seeds=2"],
                        "options": LaunchOptions("parallel", threads_per_job=2)}


def test_cli_reports_an_unknown_study_in_one_line_and_lists_studies_in_help():
    result = CliRunner().invoke(app, ["sweep", "ablation=nope"])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and "available: ablation=imitation" in result.stderr
    help_text = CliRunner().invoke(app, ["sweep", "--help"]).stdout
    assert all(spec in help_text for spec in studies.available_studies())


# --- tiny real studies -------------------------------------------------------------------------------


def _check_complete_study(folder: Path, names: list[str]) -> None:
    summary = pd.read_csv(folder / "jobs.csv")
    assert list(summary.run) == names
    assert (summary.state == "completed").all() and (summary.samples >= 2048).all()
    assert summary[["survival_steps", "imitation_nominal", "performance", "wall_s"]].notna().all().all()
    for name in names:
        run = runs.open_run(folder / name)
        cfg = config_module.load(run.config)
        assert (cfg.ablation.name, cfg.train.seed) == (name.split("-seed")[0], int(name.split("-seed")[1]))
        assert run.model.is_file() and len(runs.read_csv(run.episodes)) > 0


@pytest.mark.slow
def test_tiny_study_through_the_local_launcher(tmp_path):
    folder = sweep.run_study([*TINY_STUDY, "train.torch_threads=1", f"run.root={tmp_path}"], LOCAL)
    _check_complete_study(folder, RUN_NAMES)


@pytest.mark.slow
def test_tiny_study_through_submitit_local(tmp_path):
    # One seed: the jobs' order and seeds are the launcher-independent plan's, checked through the local launcher.
    folder = sweep.run_study([*TINY_STUDY[:-1], "seeds=1", f"run.root={tmp_path}"],
                             LaunchOptions("submitit-local", time_min=10))
    _check_complete_study(folder, RUN_NAMES[:2])
    assert (folder / "submitit" / "jobs.json").is_file()
    assert config_module.load(folder / "none-seed0" / "config.yaml").train.threads == 1


@pytest.mark.slow
def test_tiny_study_through_parallel_processes(tmp_path):
    folder = sweep.run_study([*TINY_STUDY[:-1], "seeds=1", f"run.root={tmp_path}"], LaunchOptions("parallel"))
    _check_complete_study(folder, RUN_NAMES[:2])
    assert (folder / "none-seed0" / "command.txt").read_text().startswith("gaitlab train ablation=none")
    assert (folder / "logs" / "none-seed0.log").is_file()


def test_a_finished_run_with_a_jobs_config_is_reused_instead_of_trained(tmp_path, fake, trained_run):
    import shutil

    source = tmp_path / "elsewhere" / "done"
    shutil.copytree(trained_run, source)
    from tests.helpers import TINY

    # the tiny run (2048 samples) is this study's job none-seed0
    study = ["ablation=normalization", *TINY, "seeds=1", "train.total_timesteps=2048"]
    assert f"[reused from {source}]" in sweep.dry_run([*study, f"reuse={source}"], LOCAL)
    training = fake()
    folder = sweep.run_study([*study, f"reuse={source}", f"run.root={tmp_path / 'studies'}"], LOCAL)
    assert training.trained == ["unnormalized-seed0"]
    assert (folder / "none-seed0" / "model.zip").read_bytes() == (source / "model.zip").read_bytes()
    assert runs.read_history(runs.RunPaths(folder / "none-seed0"))[-1]["imported_from"] == str(source.resolve())
    assert set(pd.read_csv(folder / "jobs.csv").state) == {"completed"}
    with pytest.raises(ConfigError, match="fewer than the study's train.total_timesteps=4096"):
        sweep.plan([*study, "train.total_timesteps=4096", f"reuse={source}"], LOCAL)
    # a finished run as the repository keeps it (best/, no model.zip or checkpoints) is reusable; one without best/ not
    kept = tmp_path / "kept"
    shutil.copytree(trained_run, kept, ignore=shutil.ignore_patterns("model.zip", "checkpoints"))
    policy, origin = policies.load(trained_run / "model.zip")
    policies.save_policy(policy, kept / "best" / "model.zip", origin.timesteps)
    assert sweep.plan([*study, f"reuse={kept}"], LOCAL).reused == {"none-seed0": kept}
    shutil.rmtree(kept / "best")
    with pytest.raises(RunFolderError, match="a finished run that keeps no policy to import"):
        sweep.plan([*study, f"reuse={kept}"], LOCAL)
    runs.write_status(runs.RunPaths(kept), runs.INTERRUPTED)
    with pytest.raises(RunFolderError, match=r"not a finished run \(its status.json says interrupted\); finish it"):
        sweep.plan([*study, f"reuse={kept}"], LOCAL)


def test_the_summary_of_a_run_that_trained_past_the_studys_budget_stops_at_the_budget(tmp_path, fake, trained_run):
    from tests.helpers import TINY

    study = ["ablation=normalization", *TINY, "seeds=1", "train.total_timesteps=1024"]
    fake()
    folder = sweep.run_study([*study, f"reuse={trained_run}", f"run.root={tmp_path}"], LOCAL)
    episodes = pd.read_csv(trained_run / "episodes.csv")
    within = episodes[episodes.timesteps <= 1024].tail(64)
    row = pd.read_csv(folder / "jobs.csv").set_index("run").loc["none-seed0"]
    assert row.samples == 2048
    assert row.survival_steps == pytest.approx(within.survival_steps.mean())
    assert row.survival_steps != pytest.approx(episodes.tail(64).survival_steps.mean())


def test_reuse_of_a_run_with_another_config_or_of_no_run_is_one_line(tmp_path, trained_run):
    import shutil

    from tests.helpers import TINY

    other = tmp_path / "other"
    shutil.copytree(trained_run, other)
    config_module.save(config_module.load(other / "config.yaml", ["style.clearance=0.2"]), other / "config.yaml")
    with pytest.raises(ConfigError, match="matches no job of the study; the closest, none-seed0, differs in "
                                          "style.clearance"):
        sweep.plan(["ablation=normalization", *TINY, f"reuse={other}"], LOCAL)
    with pytest.raises(RunFolderError, match="no such run folder"):
        sweep.plan(["ablation=normalization", *TINY, f"reuse={tmp_path / 'missing'}"], LOCAL)
    result = CliRunner().invoke(app, ["sweep", "--launcher", "local", "ablation=normalization", *TINY,
                                      f"reuse={other}", f"run.root={tmp_path / 's'}"])
    assert result.exit_code == 2 and not (tmp_path / "s").exists()


@pytest.mark.slow
def test_a_study_whose_run_was_stopped_at_its_budget_before_completing_finishes_on_resume(tmp_path):
    study = [*TINY_STUDY[:-1], "seeds=1", "train.total_timesteps=512", "train.torch_threads=1", f"run.root={tmp_path}"]
    folder = sweep.run_study(study, LOCAL)
    stopped = runs.RunPaths(folder / "none-seed0")
    stopped.model.unlink()  # Ctrl-C after the last sample, before the run was marked completed
    runs.write_status(stopped, runs.INTERRUPTED, timesteps=512, signal="SIGINT")
    assert sweep.run_study([*study, f"resume={folder}"], LOCAL) == folder
    summary = pd.read_csv(folder / "jobs.csv")
    assert list(summary.run) == RUN_NAMES[:2] and (summary.state == "completed").all()
    assert stopped.model.is_file() and runs.read_status(stopped)["timesteps"] == 512
