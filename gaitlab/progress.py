"""Progress of long work: a bar with samples/s and ETA on a terminal, a line a minute in a log file."""

from __future__ import annotations

import collections
import sys
import time

from tqdm import tqdm

LOG_INTERVAL_S = 60.0
RECENT_EPISODES = 64


class Progress:
    """Tracks work done (in `unit`s, e.g. samples) towards `total` and the mean survival of the recent episodes."""

    def __init__(self, total: int, start: int = 0, unit: str = "samples", stream=None):
        self.total, self.start, self.done, self.unit = total, start, start, unit
        self.stream = stream or sys.stderr
        self._survival: collections.deque[int] = collections.deque(maxlen=RECENT_EPISODES)
        self._t0 = self._last_log = time.monotonic()
        self._bar = None
        if self.stream.isatty():
            self._bar = tqdm(total=total, initial=start, unit=unit, unit_scale=True, dynamic_ncols=True,
                             file=self.stream, smoothing=0.05)

    def episode(self, survival_steps: int) -> None:
        self._survival.append(survival_steps)

    def update(self, done: int) -> None:
        step, self.done = done - self.done, done
        if self._bar is not None:
            self._bar.update(step)
            if self._survival:
                self._bar.set_postfix_str(f"survival {self.mean_survival:.0f}", refresh=False)
        elif time.monotonic() - self._last_log >= LOG_INTERVAL_S:
            self._last_log = time.monotonic()
            print(self.line(), file=self.stream, flush=True)

    @property
    def mean_survival(self) -> float:
        return sum(self._survival) / len(self._survival) if self._survival else float("nan")

    def line(self) -> str:
        elapsed = time.monotonic() - self._t0
        rate = (self.done - self.start) / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        return (f"{self.done}/{self.total} {self.unit} ({100 * self.done / self.total:.1f}%), {rate:.1f} {self.unit}/s, "
                f"ETA {_duration(eta)}, mean survival {self.mean_survival:.0f} steps")

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _duration(seconds: float) -> str:
    if seconds == float("inf"):
        return "?"
    hours, rest = divmod(int(seconds), 3600)
    return f"{hours}h{rest // 60:02d}m" if hours else f"{rest // 60}m{rest % 60:02d}s"
