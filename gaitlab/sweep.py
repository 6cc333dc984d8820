"""`gaitlab sweep`: a study's folder, its jobs run through a launcher, and jobs.csv.

A study folder runs/<kind>-<name>-<timestamp>/ holds study.yaml (the expanded jobs), one run
folder per job (the layout of `gaitlab train`) and jobs.csv (each job's state and final means).
The layout, the table's columns and the launchers are described in docs/studies.md.
"""

from __future__ import annotations

import math
import shutil
import signal
import sys
import threading
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any, Iterator, Optional

import pandas as pd
import yaml

from gaitlab import config as config_module
from gaitlab.config import override_key
from gaitlab.errors import ConfigError, Interrupted, RunFailed, RunFolderError
from gaitlab.launchers import LaunchOptions, launch
from gaitlab.progress import RECENT_EPISODES
from gaitlab.rules import trained_samples
from gaitlab.runs import (COMPLETED, STUDY_FILE, RunPaths, append_history, checkpoints, command_line,
                          folder_written_beside, open_run, read_csv, read_history, read_status, write_atomic)
from gaitlab.schema import Config
from gaitlab.studies import Job, Request, Study, compose_jobs, expand, load_study, parse_request

JOBS_FILE = "jobs.csv"
LEGACY_JOBS_FILE = "summary.csv"  # the name before gaitlab plot's summary.csv took it
FINAL_COLUMNS = ("survival_steps", "imitation_nominal", "performance")
JOB_COLUMNS = ["run", "variant", "seed", "state", "samples", *FINAL_COLUMNS, "wall_s", "error"]
# Training samples/s by (sim, ppo) option: stage (5) of `gaitlab bench sim=S ppo=P` on an idle 2-core
# machine (docs/studies.md's table; its runs in docs/performance.md). Other pairs count at their sim's ppo=paper rate, else sim=paper's.
MEASURED_SAMPLES_PER_SECOND = {("paper", "paper"): 581.0, ("fast", "paper"): 1267.0, ("fast", "stable"): 1766.0}
MEASURED_WHERE = "gaitlab bench's training rate on an idle 2-core machine (docs/studies.md)"


@dataclass(frozen=True)
class Plan:
    """A validated study command: nothing has run and nothing is on disk yet."""

    request: Request
    study: Study
    jobs: list[Job]
    configs: dict[str, Config]  # by job name
    reused: dict[str, Path]  # job name -> the finished run (reuse=RUN) that stands for it


def plan(args: list[str] | tuple[str, ...], options: LaunchOptions = LaunchOptions()) -> Plan:
    """Parses, expands and validates `KIND=NAME [OVERRIDES] [seeds=N] [resume=DIR]`.

    Raises:
        ConfigError: an unknown study, option or key (one line), before anything is created.
        RunFolderError: a resume= folder that is not a study of these jobs, or a reuse= run that cannot
            stand for one.
    """
    options.validate()
    request = parse_request(args)
    study = load_study(request.study)
    jobs = expand(study, request.overrides, request.seeds)
    if options.thread_overrides():
        for override in request.overrides:
            if override_key(override) in ("train.threads", "train.torch_threads"):
                raise ConfigError(f"{override}: with --launcher {options.launcher}, set threads with --threads-per-job")
    if request.resume is not None:
        _check_same_jobs(request.resume, jobs)
    configs = compose_jobs(jobs)
    return Plan(request, study, jobs, configs, match_reused(request.reuse, jobs, configs))


