"""Run a sweep: skip the runs already done, execute the rest, store each row as it finishes.

:func:`run_sweep` is what ``flexmodal sweep`` calls.  It is resumable: a run whose row is in
``DIR/runs/`` is skipped, so re-running an interrupted (Ctrl-C, killed worker, crash) command
does only the missing runs.  A ``KeyboardInterrupt`` (or a pool worker that dies) drops the runs
in flight, rebuilds the table from the rows written so far and returns with ``interrupted`` set
to the number of runs left undone.
"""

from __future__ import annotations

import functools
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from flexmodal.progress import Progress

from .executors import Executor, InProcess, WorkerLostError
from .metrics import REFERENCE_SIGNALS
from .run import Task, run_task, warm_up
from .spec import SweepSpec, run_key
from .store import SweepStore, columns_for

__all__ = ["SweepOutcome", "run_sweep"]

#: Least time between two rebuilds of runs.csv while runs finish, s (it is always rebuilt at the end).
CSV_INTERVAL = 2.0


@dataclass
class SweepOutcome:
    """What a sweep invocation did.

    Attributes
    ----------
    done : int
        Runs executed (and written) by this invocation.
    skipped : int
        Runs found done and not run again.
    failed : int
        Runs of this invocation whose status is not ``ok``.
    interrupted : int
        Runs not finished because of an interruption (0 if none).
    rows : list of dict
        Every stored row of the spec's runs, in spec order.
    executor : str
    reason : str
        Why runs were left undone (``"interrupted"``, or a worker that died), empty if none.
    """

    done: int = 0
    skipped: int = 0
    failed: int = 0
    interrupted: int = 0
    rows: list[dict[str, Any]] = field(default_factory=list)
    executor: str = ""
    reason: str = ""

    def to_json(self) -> dict[str, Any]:
        """``{"done", "skipped", "failed", "runs"}`` (and ``"interrupted"`` if any)."""
        out: dict[str, Any] = {"done": self.done, "skipped": self.skipped, "failed": self.failed}
        if self.interrupted:
            out["interrupted"] = self.interrupted
        out["runs"] = self.rows
        return out


def _reference(spec: SweepSpec, store: SweepStore) -> dict[str, np.ndarray] | None:
    """The reference run's signals (simulated once, kept in DIR/reference/)."""
    ref = spec.reference_dict()
    if ref is None:
        return None
    from flexmodal.results import load_result
    from flexmodal.simulate import simulate

    from .apply import build_scenario

    path = store.reference_path(run_key(ref))
    if path.exists():
        result = load_result(path)
    else:
        result = simulate(build_scenario(ref, f"{spec.origin}: 'sweep.reference'"))
        if result.status != "ok":
            raise ValueError(f"{spec.origin}: the reference run did not finish: {result.meta.get('message')}")
        tmp = path.with_name(f".{path.stem}.tmp.npz")
        result.save(tmp)
        tmp.replace(path)
    return {k: result.signals[k] for k in REFERENCE_SIGNALS}


def _fast_notice(backend: str) -> None:
    """One line on stderr if the fast backend is asked for but cannot run here (runs fall back)."""
    if backend != "fast":
        return
    from flexmodal.fast.api import fast_path_available

    reason = fast_path_available()
    if reason is not None:
        print(f"flexmodal sweep: backend 'fast' not available ({reason}); the runs use numpy "
              "(the table's backend column says which ran)", file=sys.stderr)


def run_sweep(spec: SweepSpec, out: str | Path, executor: Executor | None = None, *,
              keep_results: bool = False, quiet: bool = True) -> SweepOutcome:
    """Run the runs of ``spec`` that are not done yet.

    Parameters
    ----------
    spec : SweepSpec
    out : str or Path
        The results folder (:mod:`flexmodal.sweep.store`).
    executor : Executor, optional
        Where runs execute (default :class:`~flexmodal.sweep.executors.InProcess`); closed here.
    keep_results : bool
        Save each run's full results to ``DIR/results/<key>.npz``.
    quiet : bool
        No progress lines (they are also off when stderr is not a terminal).

    Returns
    -------
    SweepOutcome
    """
    executor = executor if executor is not None else InProcess()
    try:
        runs = spec.runs()
        store = SweepStore(out)
        done = store.done([r.key for r in runs], spec.metrics)
        rows: dict[str, dict[str, Any]] = dict(done)
        outcome = SweepOutcome(skipped=len(done), executor=executor.name)
        pending = [r for r in runs if r.key not in done]
        columns = columns_for(spec.axes, spec.metrics)
        info = {"origin": spec.origin, "scenario": spec.scenario, "fixed": spec.fixed,
                "axes": list(spec.axes), "metrics": list(spec.metrics), "reference": spec.reference,
                "backend": spec.backend, "n_runs": len(runs)}

        def table() -> None:
            store.write_table([rows[r.key] for r in runs if r.key in rows], columns, info)

        reference = _reference(spec, store) if pending else None
        tasks = [Task(r.key, r.values, r.scenario, spec.metrics,
                      str(store.results_path(r.key)) if keep_results else None, reference, spec.backend)
                 for r in pending]
        if tasks:
            _fast_notice(spec.backend)
            executor.prepare(functools.partial(warm_up, spec.backend))
        last_table = time.monotonic()
        interrupted = False
        with Progress(len(tasks), "sweep", quiet=quiet) as progress:
            try:
                for row in executor.map_unordered(run_task, tasks):
                    store.write_row(row)
                    rows[row["run"]] = row
                    outcome.done += 1
                    outcome.failed += row["status"] != "ok"
                    progress.step(f"{row['status']} {row['run']}")
                    if time.monotonic() - last_table >= CSV_INTERVAL:
                        table()
                        last_table = time.monotonic()
            except (KeyboardInterrupt, WorkerLostError) as exc:
                interrupted = True
                outcome.interrupted = len(tasks) - outcome.done
                outcome.reason = str(exc) if isinstance(exc, WorkerLostError) else "interrupted"
        executor.close(interrupted=interrupted)
        table()
        outcome.rows = [rows[r.key] for r in runs if r.key in rows]
        return outcome
    except BaseException:
        executor.close(interrupted=True)
        raise
