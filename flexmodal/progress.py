"""Progress lines for long work: convergence studies, benchmarks and sweeps.

Examples
--------
>>> with Progress(len(grids), "converge") as progress:  # doctest: +SKIP
...     for n in grids:
...         run_case(n)
...         progress.step(f"N={n}")

writes, at most about twice a second and always for the last step, lines such as::

    [converge] 3/12 N=8 (2.1 s elapsed, ~6.3 s left)

to standard error.  Nothing is written when ``quiet=True``, or when the stream is
not a terminal (a log file, a pipe, a CI job) unless ``force=True``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from types import TracebackType
from typing import TextIO

from ._validate import check_int, check_real

__all__ = ["Progress", "format_seconds"]


def format_seconds(seconds: float) -> str:
    """Format a duration for a progress line: ``"2.1 s"``, ``"3 min 05 s"``, ``"1 h 02 min"``.

    Parameters
    ----------
    seconds : float
        Non-negative duration.

    Returns
    -------
    str
    """
    seconds = max(0.0, seconds)
    if seconds < 59.95:
        return f"{seconds:.1f} s"
    whole = round(seconds)
    if whole < 3600:
        return f"{whole // 60} min {whole % 60:02d} s"
    minutes = round(seconds / 60)
    return f"{minutes // 60} h {minutes % 60:02d} min"


def _is_tty(stream: object) -> bool:
    try:
        return bool(stream.isatty())  # type: ignore[attr-defined]
    except (AttributeError, OSError, ValueError):  # no isatty, or a closed file
        return False


class Progress:
    """Report progress through ``total`` steps as single lines on a stream.

    Parameters
    ----------
    total : int
        Number of steps expected (0 is allowed and prints nothing).
    label : str
        Shown in brackets at the start of each line, e.g. ``"converge"``.
    quiet : bool, optional
        Never write anything (wins over ``force``).
    stream : text stream, optional
        Where to write; standard error (looked up when the reporter is created) by
        default.
    force : bool, optional
        Write even if ``stream`` is not a terminal.
    min_interval : float, optional
        Least time in seconds between two lines (the last step is always shown).
    clock : callable, optional
        Monotonic clock in seconds; for tests.

    Attributes
    ----------
    count : int
        Steps taken so far.
    enabled : bool
        Whether lines are written.
    """

    def __init__(
        self,
        total: int,
        label: str,
        *,
        quiet: bool = False,
        stream: TextIO | None = None,
        force: bool = False,
        min_interval: float = 0.5,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.total = check_int("total", total, lo=0)
        self.label = label
        self.min_interval = check_real("min_interval", min_interval, lo=0.0)
        self.stream: TextIO = sys.stderr if stream is None else stream
        self.enabled = not quiet and (force or _is_tty(self.stream))
        self.count = 0
        self._clock = clock
        self._start = clock()
        self._last_write: float | None = None
        self._last_written_count = 0
        self._message = ""

    def __enter__(self) -> Progress:
        self._start = self._clock()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        # Left before the last step (break or exception) with steps not yet shown:
        # show where it stopped, so that the last line on screen is not stale.
        if self.enabled and self.count != self._last_written_count:
            self._write(self._line(self._message, self._clock(), stopped=True))

    @property
    def elapsed(self) -> float:
        """Seconds since the start (creation, or entering the ``with`` block)."""
        return self._clock() - self._start

    def step(self, message: str = "") -> None:
        """Count one step and, if due, write a progress line.

        Parameters
        ----------
        message : str, optional
            What was just done, e.g. ``"N=8"``.
        """
        self.count += 1
        self._message = message
        if not self.enabled:
            return
        now = self._clock()
        due = self._last_write is None or now - self._last_write >= self.min_interval
        if due or self.count == self.total:
            self._last_write = now
            self._last_written_count = self.count
            self._write(self._line(message, now))

    def _line(self, message: str, now: float, *, stopped: bool = False) -> str:
        elapsed = now - self._start
        timing = f"{format_seconds(elapsed)} elapsed"
        if stopped:
            timing += ", stopped"
        elif 0 < self.count < self.total:
            left = elapsed / self.count * (self.total - self.count)
            timing += f", ~{format_seconds(left)} left"
        text = f" {message}" if message else ""
        return f"[{self.label}] {self.count}/{self.total}{text} ({timing})"

    def _write(self, line: str) -> None:
        try:
            self.stream.write(line + "\n")
            self.stream.flush()
        except (OSError, ValueError):  # closed or broken stream: stop reporting, keep working
            self.enabled = False
