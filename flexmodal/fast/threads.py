"""How many threads the compiled sampler may use in this process (no numba needed to set it).

After a run the laws are evaluated once more at every output sample
(:func:`flexmodal.fast.kernels.sample_signals`): independent evaluations, ~9 ms of a 70 ms paper
run at N = 32, which a second thread halves on a machine with a second core.  A sweep worker runs
one run per core already: there the second thread would only compete, so the workers set one
(:func:`flexmodal.sweep.executors` at their start).
"""

from __future__ import annotations

import os

__all__ = ["sample_threads", "SAMPLES_PER_THREAD"]

#: Samples a thread of the sampler takes at least (fewer: one thread).  Starting and joining a
#: thread costs ~0.1 ms, the time of ~20 samples at N = 8.
SAMPLES_PER_THREAD = 200
_THREADS: list[int] = []


def _cpus() -> int:
    """CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def sample_threads(n: int | None = None) -> int:
    """Threads the sampler may use (no unit).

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
            raise ValueError(f"sample threads must be 1 or 2, got {n!r}")
        _THREADS[:] = [n]
    if not _THREADS:
        _THREADS.append(2 if _cpus() >= 2 else 1)
    return _THREADS[0]
