"""One BLAS thread for sweep workers and compiled runs: no oversubscribed cores, no spinning helper threads.

A sweep's runs do small linear algebra (matrices of order about 2N + 6), where a multi-threaded
BLAS only costs: OpenBLAS starts ``cores - 1`` helper threads per library (numpy and scipy each
bundle one) and they spin for a while after each call.  With as many workers as cores, every
worker's helpers compete with the other workers for the CPUs (measured on 2 cores: 2 workers were
1.33x faster than 1 instead of about 2x).  So every executor runs its runs with one BLAS thread:

* :func:`one_thread_env` is the environment for processes started afresh (``spawn``): the
  variables are read when a BLAS library loads, so they must be set before numpy is imported
  there.  The Dask nanny already sets them for its workers (``distributed.nanny.pre-spawn-environ``).
* :func:`limit_blas_threads` changes the thread count of the OpenBLAS libraries already loaded in
  this process, through their ``*_set_num_threads`` function (a forked pool worker inherits the
  parent's libraries, already initialised with the parent's thread count; the environment is
  too late there).  It finds them in ``/proc/self/maps`` (Linux); elsewhere it does nothing.
* :func:`blas_threads` does the same for the duration of a ``with`` block and then restores the
  previous counts (the in-process executor, so that a library caller's process is left as it was).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import re
from collections.abc import Iterator

__all__ = ["ONE_THREAD_ENV", "one_thread_env", "loaded_openblas", "blas_thread_counts",
           "limit_blas_threads", "blas_threads"]

#: Environment variables that make BLAS/OpenMP libraries start with one thread.
ONE_THREAD_ENV: dict[str, str] = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                                  "MKL_NUM_THREADS": "1"}

# OpenBLAS builds name their entry points differently: plain, numpy's 64-bit-integer
# scipy-openblas (suffix 64_) and scipy's (prefix scipy_).
_PREFIXES = ("openblas", "scipy_openblas")
_SUFFIXES = ("", "64_")
_MAPS = re.compile(r"(/\S*openblas\S*\.so\S*)$", re.MULTILINE)


def one_thread_env(env: dict[str, str] | None = None) -> dict[str, str]:
    """A copy of ``env`` (default ``os.environ``) with :data:`ONE_THREAD_ENV` set."""
    return {**(os.environ if env is None else env), **ONE_THREAD_ENV}


class _OpenBLAS:
    """One loaded OpenBLAS library: its path and its get/set-num-threads functions."""

    def __init__(self, path: str, get, set_) -> None:
        self.path, self._get, self._set = path, get, set_

    def get(self) -> int:
        return int(self._get())

    def set(self, n: int) -> None:
        self._set(int(n))


#: The last scan of :func:`loaded_openblas` (the fast path limits every run: a scan costs ~1.5 ms).
_SCAN: list[list[_OpenBLAS]] = []


def loaded_openblas(refresh: bool = True) -> list[_OpenBLAS]:
    """The OpenBLAS libraries loaded in this process (empty if none, or not on Linux).

    Parameters
    ----------
    refresh : bool
        Scan ``/proc/self/maps`` again (default); False reuses the last scan if there was one (a
        library loaded since is then missed: for callers that have loaded numpy and scipy already).

    Returns
    -------
    list
        Objects with ``path``, ``get()`` (the thread count) and ``set(n)``.
    """
    if not refresh and _SCAN:
        return _SCAN[0]
    _SCAN[:] = [_scan()]
    return _SCAN[0]


def _scan() -> list[_OpenBLAS]:
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as fh:
            paths = sorted(set(_MAPS.findall(fh.read())))
    except OSError:
        return []
    libs = []
    for path in paths:
        try:  # RTLD_NOLOAD: a handle on the library already loaded, never a second copy
            lib = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
        except OSError:
            continue
        for prefix in _PREFIXES:
            for suffix in _SUFFIXES:
                get = getattr(lib, f"{prefix}_get_num_threads{suffix}", None)
                set_ = getattr(lib, f"{prefix}_set_num_threads{suffix}", None)
                if get is not None and set_ is not None:
                    get.restype, set_.restype = ctypes.c_int, None
                    set_.argtypes = [ctypes.c_int]
                    libs.append(_OpenBLAS(path, get, set_))
                    break
            else:
                continue
            break
    return libs


def blas_thread_counts() -> dict[str, int]:
    """Library path -> its current thread count, for every loaded OpenBLAS."""
    return {lib.path: lib.get() for lib in loaded_openblas()}


def limit_blas_threads(n: int = 1) -> dict[str, int]:
    """Set every loaded OpenBLAS to ``n`` threads and ``ONE_THREAD_ENV`` for libraries loaded later.

    Parameters
    ----------
    n : int
        Threads per library (>= 1).

    Returns
    -------
    dict
        Library path -> its thread count before the call.
    """
    if n == 1:
        os.environ.update(ONE_THREAD_ENV)
    before = {}
    for lib in loaded_openblas():
        before[lib.path] = lib.get()
        lib.set(n)
    return before


@contextlib.contextmanager
def blas_threads(n: int = 1, refresh: bool = True) -> Iterator[dict[str, int]]:
    """Run the block with every loaded OpenBLAS at ``n`` threads, then restore the counts
    (``refresh`` as in :func:`loaded_openblas`)."""
    libs = loaded_openblas(refresh)
    before = [lib.get() for lib in libs]
    for lib in libs:
        lib.set(n)
    try:
        yield {lib.path: n for lib in libs}
    finally:
        for lib, k in zip(libs, before, strict=True):
            lib.set(k)
