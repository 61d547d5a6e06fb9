"""Timing statistics and the timer used by every benchmark case."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from typing import TypeVar

__all__ = ["summarize", "time_call", "format_time"]

T = TypeVar("T")


def summarize(times: Sequence[float]) -> dict[str, float | int]:
    """Minimum, median and count of repeated wall times.

    Parameters
    ----------
    times : sequence of float
        Wall times of the repeats, s (at least one).

    Returns
    -------
    dict
        ``wall_time_s_min``, ``wall_time_s_median`` (s) and ``repeats``.

    Raises
    ------
    ValueError
        If ``times`` is empty or holds a negative or non-finite value.
    """
    values = [float(t) for t in times]
    if not values:
        raise ValueError("no timings to summarize")
    if any(not (v >= 0.0 and v < float("inf")) for v in values):
        raise ValueError(f"timings must be finite and non-negative, got {values}")
    return {"wall_time_s_min": min(values), "wall_time_s_median": statistics.median(values),
            "repeats": len(values)}


def time_call(fun: Callable[[], T], clock: Callable[[], float] = time.perf_counter) -> tuple[float, T]:
    """Wall time of one call of ``fun`` and its return value.

    Parameters
    ----------
    fun : callable
        Called without arguments.
    clock : callable, optional
        Monotonic clock in seconds (for tests).

    Returns
    -------
    seconds : float
    value : object
        What ``fun`` returned.
    """
    start = clock()
    value = fun()
    return clock() - start, value


def format_time(seconds: float | None) -> str:
    """Human-readable duration for tables: ``"12.3 ms"``, ``"0.345 s"``, ``"45.1 s"`` (``"-"`` if None)."""
    if seconds is None:
        return "-"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.0f} us"
    if seconds < 0.1:
        return f"{seconds * 1e3:.1f} ms"
    if seconds < 10:
        return f"{seconds:.3f} s"
    return f"{seconds:.1f} s"
