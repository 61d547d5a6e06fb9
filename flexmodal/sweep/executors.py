"""Where the runs of a sweep execute: in this process, a local process pool, or Dask.

Every executor implements :class:`Executor`: :meth:`Executor.prepare` runs a warm-up where the
runs will execute, :meth:`Executor.map_unordered` yields the results of ``fn(task)`` as they
finish (in any order), and :meth:`Executor.close` releases the workers; after an interruption
(``KeyboardInterrupt``) it drops the runs still in flight.  Every local worker runs with one
BLAS thread (:mod:`flexmodal.blas_threads`: with as many workers as cores, more threads only
compete for the cores).

* :class:`InProcess` (``--workers 1``): one run after another in this process, for debugging
  (one BLAS thread while the runs execute; the previous count is restored).
* :class:`ProcessPool` (``--workers N``, the default): :class:`concurrent.futures.ProcessPoolExecutor`,
  started at the first :meth:`~ProcessPool.map_unordered` (forked from this process where the
  platform allows it, after the warm-up, so the workers inherit the loaded modules and compiled
  code).  Each worker sets its BLAS libraries to one thread.  Workers ignore SIGINT, so Ctrl-C
  reaches only the driver, which cancels the queued runs and terminates the workers (the runs in
  flight are lost and redone by the next invocation).  A worker that dies (killed, out of
  memory) breaks the pool: the sweep stops with :class:`WorkerLostError`, keeping every row
  written, and the next invocation redoes the rest.
* :class:`Dask` (``--dask local`` or ``--dask ADDRESS``): a ``distributed`` LocalCluster of
  ``workers`` single-threaded worker processes (one BLAS thread each), forked where the platform
  allows it after the warm-up (as the pool's), or an existing scheduler, where the warm-up runs
  on every worker (``Client.run``); the results come back with their completion events
  (``as_completed(..., with_results=True)``); Dask itself reschedules the runs of a worker that
  dies.  Needs the optional extra ``flexmodal[dask]``; the workers of a remote cluster need
  flexmodal installed and, for ``--keep-results``, the output folder on a shared file system.
"""

from __future__ import annotations

import multiprocessing
import signal
from collections.abc import Callable, Iterable, Iterator
from typing import Any, Protocol, runtime_checkable

__all__ = ["Executor", "InProcess", "ProcessPool", "Dask", "WorkerLostError", "make_executor", "DASK_MISSING",
           "LOCAL_CLUSTER_CONFIG"]

#: The one-line error for ``--dask`` when the optional ``dask[distributed]`` extra is not installed.
DASK_MISSING = ("--dask needs the optional dependency dask[distributed]: "
                "pip install 'flexmodal[dask]'")


class WorkerLostError(RuntimeError):
    """A worker process died (killed, out of memory): the runs in flight and queued are not done."""


@runtime_checkable
class Executor(Protocol):
    """Runs tasks and yields their results as they finish."""

    name: str

    def prepare(self, fn: Callable[[], Any]) -> None:
        """Run ``fn()`` once where the runs will execute (a warm-up: imports, compiled code)."""
        ...

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        """Yield ``fn(task)`` for every task, in completion order."""
        ...

    def close(self, interrupted: bool = False) -> None:
        """Release the workers; with ``interrupted``, drop the runs in flight."""
        ...


class InProcess:
    """Run the tasks one after the other in this process."""

    name = "in-process"

    def prepare(self, fn: Callable[[], Any]) -> None:
        """Nothing to prepare: the first run loads what it needs (``fn`` is not called)."""
        return None

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        """Yield ``fn(task)`` for every task, in the order of ``tasks`` (one at a time, here).

        The runs execute with one BLAS thread (:func:`flexmodal.blas_threads.blas_threads`); the
        previous count is restored when the iteration ends.

        Parameters
        ----------
        fn : callable
            The function to run on each task.
        tasks : iterable
            The tasks.

        Yields
        ------
        object
            ``fn(task)``; an exception of ``fn`` propagates.
        """
        from ..blas_threads import blas_threads

        with blas_threads(1):
            for task in tasks:
                yield fn(task)

    def close(self, interrupted: bool = False) -> None:
        """Nothing to release (no workers); ``interrupted`` is accepted for the :class:`Executor` protocol."""
        return None


def _start_method(requested: str | None) -> str:
    """``requested``, checked, or ``"fork"`` where the platform has it (else its first method)."""
    methods = multiprocessing.get_all_start_methods()
    method = requested or ("fork" if "fork" in methods else methods[0])
    if method not in methods:
        raise ValueError(f"start_method must be one of {', '.join(methods)}, got {requested!r}")
    return method


