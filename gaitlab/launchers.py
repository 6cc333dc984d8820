"""How a study's jobs run: one by one in this process, as local processes, or through submitit.

Every launcher does the same unit of work per job: train a new run, resume an unfinished one, or
skip a completed one (`job_action`). A failed job is recorded and the others go on.
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional

import submitit
import yaml

from gaitlab.config import compose, default_threads
from gaitlab.errors import ConfigError, Interrupted
from gaitlab.runs import COMPLETED, RunPaths, read_status, write_atomic
from gaitlab.studies import Job

LAUNCHERS = ("local", "parallel", "submitit-local", "slurm")
# Threads per job when --threads-per-job is not given; None = train's default (all cores).
DEFAULT_THREADS = {"local": None, "parallel": 1, "submitit-local": 1, "slurm": 4}
DEFAULT_TIME_MIN = 24 * 60  # submitit jobs' time limit; longer runs are requeued and resumed
TRAIN, RESUME, SKIP = "train", "resume", "skip"
EXIT_INTERRUPTED = (130, -signal.SIGINT)  # the CLI's exit code, or killed by an unhandled SIGINT

# Called as each job ends, with its error message or None.
Recorder = Callable[[Job, Optional[str]], None]


@dataclass(frozen=True)
class LaunchOptions:
    """Where and how wide a study runs.

    Attributes:
        launcher: parallel (the default: local processes, one core each, as many at once as there
            are cores: on 2 cores two trainings side by side get more samples/s in total than one
            with both cores, docs/performance.md), local (one job at a time, in this process), submitit-local
            (submitit's LocalExecutor: every job at once; the SLURM path, run locally) or slurm.
        threads_per_job: train.threads and train.torch_threads of each job, and its SLURM
            cpus_per_task; None = DEFAULT_THREADS of the launcher.
        partition: SLURM partition.
        time_min: submitit jobs' time limit (min); None = DEFAULT_TIME_MIN.
        slurm: extra submitit SLURM parameters as KEY=VALUE, e.g. account=abc or mem=8G.
    """

    launcher: str = "parallel"
    threads_per_job: Optional[int] = None
    partition: Optional[str] = None
    time_min: Optional[int] = None
    slurm: tuple[str, ...] = ()

    @property
    def threads(self) -> Optional[int]:
        return self.threads_per_job or DEFAULT_THREADS.get(self.launcher)

    @property
    def minutes(self) -> int:
        return self.time_min or DEFAULT_TIME_MIN

    def validate(self) -> None:
        """One-line errors for a bad launcher, thread count or SLURM parameter."""
        if self.launcher not in LAUNCHERS:
            raise ConfigError(f"--launcher {self.launcher}: unknown; one of: {', '.join(LAUNCHERS)}")
        if self.threads_per_job is not None and self.threads_per_job < 1:
            raise ConfigError(f"--threads-per-job {self.threads_per_job}: must be a positive integer")
        if self.time_min is not None and self.time_min < 1:
            raise ConfigError(f"--time {self.time_min}: must be a positive number of minutes")
        self.submitit_parameters()

    def check_cluster(self) -> None:
        """Before running (a dry run may be planned anywhere): SLURM needs its tools here."""
        if self.launcher == "slurm" and shutil.which("srun") is None:
            raise ConfigError("--launcher slurm: no srun here; run it on a SLURM login node "
                              "(--launcher submitit-local runs the same path on this machine)")

    def thread_overrides(self) -> tuple[str, ...]:
        """The overrides that give each job its share of the cores."""
        if self.threads is None:
            return ()
        return (f"train.threads={self.threads}", f"train.torch_threads={self.threads}")

    def jobs_at_once(self, n_jobs: int) -> int:
        if self.launcher == "local":
            return 1
        if self.launcher == "parallel":  # threads x jobs <= cores
            return max(1, min(n_jobs, default_threads() // self.threads))
        return n_jobs  # submitit-local starts all; SLURM queues them (limit: --slurm array_parallelism=N)

    def describe(self, n_jobs: int) -> str:
        """What this launcher will do with n_jobs, in words."""
        threads = f"{self.threads} thread(s) each" if self.threads else "all cores"
        if self.launcher == "slurm":
            where = f", partition {self.partition}" if self.partition else ""
            return f"a SLURM array of {n_jobs} jobs, {threads}, {self.minutes} min limit{where}"
        at_once = self.jobs_at_once(n_jobs)
        return f"{self.launcher}: {at_once} job(s) at once, {threads}"

    def submitit_parameters(self) -> dict[str, Any]:
        """AutoExecutor.update_parameters arguments (slurm_* ones apply on SLURM only)."""
        parameters: dict[str, Any] = {"name": "gaitlab", "timeout_min": self.minutes}
        if self.threads:
            parameters["cpus_per_task"] = self.threads
        if self.partition:
            parameters["slurm_partition"] = self.partition
        # A private classmethod, but the one AutoExecutor itself checks names against.
        valid = submitit.SlurmExecutor._valid_parameters()
        for item in self.slurm:
            key, sep, value = item.partition("=")
            if not sep or key not in valid:
                raise ConfigError(f"--slurm {item}: expected KEY=VALUE with KEY one of: {', '.join(sorted(valid))}")
            parameters[f"slurm_{key}"] = yaml.safe_load(value)
        return parameters


def job_action(run: Path) -> str:
    """TRAIN a job without a run folder, SKIP a completed one, RESUME any other (interrupted, failed, killed)."""
    paths = RunPaths(run)
    if not paths.root.exists():
        return TRAIN
    return SKIP if read_status(paths).get("state") == COMPLETED else RESUME


def run_job(folder: Path, job: Job, overrides: tuple[str, ...] = ()) -> Optional[str]:
    """Trains, resumes or skips one job of the study in `folder`; `overrides` are the launcher's.

    Returns:
        None, or the one-line error of a failed job (train.py leaves its traceback in error.log).

    Raises:
        Interrupted: SIGINT/SIGTERM stopped training after a checkpoint.
    """
    from gaitlab.resume import resume  # torch and SB3: only where a job runs, not for --dry-run
    from gaitlab.train import train

    run = Path(folder) / job.name
    action = job_action(run)
    print(f"gaitlab: {job.name}: {action}", file=sys.stderr, flush=True)
    try:
        if action == TRAIN:
            train(compose(_train_overrides(folder, job, overrides)))
        elif action == RESUME:
            resume(run, overrides)
    except Interrupted:
        raise
    except Exception as error:  # recorded in the summary; the other jobs go on
        lines = str(error).strip().splitlines()
        return lines[0][:500] if lines else type(error).__name__
    return None


def launch(options: LaunchOptions, folder: Path, jobs: list[Job], record: Recorder) -> None:
    """Runs every job through the chosen launcher, calling `record` as each ends.

    Raises:
        KeyboardInterrupt or Interrupted: the study was stopped; the runs stopped are resumable.
    """
    overrides = options.thread_overrides()
    pending = []
    for job in jobs:
        if job_action(folder / job.name) == SKIP:
            print(f"gaitlab: {job.name}: completed already, skipped", file=sys.stderr, flush=True)
            record(job, None)
        else:
            pending.append(job)
    if not pending:
        return
    if options.launcher == "local":
        for job in pending:
            record(job, run_job(folder, job, overrides))
    elif options.launcher == "parallel":
        _ChildProcesses(folder, overrides, record).run(pending, options.jobs_at_once(len(pending)))
    else:
        _launch_submitit(options, folder, pending, overrides, record)


# --- parallel: one child process per job --------------------------------------------------------


class _ChildProcesses:
    """Each job as a `gaitlab train` child process, at most `jobs_at_once` at a time (a thread pool
    waits on them). The children run in their own session, so that a Ctrl-C reaches them once,
    forwarded from here: each saves a checkpoint, and no further job starts."""

    def __init__(self, folder: Path, overrides: tuple[str, ...], record: Recorder):
        self.folder, self.overrides, self.record = Path(folder), overrides, record
        self._stopping = threading.Event()
        self._lock = threading.Lock()
        self._running: set[subprocess.Popen] = set()

    def run(self, jobs: list[Job], jobs_at_once: int) -> None:
        pool = ThreadPoolExecutor(jobs_at_once, thread_name_prefix="gaitlab-sweep")
        try:
            for future in [pool.submit(self._run_one, job) for job in jobs]:
                future.result()
        except KeyboardInterrupt:
            self._stop()
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    def _run_one(self, job: Job) -> None:
        action = job_action(self.folder / job.name)
        if action == SKIP:
            self.record(job, None)
            return
        log_path = self.folder / "logs" / f"{job.name}.log"
        log_path.parent.mkdir(exist_ok=True)
        with log_path.open("a") as log:
            with self._lock:
                if self._stopping.is_set():
                    return
                child = subprocess.Popen(_train_command(self.folder, job, self.overrides, action), stdout=log,
                                         stderr=subprocess.STDOUT, start_new_session=True)
                self._running.add(child)
            print(f"gaitlab: {job.name}: {action}, log in {log_path}", file=sys.stderr, flush=True)
            code = child.wait()
        stopped = code in EXIT_INTERRUPTED or self._stopping.is_set()  # its run folder says how far it got
        with self._lock:  # one summary write at a time
            self._running.discard(child)
            self.record(job, None if code == 0 or stopped else _last_line(log_path.read_text()))

    def _stop(self) -> None:
        with self._lock:
            self._stopping.set()
            for child in self._running:
                child.send_signal(signal.SIGINT)


def _train_command(folder: Path, job: Job, overrides: tuple[str, ...], action: str) -> list[str]:
    """The `gaitlab train` command line that trains (TRAIN) or resumes (RESUME) a job's run."""
    run = folder / job.name
    args = _train_overrides(folder, job, overrides) if action == TRAIN else [f"resume={run}", *overrides]
    return [*_gaitlab_executable(), "train", *args]


def _gaitlab_executable() -> list[str]:
    # The console script beside this interpreter makes command.txt read `gaitlab train ...`.
    script = Path(sys.executable).with_name("gaitlab")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "gaitlab.cli"]