def match_reused(paths: tuple[Path, ...], jobs: list[Job], configs: dict[str, Config]) -> dict[str, Path]:
    """The job that each reuse=RUN stands for: the one whose config equals the run's, but for
    EXPERIMENT_NEUTRAL_KEYS and run.* (`gaitlab.config.experiment`; the seed counts).

    Raises:
        RunFolderError: a missing run, or one that is not finished.
        ConfigError: a run that matches no job (naming the closest job's first difference).
    """
    wanted = {job.name: config_module.experiment(configs[job.name]) for job in jobs}
    matched: dict[str, Path] = {}
    for path in paths:
        run = open_run(path)
        status = read_status(run)
        if status.get("state") != COMPLETED:
            raise RunFolderError(f"reuse={path}: not a finished run (its status.json says {status.get('state')}); "
                                 f"finish it with gaitlab train resume={path} first")
        if not (run.model.is_file() or run.best_model.is_file()):
            raise RunFolderError(f"reuse={path}: a finished run that keeps no policy to import (no model.zip or "
                                 "best/model.zip)")
        theirs = config_module.experiment(config_module.load(run.config))
        differences = {name: config_module.differing_keys(theirs, job) for name, job in wanted.items()}
        closest = min(differences, key=lambda name: len(differences[name]))
        if differences[closest]:
            key = differences[closest][0]
            raise ConfigError(f"reuse={path}: its config matches no job of the study; the closest, {closest}, "
                              f"differs in {key} ({theirs.get(key)} vs {wanted[closest].get(key)})")
        if closest in matched:
            raise ConfigError(f"reuse={path}: job {closest} is already reused from {matched[closest]}")
        budget = configs[closest].train.total_timesteps
        if int(status.get("timesteps", 0)) < budget and not status.get("stopped"):
            raise ConfigError(f"reuse={path}: it trained {status.get('timesteps', 0)} samples, fewer than the "
                              f"study's train.total_timesteps={budget}, and did not stop early; extend it with "
                              f"gaitlab train resume={path} train.total_timesteps={budget}")
        matched[closest] = run.root
    return matched


def import_reused(folder: Path, reused: dict[str, Path]) -> None:
    """Copies each reused run into the study folder under its job's name (logs, model, evaluations
    and its newest checkpoint), and records where it came from in its history."""
    for name, source in reused.items():
        target = folder / name
        if target.exists():
            imports = [entry.get("imported_from") for entry in read_history(RunPaths(target))]
            if str(Path(source).resolve()) in imports:
                continue  # imported by an earlier start of this study
            raise RunFolderError(f"reuse={source}: {target} exists already and is another run")
        keep = {path.name for _, path in checkpoints(RunPaths(source))[-1:]}

        def older_checkpoints(where: str, names: list[str]) -> list[str]:
            return [n for n in names if Path(where).name == "checkpoints" and n not in keep]

        with folder_written_beside(target) as partial:
            shutil.copytree(source, partial, ignore=older_checkpoints, dirs_exist_ok=True)
            append_history(RunPaths(partial), "import", imported_from=str(Path(source).resolve()))
        print(f"gaitlab: {name}: reused {source}", file=sys.stderr, flush=True)


def run_study(args: list[str] | tuple[str, ...], options: LaunchOptions = LaunchOptions()) -> Path:
    """Runs (or, with resume=DIR, continues) a study and returns its folder.

    Raises:
        ConfigError: bad input, before anything is created.
        Interrupted: Ctrl-C; jobs.csv so far is written, and resume= continues the study.
        RunFailed: some runs did not complete; the others ran, and jobs.csv says which.
    """
    study_plan = plan(args, options)
    options.check_cluster()
    folder = _study_folder(study_plan)
    import_reused(folder, study_plan.reused)
    errors: dict[str, Optional[str]] = {}

    def record(job: Job, error: Optional[str]) -> None:
        errors[job.name] = error
        write_jobs_table(folder, study_plan, errors)

    again = _resume_command(args, folder, options)
    try:
        with _sigterm_as_interrupt():
            launch(options, folder, study_plan.jobs, record)
    except (Interrupted, KeyboardInterrupt):
        write_jobs_table(folder, study_plan, errors)
        raise Interrupted(f"study interrupted; jobs so far in {folder / JOBS_FILE}; continue with: {again}") from None
    table = write_jobs_table(folder, study_plan, errors)
    unfinished = table[table.state != COMPLETED]
    if len(unfinished):
        raise RunFailed(f"{len(unfinished)} of {len(table)} runs did not complete ({', '.join(unfinished.run)}); "
                        f"see {folder / JOBS_FILE}; retry them with: {again}")
    return folder


