"""The results folder of a sweep: one JSON file per finished run, a CSV table and its sidecar.

Layout of ``DIR``:

``runs/<key>.json``
    One row per finished run, written atomically (temporary file + rename) as soon as the run
    finishes; a run whose file exists (with every requested metric) is done and is skipped.
``runs.csv``
    Every row of the spec's runs, one per line, columns named by their paths; rebuilt
    atomically from the rows as runs finish (at most every ``csv_interval`` seconds) and at
    the end.  ``pandas.read_csv`` reads it as is; empty cells are missing values (NaN).
``runs.json``
    The sidecar: each column's name, kind (key, axis, metric, status, info) and unit, and
    the spec (base scenario, fixed overrides, axes, metrics).
``results/<key>.npz``
    With ``--keep-results``: each run's full results (:func:`flexmodal.results.load_result`).
``reference/<key>.npz``
    The reference run of the ``reference.*`` metrics.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .apply import key_spec
from .metrics import METRICS
from .run import row_is_complete

__all__ = ["SweepStore", "columns_for", "axis_unit", "INFO_COLUMNS"]

#: Columns after the axes and metrics, with their units.
INFO_COLUMNS: dict[str, tuple[str, str]] = {
    "status": ("", "ok, barrier, non-finite, diverged or error"),
    "message": ("", "why the run stopped or failed (empty when ok)"),
    "backend": ("", "the simulation backend that ran it (numpy, or fast: the compiled path)"),
    "run_wall_time_s": ("s", "wall time of the whole run in its worker (build, simulate, metrics)"),
    "run_cpu_time_s": ("s", "CPU time of the worker process during the run (all its threads)"),
    "finished_at": ("", "UTC time the run finished (ISO 8601)"),
    "host": ("", "host:pid of the worker that ran it"),
    "version.flexmodal": ("", "flexmodal version of the worker"),
    "version.numpy": ("", "numpy version of the worker"),
    "version.scipy": ("", "scipy version of the worker"),
}


def axis_unit(path: str) -> str:
    """The unit of a scenario path, from the scenario format's documentation (``"1"`` if none)."""
    spec = key_spec(path)
    if spec.kind == "string":
        return ""
    head = spec.doc.split(",")[0].strip()
    if head and len(head) <= 8 and not head.startswith('"'):
        return head
    return "1"


def columns_for(axes: Sequence[str], metrics: Sequence[str]) -> list[dict[str, str]]:
    """The column descriptions of a sweep's table (the sidecar's ``columns``)."""
    cols = [{"name": "run", "kind": "key", "unit": "",
             "description": "run key: hash of the resolved parameters"}]
    for a in axes:
        cols.append({"name": a, "kind": "axis", "unit": axis_unit(a), "description": key_spec(a).doc})
    cols += [{"name": m, "kind": "metric", "unit": METRICS[m], "description": f"metric {m}"} for m in metrics]
    cols += [{"name": n, "kind": "status" if n == "status" else "info", "unit": u, "description": d}
             for n, (u, d) in INFO_COLUMNS.items()]
    return cols


class SweepStore:
    """Read and write the results folder of one sweep.

    Parameters
    ----------
    root : Path
        The folder (created if missing).
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.runs_dir = self.root / "runs"
        try:
            self.runs_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"--out {root}: cannot create the folder: {exc.strerror or exc}") from None

    def results_path(self, key: str) -> Path:
        """Where ``--keep-results`` saves a run's results."""
        return self.root / "results" / f"{key}.npz"

    def reference_path(self, key: str) -> Path:
        """Where the reference run's results are kept."""
        return self.root / "reference" / f"{key}.npz"

    def done(self, keys: Iterable[str], metrics: Sequence[str]) -> dict[str, dict[str, Any]]:
        """The stored rows among ``keys`` that hold every metric (unreadable files count as not done)."""
        out = {}
        for key in keys:
            path = self.runs_dir / f"{key}.json"
            try:
                row = json.loads(path.read_text())
            except (OSError, ValueError):
                continue
            if isinstance(row, dict) and row.get("run") == key and row_is_complete(row, tuple(metrics)):
                out[key] = row
        return out

    def write_row(self, row: Mapping[str, Any]) -> Path:
        """Write one run's row atomically to ``runs/<key>.json``."""
        path = self.runs_dir / f"{row['run']}.json"
        _write_atomic(path, json.dumps(_jsonable(row), indent=1, allow_nan=False) + "\n")
        return path

    def write_table(self, rows: Sequence[Mapping[str, Any]], columns: Sequence[dict[str, str]],
                    spec: Mapping[str, Any]) -> None:
        """Rebuild ``runs.csv`` and ``runs.json`` atomically from ``rows`` (in the given order)."""
        names = [c["name"] for c in columns]
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(names)
        for row in rows:
            w.writerow([_cell(row.get(n)) for n in names])
        _write_atomic(self.root / "runs.csv", buf.getvalue())
        side = {"format": "flexmodal sweep results 1", "table": "runs.csv", "columns": list(columns),
                "n_rows": len(rows), "spec": dict(spec)}
        _write_atomic(self.root / "runs.json", json.dumps(side, indent=1, allow_nan=False) + "\n")


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else repr(v)
    if isinstance(v, list | tuple | dict):
        return json.dumps(v)
    return str(v)


def _jsonable(row: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()}


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
