"""Run folders: their layout, and writes that a kill at any moment leaves readable.

Whole files (config, status, models) are written to a temporary file and renamed into place;
logs are CSV files that only ever grow by whole lines, and readers ignore a torn last line.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import socket
import sys
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any, Iterable, Iterator

import pandas as pd

from gaitlab.errors import RunFolderError, first_line

RUNNING, COMPLETED, FAILED, INTERRUPTED = "running", "completed", "failed", "interrupted"
TRANSIENT_STATUS = ("signal", "error", "stopped")  # describe one state only
_UMASK = os.umask(0)
os.umask(_UMASK)


STUDY_FILE = "study.yaml"  # marks a study folder (gaitlab sweep) and holds its jobs

# The files of an evaluation folder (RUN/eval by default), written by gaitlab.evaluate.
EVAL_STEPS, EVAL_METRICS, EVAL_CONFIG = "steps.parquet", "metrics.json", "eval_config.yaml"
EVAL_GRID, EVAL_GRID_SOURCE = "grid.csv", "grid.json"  # gaitlab eval --grid: the table, and what it evaluated
EVAL_ROBUSTNESS = "robustness"  # gaitlab eval --robustness: RUN/eval/robustness.csv, .json and the figure
EVAL_OFF_GRID = "off_grid"  # gaitlab eval --off-grid N: RUN/eval/off_grid/grid.csv of points drawn off the grid
BEST_EVALUATION = "evaluation.json"  # beside best/'s model.zip and config.yaml: the evaluation that chose it


@dataclass(frozen=True)
class RunPaths:
    """The files of one run folder."""

    root: Path

    @property
    def config(self) -> Path:
        return self.root / "config.yaml"

    @property
    def status(self) -> Path:
        return self.root / "status.json"

    @property
    def episodes(self) -> Path:
        return self.root / "episodes.csv"

    @property
    def progress(self) -> Path:
        return self.root / "progress.csv"

    @property
    def checkpoints(self) -> Path:
        return self.root / "checkpoints"

    @property
    def model(self) -> Path:
        return self.root / "model.zip"

    @property
    def error_log(self) -> Path:
        return self.root / "error.log"

    @property
    def eval(self) -> Path:
        return self.root / "eval"

    @property
    def eval_csv(self) -> Path:
        """eval.csv: one row per evaluation during training (the folder `eval` holds `gaitlab eval`'s)."""
        return self.root / "eval.csv"

    @property
    def best(self) -> Path:
        """best/: the best policy that the evaluations during training found, loadable like a run."""
        return self.root / "best"

    @property
    def best_model(self) -> Path:
        """best/model.zip: the policy alone; what a finished run keeps in the repository."""
        return self.best / "model.zip"

    @property
    def render(self) -> Path:
        return self.root / "render"

    def exists(self) -> bool:
        return self.config.is_file()


def new_run_name(parts: Iterable[str]) -> str:
    """<part>-<part>-...-<timestamp>, e.g. clearance_0.20-forward-none-seed0-20261214-190102."""
    return "-".join([*parts, datetime.now().strftime("%Y%m%d-%H%M%S")])


def create_run_folder(root: Path, name: str, unique: bool = False) -> RunPaths:
    """A new, empty run folder, made atomically so that two processes never share one.

    Args:
        unique: on a clash, add -2, -3, ... to the name (for generated names) instead of refusing.

    Raises:
        RunFolderError: the folder exists and `unique` is false.
    """
    Path(root).mkdir(parents=True, exist_ok=True)
    for attempt in range(1, 1000 if unique else 2):
        path = Path(root) / (name if attempt == 1 else f"{name}-{attempt}")
        try:
            path.mkdir()
            return RunPaths(path)
        except FileExistsError:
            continue
    existing = RunPaths(Path(root) / name)
    if being_trained(existing):
        raise RunFolderError(f"{existing.root} already exists and process {read_status(existing)['pid']} is "
                             "training it; pick another run.name")
    raise RunFolderError(f"{existing.root} already exists; pick another run.name, or continue that run with "
                         f"resume={existing.root}")


HISTORY_FILE = "history.jsonl"


def append_history(run: RunPaths, event: str, **fields: Any) -> None:
    """Adds one line to the run's history.jsonl: when it was started, resumed or branched, and how."""
    line = json.dumps({"event": event, "time": datetime.now().isoformat(timespec="seconds"),
                       "command": command_line(), **fields}, default=str)
    path = run.root / HISTORY_FILE
    previous = path.read_text() if path.is_file() else ""
    write_atomic(path, previous + line + "\n")


def read_history(run: RunPaths) -> list[dict[str, Any]]:
    """The run's history.jsonl, oldest first; [] for a run from before it existed."""
    path = run.root / HISTORY_FILE
    if not path.is_file():
        return []
    entries = []
    for line in path.read_text().splitlines():
        try:
            entries.append(json.loads(line))
        except ValueError:  # a line torn by a kill, or edited by hand: the others still count
            continue
    return [entry for entry in entries if isinstance(entry, dict)]


def open_run(path: Path | str) -> RunPaths:
    """An existing run folder, or a one-line error saying what is wrong with it."""
    run = RunPaths(Path(path))
    if run.root.is_file():  # e.g. RUN/model.zip: commands that take a model file name it with an option
        raise RunFolderError(f"{run.root}: a file, not a run folder; give the folder that holds it (a command "
                             "that takes a model file names it with an option, e.g. gaitlab eval --checkpoint FILE)")
    if not run.root.is_dir():
        raise RunFolderError(f"{run.root}: no such run folder")
    if not run.config.is_file():
        raise RunFolderError(f"{run.root}: not a gaitlab run (no config.yaml)")
    return run


def checkpoint_path(run: RunPaths, timesteps: int) -> Path:
    return run.checkpoints / f"step_{timesteps:012d}.zip"


def checkpoint_timesteps(path: Path) -> int | None:
    """The samples in a checkpoint's file name (step_<timesteps>.zip); None for another name."""
    prefix, _, digits = Path(path).stem.partition("_")
    return int(digits) if prefix == "step" and digits.isdigit() else None


def evaluated_checkpoints(run: RunPaths) -> set[str]:
    """The names of the checkpoints that an evaluation in RUN/eval (or a folder below it: metrics.json,
    grid.json) names as the model it evaluated: rotation keeps them, so that the evaluation can be
    rerun. A recorded path is matched by its last three parts (RUN/checkpoints/step_N.zip), since it
    is as the user typed it, relative to wherever they were."""
    named = set()
    records = [*run.eval.rglob(EVAL_METRICS), *run.eval.rglob(EVAL_GRID_SOURCE)] if run.eval.is_dir() else []
    for record in records:
        try:
            path = Path(json.loads(record.read_text())["model"]["path"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
        if path.parent.name == run.checkpoints.name and path.parent.parent.name == run.root.resolve().name:
            named.add(path.name)
    return named


def checkpoints(run: RunPaths) -> list[tuple[int, Path]]:
    """(timesteps, path) of a run's checkpoints, oldest first."""
    found = ((checkpoint_timesteps(path), path) for path in run.checkpoints.glob("step_*.zip"))
    return sorted((timesteps, path) for timesteps, path in found if timesteps is not None)


# --- whole files --------------------------------------------------------------------------------


def write_atomic(path: Path, content: str | bytes) -> None:
    """Writes a whole file so that readers see the old or the new content, never a mix."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(content, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600 files; give the usual permissions
        with os.fdopen(fd, mode) as f:
            f.write(content)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextmanager
def folder_written_beside(target: Path) -> Iterator[Path]:
    """Yields a hidden folder beside `target` to fill, renamed to `target` when the block ends: a copy
    cut short never looks like a finished folder. On an error the partial folder is removed, and an
    OSError becomes a one-line RunFolderError."""
    target = Path(target)
    partial = target.with_name(f".{target.name}.partial")
    shutil.rmtree(partial, ignore_errors=True)
    try:
        partial.mkdir(parents=True)
        yield partial
        partial.rename(target)
    except OSError as error:
        shutil.rmtree(partial, ignore_errors=True)
        raise RunFolderError(f"{target}: could not write it ({first_line(error)})") from None
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise


def write_status(run: RunPaths, state: str, **fields: Any) -> None:
    """status.json: the state (running/completed/failed/interrupted) and progress figures."""
    kept = {k: v for k, v in read_status(run).items() if k not in TRANSIENT_STATUS}
    status = {**kept, **fields, "state": state, "updated": time.time(), "pid": os.getpid(),
              "host": socket.gethostname()}
    write_atomic(run.status, json.dumps(status, indent=2) + "\n")


def being_trained(run: RunPaths) -> bool:
    """Whether a live process on this machine says it is training the run.

    A run copied from another machine (or committed while training) names a process id that means
    nothing here, so only this host's processes count.
    """
    status = read_status(run)
    pid = status.get("pid")
    if status.get("state") != RUNNING or status.get("host") != socket.gethostname():
        return False
    if not isinstance(pid, int) or pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, but another user's
        return True
    return True


def read_status(run: RunPaths) -> dict[str, Any]:
    """The run's status.json; {} when absent or unreadable."""
    try:
        status = json.loads(run.status.read_text())
    except (OSError, ValueError):
        return {}
    return status if isinstance(status, dict) else {}


# --- logs ---------------------------------------------------------------------------------------


class CsvLog:
    """An append-only CSV with a fixed header. Each row is written and flushed as one line.

    A log of an earlier version whose columns are all among `columns` gains the new ones, empty in
    its old rows (a run resumed after gaitlab added a column); any other header is refused.
    """

    def __init__(self, path: Path, columns: list[str]):
        self.path = Path(path)
        self.columns = list(columns)
        if self.path.exists() and self.path.stat().st_size > 0:
            header = self.path.open().readline().rstrip("\n").split(",")
            if header != self.columns and set(header) < set(self.columns):
                self._drop_torn_line()
                write_atomic(self.path, read_csv(self.path).reindex(columns=self.columns).to_csv(index=False))
            elif header != self.columns:
                raise RunFolderError(f"{self.path}: its columns differ from this gaitlab version's")
            self._drop_torn_line()
        else:
            write_atomic(self.path, ",".join(self.columns) + "\n")
        self._file = self.path.open("a")

    def append(self, row: dict[str, Any]) -> None:
        self._file.write(",".join(_csv_field(row.get(column)) for column in self.columns) + "\n")
        self._file.flush()

    def close(self) -> None:
        self._file.close()

    def _drop_torn_line(self) -> None:
        data = self.path.read_bytes()
        if not data.endswith(b"\n"):
            write_atomic(self.path, data[: data.rfind(b"\n") + 1])


def _csv_field(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, float):
        return repr(value)
    text = str(value)
    return f'"{text}"' if "," in text or '"' in text else text


def read_csv(path: Path) -> pd.DataFrame:
    """A log written by CsvLog; a torn last line (a kill mid-write) is ignored."""
    try:
        data = Path(path).read_text()
    except OSError as error:
        raise RunFolderError(f"{path}: cannot read it ({error.strerror})") from None
    if not data.endswith("\n"):
        data = data[: data.rfind("\n") + 1]
    if not data.strip():
        return pd.DataFrame()
    try:
        return pd.read_csv(io.StringIO(data))
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise RunFolderError(f"{path}: not a readable CSV log ({str(error).splitlines()[0]})") from None


def truncate_csv(path: Path, column: str, limit: float) -> None:
    """Drops the rows whose `column` exceeds `limit` (rows logged after the checkpoint a run resumes from)."""
    path = Path(path)
    if not path.exists():
        return
    frame = read_csv(path)
    if column in frame and (frame[column] > limit).any():
        kept = frame[frame[column] <= limit]
        write_atomic(path, kept.to_csv(index=False))


def command_line() -> str:
    """How this process was started, for the run folder."""
    return " ".join([Path(sys.argv[0]).name, *sys.argv[1:]])


def code_version() -> str:
    """gaitlab's version, and the git commit of its source when it runs from a checkout (an editable
    install), not when it is installed into site-packages."""
    import subprocess

    from gaitlab import __version__

    checkout = Path(__file__).resolve().parents[1]
    commit = ""
    if (checkout / ".git").exists():
        try:
            commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=checkout, capture_output=True,
                                    text=True, timeout=5).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            commit = ""
    return f"{__version__}+{commit}" if commit else __version__