def dry_run(args: list[str] | tuple[str, ...], options: LaunchOptions = LaunchOptions(),
            samples_per_second: Optional[float] = None) -> str:
    """The job list and the estimated cost of a study command, without running anything.

    With resume=DIR, the samples that its runs already hold are not counted.
    """
    study_plan = plan(args, options)
    study, jobs, folder = study_plan.study, study_plan.jobs, study_plan.request.resume
    lines = [f"study {study.spec}: {study.description}",
             f"{len(jobs)} jobs ({len(study.variants)} variants x {len(jobs) // len(study.variants)} seed(s)); "
             f"{options.describe(len(jobs))}"]
    robot = study_plan.configs[jobs[0].name].robot
    if robot.leg_scale != 1.0:
        lines.insert(1, f"robot={robot.name}: the style and command options are at its size (robot.leg_scale="
                        f"{robot.leg_scale:g}: lengths x{robot.leg_scale:g}, periods and speeds "
                        f"x{robot.leg_scale ** 0.5:.3g}); each job's values are at the end of its line")
    samples, seconds, rates = 0, 0.0, {}
    for job in jobs:
        cfg = study_plan.configs[job.name]
        left = _samples_left(folder / job.name, cfg.train.total_timesteps) if folder else cfg.train.total_timesteps
        left = 0 if job.name in study_plan.reused else left
        samples += left
        if left:
            measured, rate = _measured_rate(cfg)
            rates[measured] = rate
            seconds += left / (samples_per_second or rate)
        where = f"reused from {study_plan.reused[job.name]}" if job.name in study_plan.reused else f"{left:,} samples to train"
        lines.append(f"  {job.name:28s} {' '.join(job.overrides)}  [{where}]{_at_robot_size(cfg)}")
    cost = (f"about {seconds / 3600:.1f} machine-hours" if seconds >= 3600 else
            f"about {seconds / 60:.0f} machine-minutes" if seconds >= 60 else "under a machine-minute")
    lines.append(f"cost: {samples:,} samples, {cost} at {_rate_text(samples_per_second, rates)}" if samples else
                 "cost: nothing to train (every job is reused or already trained)")
    lines.append(f"folder: {folder or _new_folder(study_plan, '<date-time>')}")
    return "\n".join(lines)


def jobs_text(folder: Path) -> str:
    """A finished study's jobs.csv in a few columns, for the terminal."""
    table = read_csv(Path(folder) / JOBS_FILE).astype({"samples": "Int64"})
    shown = table[["run", "state", "samples", "survival_steps", "wall_s"]].rename(
        columns={"survival_steps": "mean survival (last episodes)"})
    return shown.to_string(index=False, float_format=lambda value: f"{value:.1f}")


def _at_robot_size(cfg) -> str:
    """A job's style and command as it will train them, where a robot's size has scaled the options."""
    if cfg.robot.leg_scale == 1.0:
        return ""
    style, command = cfg.style, cfg.command
    return (f"  (clearance {style.clearance} m, dh/h {style.double_support_ratio}, T {style.period} s, "
            f"command ({command.vx}, {command.vy}) m/s)")


def write_jobs_table(folder: Path, study_plan: Plan, errors: dict[str, Optional[str]]) -> pd.DataFrame:
    """jobs.csv: one row per job, from its status.json and episodes.csv; returns the rows."""
    rows = [_job_row(Path(folder) / job.name, job, trained_samples(study_plan.configs[job.name]),
                     errors.get(job.name))
            for job in study_plan.jobs]
    table = pd.DataFrame(rows, columns=JOB_COLUMNS)
    write_atomic(Path(folder) / JOBS_FILE, table.to_csv(index=False))
    legacy = Path(folder) / LEGACY_JOBS_FILE  # a study begun before the rename: its table now lives in jobs.csv
    if legacy.is_file() and legacy.read_text().split("\n", 1)[0] == ",".join(JOB_COLUMNS):
        legacy.unlink()
    return table


def read_jobs(folder: Path) -> list[Job]:
    """The jobs stored in a study folder's study.yaml."""
    path = Path(folder) / STUDY_FILE
    if not path.is_file():
        raise RunFolderError(f"{folder}: not a gaitlab study folder (no {STUDY_FILE})")
    try:
        return [Job.from_dict(job) for job in yaml.safe_load(path.read_text())["jobs"]]
    except (yaml.YAMLError, KeyError, TypeError, ValueError) as error:
        raise RunFolderError(f"{path}: not a readable study file ({type(error).__name__})") from None


# --- internals ----------------------------------------------------------------------------------


def _study_folder(study_plan: Plan) -> Path:
    """The new study folder with its study.yaml, or the resume= one (`plan` checked its jobs)."""
    request, study, jobs = study_plan.request, study_plan.study, study_plan.jobs
    if request.resume is not None:
        return request.resume
    folder = _new_folder(study_plan, f"{datetime.now():%Y%m%d-%H%M%S}")
    try:
        folder.mkdir(parents=True)
    except FileExistsError:
        raise RunFolderError(f"{folder} already exists; start the study again in a second") from None
    content = {"study": study.spec, "description": study.description, "command": command_line(),
               "overrides": list(request.overrides), "jobs": [job.as_dict() for job in jobs]}
    write_atomic(folder / STUDY_FILE, yaml.safe_dump(content, sort_keys=False))
    return folder


