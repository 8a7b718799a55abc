"""One-line progress bars on a terminal: generations of a GA run, runs of a sweep.

Both draw on stderr by default, nothing when the stream is not a terminal, redraw in place
(``\\r`` ... ``ESC[K``) and end with a newline on :meth:`TerminalBar.close`.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any, TextIO

__all__ = ["ProgressBar", "RunsBar", "TerminalBar"]


class TerminalBar:
    """What the bars share: the stream, whether to draw, the bar itself, the time left, the newline."""

    def __init__(self, stream: TextIO | None = None, width: int = 24, force: bool = False):
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = force or bool(isatty and isatty())
        self.width = width
        self.t0 = time.perf_counter()
        self.drawn = False

    def bar(self, fraction: float) -> str:
        filled = round(fraction * self.width)
        return "#" * filled + "-" * (self.width - filled)

    @staticmethod
    def eta(left: float) -> str:
        return f"{left:.0f}s left" if math.isfinite(left) else "--"

    def write(self, line: str) -> None:
        """Draw ``line`` over the previous one."""
        self.stream.write(line + "\x1b[K")
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()
            self.drawn = False


class ProgressBar(TerminalBar):
    """A GA generation hook that draws a one-line progress bar on a terminal (stderr by default).

    Draws nothing when the stream is not a terminal (unless force=True), and
    at most ``rate`` times a second. start is the generation the run starts
    from (None: the generation before the first one the bar sees). Call
    :meth:`close` at the end.
    """

    def __init__(self, total: int, start: int | None = None, stream: TextIO | None = None, width: int = 24,
                 label: str = "", force: bool = False, rate: float = 10.0):
        super().__init__(stream, width, force)
        self.total, self.start, self.label = total, start, label
        self.interval = 1.0 / rate
        self.last = -math.inf

    def __call__(self, stats: Any, state: Any = None) -> None:
        """Hook of :func:`selfcause.evolution.evolve.evolve`: ``stats`` is a
        ``selfcause.evolution.ga.GenerationStats``."""
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.start is None:  # a resumed run: rates count from where it resumed
            self.start, self.t0 = stats.generation - 1, now
        if now - self.last < self.interval and stats.generation < self.total:
            return
        self.last = now
        done = stats.generation
        fraction = min(1.0, done / self.total) if self.total else 1.0
        elapsed = now - self.t0
        rate = (done - self.start) / elapsed if elapsed > 0 else 0.0
        left = (self.total - done) / rate if rate > 0 else math.inf
        label = f"{self.label} " if self.label else ""
        self.write(f"\r{label}[{self.bar(fraction)}] {done}/{self.total} best {stats.best:.3f} "
                   f"median {stats.median:.3f} div {stats.diversity:.3f} | {rate:.0f} gen/s, "
                   f"{self.eta(left)}")


class RunsBar(TerminalBar):
    """A one-line progress bar of a sweep's runs done / total on a terminal: its on_start and on_run."""

    def __init__(self, stream: TextIO | None = None, width: int = 24):
        super().__init__(stream, width)
        self.dashboard, self.total, self.done0 = None, 0, 0

    def start(self, info: dict) -> None:
        self.total, self.dashboard = info["total"], info["dashboard"]
        self.done0 = info["total"] - info["todo"]
        self.t0 = time.perf_counter()
        self.draw(self.done0, 0)

    def run_ended(self, row: dict, rows: list[dict]) -> None:
        self.draw(sum(r["status"] == "done" for r in rows), sum(r["status"] == "failed" for r in rows))

    def draw(self, done: int, failed: int) -> None:
        if not self.enabled:
            return
        ended = done + failed
        fraction = ended / self.total if self.total else 1.0
        elapsed = time.perf_counter() - self.t0
        rate = (ended - self.done0) / elapsed * 60 if elapsed > 0 else 0.0
        left = (self.total - ended) / rate * 60 if rate > 0 else math.inf
        failures = f", {failed} failed" if failed else ""
        where = f" | dashboard {self.dashboard}" if self.dashboard else ""
        self.write(f"\r[{self.bar(fraction)}] {done}/{self.total} runs{failures} | {rate:.1f} runs/min, "
                   f"{self.eta(left)}{where}")
