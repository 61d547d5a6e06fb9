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

import datetime
import os
import socket
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Task", "run_task", "versions", "row_is_complete", "STATUSES"]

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
    """

    key: str
    values: dict[str, Any]
    scenario: dict[str, Any]
    metrics: tuple[str, ...]
    results_path: str | None = None
    reference: dict[str, np.ndarray] | None = field(default=None, repr=False)


def versions() -> dict[str, str]:
    """Versions of flexmodal, numpy and scipy, as row columns."""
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

    start = time.perf_counter()
    metrics: dict[str, float | None] = dict.fromkeys(task.metrics)
    try:
        sc = build_scenario(task.scenario, f"run {task.key}")
        result = simulate(sc)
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
            "run_wall_time_s": time.perf_counter() - start,
            "finished_at": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "host": f"{socket.gethostname()}:{os.getpid()}", **versions()}


def _save_atomic(result, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
    result.save(tmp)
    os.replace(tmp, path)


def row_is_complete(row: Mapping[str, Any], metrics: tuple[str, ...]) -> bool:
    """Whether a stored row holds every requested metric column (else the run is redone)."""
    return "status" in row and all(m in row for m in metrics)
