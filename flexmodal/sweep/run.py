"""One run of a sweep: scenario dict -> simulation -> a row (never raises).

:func:`run_task` is what every executor calls, in this process, a pool worker or a Dask
worker.  Everything it needs travels in the picklable :class:`Task`; everything it returns is
a plain dict (one row of ``runs.csv``).  A run that fails becomes a row whose ``status`` says
how:

``ok``
    The horizon was reached.
``barrier``
    A barrier stopped the run (or the initial state violates a bound); the metrics are those of
    the samples up to the stop.
``non-finite``
    A signal became NaN/inf, or the integrator failed.
``diverged``
    The beam deflection reached ``solver.divergence_limit * L`` (:mod:`flexmodal.divergence`).
``error``
    The parameters were rejected (e.g. ``beam.EI = -1``) or the run raised; ``message`` says why.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime
import functools
import io
import os
import socket
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Task", "run_task", "versions", "row_is_complete", "warm_up", "STATUSES"]

#: The values of a row's ``status`` column, in the order of the module docstring.
STATUSES = ("ok", "barrier", "non-finite", "diverged", "error")
_STATUS = {"ok": "ok", "barrier_violated": "barrier", "non_finite": "non-finite", "diverged": "diverged"}


@dataclass(frozen=True)
class Task:
    """Everything one run needs.

    Attributes
    ----------
    key : str
        The run key (hash of the resolved parameters).
    values : dict
        Axis path -> value of this run (the row's parameter columns).
    scenario : dict
        The resolved scenario-file dict.
    metrics : tuple of str
        Metric names (:data:`flexmodal.sweep.metrics.METRICS`).
    results_path : str or None
        Where to save the full results (``.npz``), if kept.
    reference : dict or None
        Signals of the reference run, for ``reference.*`` metrics.
    backend : str
        ``"numpy"`` or ``"fast"`` (:func:`flexmodal.simulate.simulate`).
    """

    key: str
    values: dict[str, Any]
    scenario: dict[str, Any]
    metrics: tuple[str, ...]
    results_path: str | None = None
    reference: dict[str, np.ndarray] | None = field(default=None, repr=False)
    backend: str = "numpy"


@functools.cache
def versions() -> dict[str, str]:
    """Versions of flexmodal, numpy and scipy, as row columns (looked up once per process)."""
    import scipy

    from flexmodal import __version__

    return {"version.flexmodal": __version__, "version.numpy": np.__version__,
            "version.scipy": scipy.__version__}


def run_task(task: Task) -> dict[str, Any]:
    """Run one task and return its row (exceptions become ``status = "error"`` rows).

    A ``KeyboardInterrupt`` (also one the integrator caught, a result with status ``interrupted``)
    propagates: the run is not done, and the driver stops the sweep.
    """
    from flexmodal.closedloop import BarrierViolationError
    from flexmodal.simulate import simulate
    from flexmodal.summary import summarize

    from .apply import build_scenario

    start, cpu_start = time.perf_counter(), time.process_time()
    metrics: dict[str, float | None] = dict.fromkeys(task.metrics)
    backend = task.backend
    try:
        sc = build_scenario(task.scenario, f"run {task.key}")
        if task.backend == "numpy":
            result = simulate(sc)
        else:
            # the fast path's fallback notice would print once per run; the backend column says it
            with contextlib.redirect_stderr(io.StringIO()):
                result = simulate(sc, backend=task.backend)
        backend = result.meta.get("backend", task.backend)
        if result.status == "interrupted":
            # Ctrl-C inside the integrator: flexmodal.integrate keeps the samples and returns (for
            # ``flexmodal simulate``); in a sweep the run is not done, and the sweep must stop
            raise KeyboardInterrupt(result.meta.get("message") or "interrupted")
        summary = summarize(result)
        from .metrics import compute_metrics

        metrics = compute_metrics(task.metrics, result, summary, task.reference)
        status, message = _STATUS.get(result.status, "error"), result.meta.get("message") or ""
        if task.results_path is not None:
            _save_atomic(result, Path(task.results_path))
    except BarrierViolationError as exc:
        status, message = "barrier", str(exc)
    except FloatingPointError as exc:
        status, message = "non-finite", str(exc)
    except Exception as exc:  # noqa: BLE001 - a run never aborts the sweep; the row says why
        status, message = "error", (str(exc) or type(exc).__name__).splitlines()[0]
    if status == "ok":
        message = ""
    return {"run": task.key, **task.values, **metrics, "status": status, "message": message,
            "backend": backend, "run_wall_time_s": time.perf_counter() - start,
            "run_cpu_time_s": time.process_time() - cpu_start,
            "finished_at": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "host": _host(), **versions()}


def _host() -> str:
    return f"{_hostname()}:{os.getpid()}"  # the pid is read per call: a forked worker has its own


@functools.cache
def _hostname() -> str:
    return socket.gethostname()


def warm_up(backend: str = "numpy") -> None:
    """Load what a run needs (modules, the fast path's compiled code) with one short run.

    Executors call it once where the runs execute (a Dask worker; the parent of a forked pool,
    whose workers inherit it), so that the first runs do not pay the imports and, for
    ``backend="fast"``, numba's load of the compiled kernels from its cache (about a second).
    Errors are ignored: the runs themselves report them as rows.
    """
    from flexmodal.scenario import BUILTIN_SCENARIOS
    from flexmodal.simulate import simulate
    from flexmodal.summary import summarize

    from . import metrics  # noqa: F401 - imported for its cost, like the modules above

    try:
        sc = dataclasses.replace(BUILTIN_SCENARIOS["paper"](), t_final=0.05)
        with contextlib.redirect_stderr(io.StringIO()):
            summarize(simulate(sc, backend=backend))
    except Exception:  # noqa: BLE001 - a warm-up only saves time; the runs report errors
        pass


def _save_atomic(result, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
    result.save(tmp)
    os.replace(tmp, path)


def row_is_complete(row: Mapping[str, Any], metrics: tuple[str, ...]) -> bool:
    """Whether a stored row holds every requested metric column (else the run is redone)."""
    return "status" in row and all(m in row for m in metrics)
