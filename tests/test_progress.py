"""The progress display: rate, ETA and survival, redrawn on a terminal, a line a minute in a log."""

import io

from gaitlab import progress
from gaitlab.progress import Progress


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_terminal_gets_a_redrawn_bar_with_rate_and_eta(monkeypatch):
    now = [0.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: now[0])
    monkeypatch.setenv("COLUMNS", "200")
    stream = Terminal()
    bar = Progress(1000, stream=stream)
    bar.episode(40)
    now[0] = 10.0
    bar.update(250)  # 250 samples in 10 s: 25/s, 750 left: 30 s
    assert "250/1000 samples (25.0%), 25.0 samples/s, ETA 0m30s, mean survival 40 steps" in stream.getvalue()
    assert stream.getvalue().startswith("\r[######")
    now[0] = 20.0
    bar.update(1000)
    bar.close()
    assert stream.getvalue().endswith("\n") and "ETA 0m00s" in stream.getvalue()


def test_work_past_the_total_shows_no_negative_eta(monkeypatch):
    now = [0.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: now[0])
    bar = Progress(1000, stream=io.StringIO())
    now[0] = 10.0
    bar.done = 1200  # e.g. a whole last rollout past the total
    assert "1200/1000 samples (100.0%), 120.0 samples/s, ETA 0m00s" in bar.line()


def test_log_file_gets_whole_lines_at_most_once_a_minute_and_the_final_state(monkeypatch):
    now = [0.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: now[0])
    stream = io.StringIO()
    bar = Progress(100, stream=stream)
    for t, done in ((30, 10), (61, 20), (90, 30), (122, 40)):
        now[0] = t
        bar.update(done)
    bar.close()  # its last line showed the final state
    lines = stream.getvalue().splitlines()
    assert [line.split()[0] for line in lines] == ["20/100", "40/100"]
    now[0] = 130
    bar.update(50)
    bar.close()  # a final state that no line showed yet
    assert [line.split()[0] for line in stream.getvalue().splitlines()] == ["20/100", "40/100", "50/100"]
    assert "\r" not in stream.getvalue()
