"""Progress of long work: a bar with rate and ETA redrawn on a terminal, a line a minute in a log file."""

from __future__ import annotations

import collections
import shutil
import sys
import time

TERMINAL_INTERVAL_S = 0.5
RECENT_EPISODES = 64  # finished episodes averaged: the progress line, the success mark, a study's summary
LOG_INTERVAL_S = 60.0
BAR_WIDTH = 24


class Progress:
    """Tracks work done (in `unit`s, e.g. samples) towards `total` and the mean survival of the recent episodes."""

    def __init__(self, total: int, start: int = 0, unit: str = "samples", stream=None):
        self.total, self.start, self.done, self.unit = total, start, start, unit
        self.stream = stream or sys.stderr
        self._terminal = self.stream.isatty()
        self._interval = TERMINAL_INTERVAL_S if self._terminal else LOG_INTERVAL_S
        self._survival: collections.deque[int] = collections.deque(maxlen=RECENT_EPISODES)
        self._evaluation = ""
        self._training: dict[str, str] = {}
        self._t0 = self._last_shown = time.monotonic()
        self._shown_done: int | None = None

    def episode(self, survival_steps: int) -> None:
        self._survival.append(survival_steps)

    def evaluation(self, summary: str) -> None:
        """Shows `summary` (the last evaluation's result) on every line from now on."""
        self._evaluation = summary

    def training(self, what: str, note: str) -> None:
        """Shows `note` about `what` the training envs follow (e.g. a ramp's share) on every line; "" none."""
        self._training[what] = note

    def update(self, done: int) -> None:
        self.done = done
        if time.monotonic() - self._last_shown >= self._interval:
            self._show()

    @property
    def mean_survival(self) -> float:
        return sum(self._survival) / len(self._survival) if self._survival else float("nan")

    def line(self) -> str:
        elapsed = time.monotonic() - self._t0
        rate = (self.done - self.start) / elapsed if elapsed > 0 else 0.0
        eta = max(0, self.total - self.done) / rate if rate > 0 else float("inf")
        fraction = min(1.0, self.done / self.total) if self.total else 1.0
        text = (f"{self.done}/{self.total} {self.unit} ({100 * fraction:.1f}%), {rate:.1f} {self.unit}/s, "
                f"ETA {_duration(eta)}")
        if self._survival:
            text += f", mean survival {self.mean_survival:.0f} steps"
        text += "".join(f", {note}" for note in self._training.values() if note)
        if self._evaluation:
            text += f", {self._evaluation}"
        if self._terminal:
            filled = round(BAR_WIDTH * fraction)
            text = f"[{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {text}"
        return text

    def close(self) -> None:
        """Shows the final state (in a log file, unless its last line showed it); on a terminal, ends the
        redrawn line."""
        if self._terminal or self.done != self._shown_done:
            self._show()
        if self._terminal:
            self.stream.write("\n")
            self.stream.flush()

    def _show(self) -> None:
        self._last_shown, self._shown_done = time.monotonic(), self.done
        if self._terminal:
            width = shutil.get_terminal_size(fallback=(100, 24)).columns or 100
            self.stream.write("\r" + self.line()[: width - 1].ljust(width - 1))
            self.stream.flush()
        else:
            print(self.line(), file=self.stream, flush=True)


def _duration(seconds: float) -> str:
    if seconds == float("inf"):
        return "?"
    hours, rest = divmod(int(seconds), 3600)
    return f"{hours}h{rest // 60:02d}m" if hours else f"{rest // 60}m{rest % 60:02d}s"