def _new_folder(study_plan: Plan, stamp: str) -> Path:
    """A new study's folder: run.root (the command's, else the jobs' config's) / KIND-NAME-<stamp>."""
    root = study_plan.request.root or Path(study_plan.configs[study_plan.jobs[0].name].run.root)
    return root / f"{study_plan.study.kind}-{study_plan.study.name}-{stamp}"


def _check_same_jobs(folder: Path, jobs: list[Job]) -> None:
    stored = read_jobs(folder)
    if stored != jobs:
        names = {job.name for job in stored} ^ {job.name for job in jobs}
        differ = next((a.name for a, b in zip(stored, jobs) if a != b), None)
        what = f"jobs {', '.join(sorted(names))} differ" if names else f"job {differ} has other overrides"
        raise RunFolderError(f"resume={folder}: {what}; repeat the command that made it "
                             f"(its study.yaml holds the jobs)")


def _job_row(root: Path, job: Job, budget: int, error: Optional[str]) -> dict[str, Any]:
    run = RunPaths(root)
    status = read_status(run)
    state = status.get("state") or ("failed" if error else "not started")
    return {"run": job.name, "variant": job.variant, "seed": job.seed, "state": state,
            "samples": status.get("timesteps", 0), **_final_means(run, budget),
            "wall_s": round(float(status.get("wall_s", math.nan)), 1), "error": error or status.get("error", "")}


def _final_means(run: RunPaths, budget: int) -> dict[str, float]:
    """Means of the last RECENT_EPISODES episodes within the study's budget of samples (a reused run
    may have trained on past it); NaN without episodes."""
    try:
        episodes = read_csv(run.episodes) if run.episodes.is_file() else pd.DataFrame()
    except RunFolderError:  # an unreadable log leaves its figures empty, not the summary unwritten
        episodes = pd.DataFrame()
    if len(episodes):
        episodes = episodes[episodes["timesteps"] <= budget]
    episodes = episodes.tail(RECENT_EPISODES)
    return {column: float(episodes[column].mean()) if column in episodes else math.nan for column in FINAL_COLUMNS}


def _samples_left(run: Path, total: int) -> int:
    status = read_status(RunPaths(run))
    return 0 if status.get("state") == COMPLETED else max(0, total - int(status.get("timesteps", 0)))


def _measured_rate(cfg: Config) -> tuple[str, float]:
    """The measured training rate that counts for `cfg`, and what it was measured at: its sim and ppo, else
    its sim's ppo=paper rate, else sim=paper's."""
    rates = MEASURED_SAMPLES_PER_SECOND
    key = next(key for key in ((cfg.sim.name, cfg.ppo.name), (cfg.sim.name, "paper"), ("paper", "paper")) if key in rates)
    counted = f"sim={key[0]} ppo={key[1]}"
    asked = f"sim={cfg.sim.name} ppo={cfg.ppo.name}"
    return (counted if counted == asked else f"{asked} (no measurement; counted as {counted})"), rates[key]


def _rate_text(samples_per_second: Optional[float], rates: dict[str, float]) -> str:
    """Where the estimate's rate comes from: the option, or the measured `rates` that the jobs use."""
    if samples_per_second:
        return f"{samples_per_second:g} samples/s (--samples-per-second)"
    used = ", ".join(f"{options}: {rate:g}" for options, rate in rates.items())
    return (f"{used} samples/s, {MEASURED_WHERE}, one training at a time (jobs side by side, one core each, "
            "get more in total); --samples-per-second sets your own")


def _resume_command(args: list[str] | tuple[str, ...], folder: Path, options: LaunchOptions) -> str:
    kept = [arg for arg in args if not arg.startswith("resume=")]
    launcher = [] if options.launcher == LaunchOptions().launcher else [f"--launcher {options.launcher}"]
    return " ".join(["gaitlab sweep", *launcher, *kept, f"resume={folder}"])


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM stops the study as Ctrl-C does (a scheduler's or `kill`'s polite stop)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
