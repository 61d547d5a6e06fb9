"""The second thread a run may use, and running two halves of independent work in two threads.

The compiled path's work at a run's output samples (:mod:`flexmodal.fast`: the laws' signals, ~11 ms
at N = 32, and the result collection, ~13 ms) needs only the samples already written, so a second
thread can take it beside the integration on a machine with a second core
(:class:`flexmodal.fast.stepper.SampleFollower`; :func:`in_two` splits a batch of samples in halves
where no integration runs beside, e.g. after an RK4 run).  A sweep worker runs one run
per core already: there the second thread would only compete, so the workers set one
(:func:`flexmodal.sweep.executors` at their start).  (The Lyapunov channels' numpy blocks in two
threads were slower than in one, measured: not done.)
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable

__all__ = ["helper_threads", "in_two", "usable_cpus"]

_THREADS: list[int] = []


def usable_cpus() -> int:
    """CPUs this process may run on (its affinity on Linux, else the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def helper_threads(n: int | None = None) -> int:
    """Threads a run may use for its independent work (no unit).

    Parameters
    ----------
    n : int, optional
        Set it for this process: 1 (the calling thread only) or 2.  None: read it (default 2 if the
        process may run on two CPUs or more, else 1).

    Returns
    -------
    int
        The setting now in force.
    """
    if n is not None:
        if isinstance(n, bool) or not isinstance(n, int) or n not in (1, 2):
            raise ValueError(f"helper threads must be 1 or 2, got {n!r}")
        _THREADS[:] = [n]
    if not _THREADS:
        _THREADS.append(2 if usable_cpus() >= 2 else 1)
    return _THREADS[0]


def in_two(first: Callable[[], object], second: Callable[[], object]) -> None:
    """``second()`` in a new thread while ``first()`` runs in this one; returns when both have, and
    re-raises the second's exception here (the first's propagates as usual, after the join).

    A thread per call, not a pool: a pool made before a sweep forks its workers would be dead there.
    """
    errors: list[BaseException] = []

    def run() -> None:
        try:
            second()
        except BaseException as exc:  # re-raised in the caller's thread
            errors.append(exc)

    worker = threading.Thread(target=run, name="flexmodal-helper", daemon=True)
    worker.start()
    try:
        first()
    finally:
        worker.join()
    if errors:
        raise errors[0]