# --- submitit: SLURM, or its LocalExecutor --------------------------------------------------------


class _SubmititJob(submitit.helpers.Checkpointable):
    """`run_job` as a submitit callable. Being Checkpointable, it is requeued on SLURM's
    pre-timeout or preemption signal, and the requeued job resumes the run from its last checkpoint."""

    def __call__(self, folder: Path, job: Job, overrides: tuple[str, ...]) -> Optional[str]:
        return run_job(folder, job, overrides)


def _launch_submitit(options: LaunchOptions, folder: Path, jobs: list[Job], overrides: tuple[str, ...],
                     record: Recorder) -> None:
    cluster = "slurm" if options.launcher == "slurm" else "local"
    folder = folder.resolve()  # the jobs may start elsewhere
    executor = submitit.AutoExecutor(folder=folder / "submitit", cluster=cluster)
    executor.update_parameters(**options.submitit_parameters())
    n = len(jobs)
    handles = executor.map_array(_SubmititJob(), [folder] * n, jobs, [overrides] * n)
    ids = {job.name: handle.job_id for job, handle in zip(jobs, handles)}
    write_atomic(folder / "submitit" / "jobs.json", json.dumps(ids, indent=2) + "\n")
    print(f"gaitlab: submitted {n} jobs ({cluster}); logs in {folder / 'submitit'}", file=sys.stderr, flush=True)
    try:
        for job, handle in zip(jobs, handles):
            record(job, _submitit_result(handle))
    except KeyboardInterrupt:
        for handle in handles:
            handle.cancel(check=False)  # SLURM: scancel sends SIGTERM, and training saves a checkpoint
        for handle in handles:  # so that the summary shows where each run stopped
            handle.wait()
        raise


def _submitit_result(handle: submitit.Job) -> Optional[str]:
    try:
        return handle.result()
    except Exception as error:  # the job raised or died; its log is in the submitit folder
        return _last_line(str(error)) or type(error).__name__


# --- helpers ------------------------------------------------------------------------------------


def _train_overrides(folder: Path, job: Job, overrides: tuple[str, ...]) -> list[str]:
    """The overrides of a new run: the job's, the launcher's, and its place in the study folder."""
    return [*job.overrides, *overrides, f"run.root={folder}", f"run.name={job.name}"]


def _last_line(text: str) -> str:
    """The last line of a log or traceback: the error that ended it."""
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    return lines[-1][:500] if lines else ""
