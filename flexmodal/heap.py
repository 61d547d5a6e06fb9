"""Keep freed memory for the next run: glibc's malloc thresholds in flexmodal's own processes.

A paper run allocates some tens of arrays of 0.1-3 MB (the samples and the result signals:
2001 samples x 56 nodes is 0.9 MB).  glibc serves each from its heap, returns the top of the
heap to the system as soon as more than ~2x the largest recent allocation is free, and maps
the next one back in page by page: on the 2-core VM that is ~2 000-3 300 page faults a run on the
compiled path (~5 600 on the numpy path), and kept it is 3-20 (90 at most on the numpy path).
In paired runs (``python -m flexmodal.benchmarks.heap_policy``) a compiled run got 5-10 % faster
(33.5 -> 29.9 ms under load, ~28.5 -> 27.5 ms idle); on the numpy path the gain is within the
machine's noise.  :func:`keep_freed_memory` fixes the two
thresholds (``M_MMAP_THRESHOLD`` 32 MiB: smaller arrays come from the heap;
``M_TRIM_THRESHOLD`` 256 MiB: up to that much freed heap is kept for reuse), so the second and
later runs of a process reuse the pages of the first.  The price is resident memory: a process
keeps up to 256 MiB of freed heap (a paper run's peak is ~100 MB in all).

It changes the whole process, so the library never calls it on import or from
:func:`flexmodal.simulate.simulate`; flexmodal's own processes do: the command line
(:func:`flexmodal.cli.main`), the sweep workers (:mod:`flexmodal.sweep.executors`) and the
benchmarks.  A script that runs many simulations may call it too.  Set the environment
variable ``FLEXMODAL_MALLOC=system`` to keep glibc's own policy.  Elsewhere than glibc (musl,
macOS, Windows) it does nothing.
"""

from __future__ import annotations

import ctypes
import os
import sys

__all__ = ["keep_freed_memory", "MMAP_THRESHOLD", "TRIM_THRESHOLD", "ENV"]

#: Allocations below this size (bytes) come from the heap, not from their own mapping.
MMAP_THRESHOLD = 32 * 1024 * 1024
#: Freed memory at the top of the heap (bytes) kept for reuse before glibc returns it.
TRIM_THRESHOLD = 256 * 1024 * 1024
#: The environment variable that turns the policy off (value ``system``).
ENV = "FLEXMODAL_MALLOC"

_M_TRIM_THRESHOLD = -1  # glibc's <malloc.h>
_M_MMAP_THRESHOLD = -3
_applied: list[bool] = []


def keep_freed_memory() -> bool:
    """Set glibc's malloc thresholds (see the module docstring) once per process.

    Returns
    -------
    bool
        True if the thresholds are set (now or by an earlier call); False where there is no glibc
        ``mallopt``, or with ``FLEXMODAL_MALLOC=system``.
    """
    if _applied:
        return _applied[0]
    ok = False
    if os.environ.get(ENV, "").strip().lower() != "system" and sys.platform.startswith("linux"):
        try:
            mallopt = ctypes.CDLL(None).mallopt
        except (OSError, AttributeError):  # no glibc (musl has no mallopt thresholds)
            mallopt = None
        if mallopt is not None:
            mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
            ok = (mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD) == 1
                  and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD) == 1)
    _applied.append(ok)
    return ok
