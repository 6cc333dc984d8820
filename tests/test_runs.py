"""Run-folder files stay readable whatever moment a process dies at."""

import pytest

from gaitlab import runs
from gaitlab.errors import RunFolderError


def test_csv_log_appends_whole_lines_and_readers_skip_a_torn_one(tmp_path):
    path = tmp_path / "log.csv"
    log = runs.CsvLog(path, ["a", "b", "note"])
    log.append({"a": 1, "b": 0.5, "note": "x, y"})
    log.append({"a": 2, "b": True})
    log.close()
    with path.open("a") as f:
        f.write("3,0.7")  # killed mid-line
    frame = runs.read_csv(path)
    assert frame.a.tolist() == [1, 2]
    assert frame.note.iloc[0] == "x, y" and frame.b.iloc[1] == 1
    # Reopening for append drops the torn line first, so the next row starts on its own line.
    log = runs.CsvLog(path, ["a", "b", "note"])
    log.append({"a": 4, "b": 0.1})
    log.close()
    assert runs.read_csv(path).a.tolist() == [1, 2, 4]


def test_csv_log_refuses_a_file_with_other_columns(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("x,y\n1,2\n")
    with pytest.raises(RunFolderError, match="columns differ"):
        runs.CsvLog(path, ["a", "b"])


def test_write_atomic_keeps_the_old_content_when_writing_fails(tmp_path):
    path = tmp_path / "status.json"
    runs.write_atomic(path, "old")

    class Exploding:
        def __len__(self):
            raise KeyboardInterrupt

    with pytest.raises(TypeError):
        runs.write_atomic(path, Exploding())
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["status.json"]


def test_truncate_csv_drops_rows_after_a_checkpoint(tmp_path):
    path = tmp_path / "episodes.csv"
    log = runs.CsvLog(path, ["timesteps", "survival_steps"])
    for t in (100, 200, 300):
        log.append({"timesteps": t, "survival_steps": 5})
    log.close()
    runs.truncate_csv(path, "timesteps", 200)
    assert runs.read_csv(path).timesteps.tolist() == [100, 200]


def test_open_run_explains_what_is_wrong(tmp_path):
    with pytest.raises(RunFolderError, match="no such run folder"):
        runs.open_run(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(RunFolderError, match="not a gaitlab run"):
        runs.open_run(tmp_path / "empty")
    (tmp_path / "empty" / "model.zip").write_bytes(b"")
    with pytest.raises(RunFolderError, match="model.zip: a file, not a run folder; .*--checkpoint FILE"):
        runs.open_run(tmp_path / "empty" / "model.zip")


def test_status_is_merged_and_transient_fields_dropped(tmp_path):
    run = runs.RunPaths(tmp_path)
    runs.write_status(run, runs.INTERRUPTED, timesteps=5, signal="SIGINT")
    runs.write_status(run, runs.RUNNING, wall_s=1.0)
    status = runs.read_status(run)
    assert status["state"] == "running" and status["timesteps"] == 5 and "signal" not in status
    run.status.write_text("{torn")
    assert runs.read_status(run) == {}


def test_only_a_live_process_on_this_host_counts_as_training(tmp_path):
    import os
    import socket
    import subprocess

    run = runs.RunPaths(tmp_path)
    child = subprocess.Popen(["sleep", "30"])
    try:
        runs.write_atomic(run.status, f'{{"state": "running", "pid": {child.pid}, "host": "{socket.gethostname()}"}}')
        assert runs.being_trained(run)
        runs.write_atomic(run.status, f'{{"state": "running", "pid": {child.pid}, "host": "elsewhere"}}')
        assert not runs.being_trained(run)
        runs.write_atomic(run.status, f'{{"state": "interrupted", "pid": {child.pid}, "host": "{socket.gethostname()}"}}')
        assert not runs.being_trained(run)
    finally:
        child.kill()
        child.wait()
    runs.write_atomic(run.status, f'{{"state": "running", "pid": {child.pid}, "host": "{socket.gethostname()}"}}')
    assert not runs.being_trained(run)
    runs.write_status(run, runs.RUNNING)
    assert runs.read_status(run)["pid"] == os.getpid() and not runs.being_trained(run)
