"""A tiny progress bar on stderr, tty-aware.

On a terminal it redraws one line (``\\r``) at most every 0.1 s: a bar over all the steps of the
batch, the run being flown and the step rate; a finished run leaves one line above the bar.
Anywhere else (a pipe, a CI log) only those lines are written, one per finished run.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress"]


class Progress:
    """Progress over ``total`` steps split into runs; see the module docstring."""

    def __init__(self, total: int, stream: TextIO | None = None, enabled: bool = True, width: int = 28) -> None:
        self.total = max(1, int(total))
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(enabled and callable(isatty) and isatty())
        self.width = width
        self.done = 0
        self._run_base = 0
        self._label = ""
        self._last_draw = 0.0
        self._run_start = time.perf_counter()
        self._drawn = False

    def start_run(self, label: str) -> None:
        self._label = label
        self._run_base = self.done
        self._run_start = time.perf_counter()

    def update(self, done_in_run: int, total_in_run: int) -> None:
        """Callback for :func:`hoverload.master.fly`."""
        self.done = self._run_base + done_in_run
        if not self.tty:
            return
        now = time.perf_counter()
        if now - self._last_draw < 0.1 and done_in_run < total_in_run:
            return
        self._last_draw = now
        elapsed = now - self._run_start
        rate = done_in_run / elapsed if elapsed > 0 else 0.0
        frac = min(1.0, self.done / self.total)
        filled = int(round(frac * self.width))
        bar = "#" * filled + "." * (self.width - filled)
        line = f"\r[{bar}] {frac * 100:5.1f}%  {self._label}  {rate / 1e3:6.1f}k steps/s"
        self.stream.write(line[: 4 + self.width + 70].ljust(4 + self.width + 50))
        self.stream.flush()
        self._drawn = True

    def end_run(self, message: str) -> None:
        """A run finished: on a terminal the bar moves on, elsewhere ``message`` is printed."""
        if not self.enabled:
            return
        self._clear()
        self.stream.write(message + "\n")
        self.stream.flush()

    def note(self, message: str) -> None:
        """A line of text that does not disturb the bar."""
        if not self.enabled:
            return
        self._clear()
        self.stream.write(message + "\n")
        self.stream.flush()

    def close(self) -> None:
        self._clear()

    def _clear(self) -> None:
        if self.tty and self._drawn:
            self.stream.write("\r" + " " * (4 + self.width + 50) + "\r")
            self.stream.flush()
            self._drawn = False