def _init_worker(prepare: Callable[[], Any] | None) -> None:
    """A pool worker's initializer: Ctrl-C is the driver's, one BLAS thread, freed memory kept
    (:func:`flexmodal.heap.keep_freed_memory`), then the warm-up."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _init_local_worker()
    if prepare is not None:
        prepare()


class ProcessPool:
    """A local pool of ``workers`` processes (:mod:`concurrent.futures`).

    Parameters
    ----------
    workers : int
        Worker processes.
    start_method : str, optional
        ``"fork"`` (the default where the platform has it), ``"forkserver"`` or ``"spawn"``.
    """

    def __init__(self, workers: int, start_method: str | None = None) -> None:
        self.start_method = _start_method(start_method)
        self.workers = workers
        self.name = f"process pool ({workers} workers)"
        self._prepare: Callable[[], Any] | None = None
        self._pool = None

    def prepare(self, fn: Callable[[], Any]) -> None:
        """Warm up with ``fn``: here before forking (the workers inherit it), else in each worker.

        Parameters
        ----------
        fn : callable
            A picklable function of no argument.
        """
        self._prepare = fn
        if self.start_method == "fork" and self._pool is None:
            fn()

    def _executor(self):
        from concurrent.futures import ProcessPoolExecutor

        if self._pool is None:
            warm = None if self.start_method == "fork" else self._prepare  # forked: inherited
            self._pool = ProcessPoolExecutor(max_workers=self.workers,
                                             mp_context=multiprocessing.get_context(self.start_method),
                                             initializer=_init_worker, initargs=(warm,))
        return self._pool

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        """Submit every task to the pool and yield ``fn(task)`` in completion order.

        Parameters
        ----------
        fn : callable
            A picklable function (it runs in a worker process).
        tasks : iterable
            Picklable tasks.

        Yields
        ------
        object
            ``fn(task)`` as each finishes.

        Raises
        ------
        WorkerLostError
            A worker process died (killed, out of memory).
        """
        from concurrent.futures import as_completed
        from concurrent.futures.process import BrokenProcessPool

        pool = self._executor()
        futures = [pool.submit(fn, t) for t in tasks]
        for f in as_completed(futures):
            try:
                yield f.result()
            except BrokenProcessPool:
                raise WorkerLostError("a worker process died (killed or out of memory)") from None

    def close(self, interrupted: bool = False) -> None:
        """Shut the pool down: wait for the workers, or with ``interrupted`` cancel and terminate them.

        Parameters
        ----------
        interrupted : bool
            True after Ctrl-C: queued runs are cancelled and the runs in flight dropped (the next
            invocation of the sweep redoes them).
        """
        if self._pool is None:
            return
        if not interrupted:
            self._pool.shutdown(wait=True)
            return
        procs = list(getattr(self._pool, "_processes", {}).values())  # the pool's own worker list
        self._pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:  # the runs in flight are dropped: the next invocation redoes them
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(timeout=5)


def _init_local_worker() -> None:
    """In a local worker process: one BLAS thread, no helper thread for a run's independent work
    (:func:`flexmodal.threads.helper_threads`; the workers fill the cores), and freed memory kept for
    the next run."""
    from ..blas_threads import limit_blas_threads
    from ..heap import keep_freed_memory
    from ..threads import helper_threads

    limit_blas_threads(1)
    helper_threads(1)
    keep_freed_memory()


#: Dask settings of the LocalCluster this module starts (its workers get them through their nanny).
#: A sweep's tasks are whole runs, all the cores run them: the worker's statistical profiler
#: (a thread that takes the GIL every 10 ms to walk the task's stack) only slows them, and the
#: memory and system monitors need not poll 10 and 2 times a second.  Every server's event-loop
#: "tick" (a check for a blocked loop, 50 times a second by default) wakes the worker's loop thread,
#: which then waits for the GIL the run holds: once a second is enough to warn about a blocked loop.
#: Work stealing (the scheduler rebalancing every 100 ms) has nothing to do: with the scheduler's
#: queuing (``worker-saturation``, finite by default) a worker is given a run only when it has a free
#: thread.  Measured with 32 paper runs on 2 workers (sum of the runs' CPU time): 10.66 and 10.13 s
#: with Dask's defaults for these two, 9.95 and 9.62 s without (the pool: 9.74 and 9.32 s).
LOCAL_CLUSTER_CONFIG: dict[str, Any] = {
    "distributed.worker.profile.enabled": False,
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.admin.tick.interval": "1s",
    "distributed.scheduler.work-stealing": False,
}


class Dask:
    """Dask distributed: a LocalCluster (``address=None``) or an existing scheduler.

    Parameters
    ----------
    address : str or None
        Scheduler address (e.g. ``tcp://10.0.0.5:8786``); None starts a LocalCluster.
    workers : int
        Worker processes of the LocalCluster (one thread each).
    processes : bool
        LocalCluster workers as processes (True, as ``--dask local``) or threads in this process.
    start_method : str, optional
        How the LocalCluster's nannies start their worker processes: ``"fork"`` (the default where
        the platform has it), ``"forkserver"`` or ``"spawn"`` (Dask's own default).

    Notes
    -----
    The LocalCluster starts at :meth:`prepare` (or the first :meth:`map_unordered`), not here.
    With ``"fork"`` the warm-up runs in this process first and the workers are forked after it, so
    that they inherit the imported modules and the fast path's compiled code, as the process pool's
    workers do: on the 2-core machine the cluster is up and warm in ~0.25 s instead of ~1.2 s
    (spawned workers import Python, numpy, scipy, distributed and flexmodal again, ~1 s of CPU
    each).  Either way every worker is then limited to one BLAS thread
    (:func:`flexmodal.blas_threads.limit_blas_threads`: a forked worker inherits the libraries the
    parent loaded, so the nanny's environment variables come too late for it) and keeps freed
    memory (:func:`flexmodal.heap.keep_freed_memory`), as a pool worker.
    """

    def __init__(self, address: str | None, workers: int = 2, processes: bool = True,
                 start_method: str | None = None) -> None:
        try:
            from distributed import Client
        except ModuleNotFoundError:
            raise ValueError(DASK_MISSING) from None
        self._cluster = None
        self._client = None
        self._processes = processes
        self._workers = workers
        if address is None:
            self.start_method = _start_method(start_method)
            self.name = f"dask LocalCluster ({workers} {'processes' if processes else 'threads'})"
        else:
            self.start_method = None
            try:
                self._client = Client(address, timeout="10s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise ValueError(f"--dask {address}: cannot reach the scheduler: {exc}") from None
            self.name = f"dask scheduler {address}"
        self._futures: list[Any] = []

    @property
    def forks(self) -> bool:
        """Whether this executor forks the worker processes of its own LocalCluster."""
        return self._processes and self.start_method == "fork"

    def _start(self) -> None:
        """Start the LocalCluster (once); its workers run one BLAS thread and keep freed memory."""
        if self._client is not None:
            return
        import logging

        import dask
        from distributed import Client, LocalCluster

        config = {**LOCAL_CLUSTER_CONFIG, "distributed.worker.multiprocessing-method": self.start_method}
        # silence_logs: no worker chatter on stderr (e.g. warnings for the runs cancelled at Ctrl-C)
        with dask.config.set(config):
            self._cluster = LocalCluster(n_workers=self._workers, threads_per_worker=1,
                                         processes=self._processes, dashboard_address=None,
                                         silence_logs=logging.ERROR)
        self._client = Client(self._cluster)
        if self._processes:
            self._client.run(_init_local_worker)

    def prepare(self, fn: Callable[[], Any]) -> None:
        """Run ``fn()`` where the runs will execute, starting the LocalCluster if it is not up.

        With forked workers (:attr:`forks`) ``fn`` runs here before the cluster starts (the
        workers inherit it); otherwise on every worker of the cluster (``Client.run``).

        Parameters
        ----------
        fn : callable
            A picklable function of no argument; its errors are the function's own business
            (:func:`flexmodal.sweep.run.warm_up` ignores them).
        """
        if self._client is None and self.forks:
            fn()
            self._start()
            return
        self._start()
        self._client.run(fn)

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        """Map ``fn`` over the tasks on the Dask cluster and yield the results in completion order.

        Parameters
        ----------
        fn : callable
            A picklable function (it runs on a Dask worker).
        tasks : iterable
            Picklable tasks.

        Yields
        ------
        object
            ``fn(task)`` as each finishes; a task's exception propagates.
        """
        from distributed import as_completed

        tasks = list(tasks)
        if not tasks:
            return
        self._start()
        self._futures = self._client.map(fn, tasks, pure=False)
        # with_results: each result arrives with its completion event (no gather round trip
        # per run); a task's exception is raised here
        for _future, result in as_completed(self._futures, with_results=True):
            yield result

    def close(self, interrupted: bool = False) -> None:
        """Close the client (and the LocalCluster this executor started).

        Parameters
        ----------
        interrupted : bool
            True after Ctrl-C: the futures still pending are cancelled first.
        """
        if self._client is None:  # a LocalCluster that never started
            return
        if interrupted and self._futures:
            self._client.cancel(self._futures)
        if self._cluster is not None and self._processes:
            # the worker processes of our LocalCluster may log shutdown races at ERROR level (a
            # heartbeat to the scheduler that is closing); they are noise once the sweep is over
            try:
                self._client.run(_quiet_worker_logs)
            except Exception:  # noqa: BLE001 - a worker already gone has nothing to say
                pass
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def _quiet_worker_logs() -> None:
    """In a Dask worker process: log only CRITICAL messages of ``distributed`` from now on."""
    import logging

    logging.getLogger("distributed").setLevel(logging.CRITICAL)


def make_executor(workers: int, dask: str | None = None, processes: bool = True) -> Executor:
    """The executor for ``--workers`` / ``--dask``.

    Raises
    ------
    ValueError
        ``workers`` is not an integer >= 1, or Dask is wanted but not installed.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"--workers must be an integer >= 1, got {workers!r}")
    if dask is not None:
        return Dask(None if dask == "local" else dask, workers=workers, processes=processes)
    return InProcess() if workers == 1 else ProcessPool(workers)
