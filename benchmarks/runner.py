"""Run benchmark cases, compare them, check targets, and write the report.

A *record* is the JSON object of one case: ``case``, ``description``, ``wall_time_s_min``,
``wall_time_s_median``, ``repeats``, the extras of the case (``nfev``, ``theta_error``,
``w_tip_error``, ``peak_rss_mb``, ...), and where the case has a target ``target``,
``meets_target`` and ``checks`` (one entry per condition).  Skipped cases have
``skipped: true``, a ``reason`` and ``None`` timings.
"""

from __future__ import annotations

import cProfile
import io
import json
import pstats
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .cases import Case, Context, SkipCase
from .machine import REPO_ROOT, machine_info
from .stats import format_time, summarize

__all__ = ["run_case", "run_cases", "compare", "check_targets", "build_report", "write_report",
           "format_table", "profile_case", "total_steps", "DEFAULT_OUT", "SCHEMA"]

#: Default file of ``flexmodal bench --out``.
DEFAULT_OUT = REPO_ROOT / "benchmarks" / "results" / "latest.json"
#: Identifier of the report layout.
SCHEMA = "flexmodal-bench/1"


def _key(name: str) -> str:
    return name.replace("-", "_")


def run_case(case: Case, ctx: Context, repeats: int,
             step: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run ``repeats`` repeats of one case and summarise them into a record.

    Parameters
    ----------
    case : Case
    ctx : Context
        Shared state (reference solution).
    repeats : int
        Number of repeats, >= 1.
    step : callable, optional
        Called with a message after each repeat (progress).

    Returns
    -------
    dict
        The record (see the module docstring).  The extras are those of the last repeat,
        except ``*_time_s`` extras, which become ``<key>_median``.
    """
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    runs: list[dict[str, Any]] = []
    record: dict[str, Any] = {"case": case.name, "description": case.description}
    try:
        for i in range(repeats):
            runs.append(case.run(ctx))
            if step is not None:
                step(f"{case.name} {i + 1}/{repeats}")
    except SkipCase as exc:
        if step is not None:
            for _ in range(repeats - len(runs)):
                step(f"{case.name} skipped")
        record.update({"wall_time_s_min": None, "wall_time_s_median": None, "repeats": 0, "skipped": True,
                       "reason": str(exc)})
        return _with_target(case, record)
    record.update(summarize([r["wall_time_s"] for r in runs]))
    record["wall_times_s"] = [r["wall_time_s"] for r in runs]
    if "n_runs" in runs[-1]:  # a sweep case: its throughput at the median wall time
        record["runs_per_s_median"] = runs[-1]["n_runs"] / record["wall_time_s_median"]
    for key, value in runs[-1].items():
        if key == "wall_time_s":
            continue
        if key.endswith("_time_s"):
            record[f"{key}_median"] = summarize([r[key] for r in runs])["wall_time_s_median"]
        else:
            record[key] = value
    return _with_target(case, record)


def _with_target(case: Case, record: dict[str, Any]) -> dict[str, Any]:
    if case.target is not None:
        record["target"] = case.target
    return record


def compare(records: list[dict[str, Any]], cases: Sequence[Case]) -> None:
    """Add ``speedup_vs_<other>`` and error ratios to records whose case has ``compare_to`` (in place).

    The speedup is the ratio of median wall times (other / this); the error ratios are this
    case's error over the other's.  Nothing is added if the other case did not run.
    """
    by_name = {r["case"]: r for r in records}
    for case in cases:
        rec, other = by_name.get(case.name), by_name.get(case.compare_to or "")
        if rec is None or other is None or rec.get("skipped") or other.get("skipped"):
            continue
        k = _key(other["case"])
        if rec["wall_time_s_median"] and other["wall_time_s_median"] is not None:
            rec[f"speedup_vs_{k}"] = other["wall_time_s_median"] / rec["wall_time_s_median"]
        for err in ("theta_error", "w_tip_error"):
            a, b = rec.get(err), other.get(err)
            if a is not None and b:
                rec[f"{err}_ratio_vs_{k}"] = a / b


def check_targets(records: list[dict[str, Any]], cases: Sequence[Case]) -> None:
    """Set ``checks`` and ``meets_target`` (True, False or None: unmeasurable) on target cases."""
    by_case = {c.name: c for c in cases}
    for rec in records:
        case = by_case.get(rec["case"])
        if case is None or not case.limits:
            continue
        if rec.get("skipped"):
            rec["meets_target"] = None
            continue
        checks = [lim.check(rec) for lim in case.limits]
        rec["checks"] = checks
        oks = [c["ok"] for c in checks]
        rec["meets_target"] = False if False in oks else (None if None in oks else True)


def run_cases(cases: Sequence[Case], *, quick: bool = False, ctx: Context | None = None,
              progress: Any = None) -> list[dict[str, Any]]:
    """Run cases in order (the reference first if any case needs it), then compare and check targets.

    Parameters
    ----------
    cases : sequence of Case
    quick : bool
        Use each case's ``quick_repeats``.
    ctx : Context, optional
        Shared state; a new one by default.
    progress : flexmodal.progress.Progress, optional
        Stepped once for the reference and once per repeat (see :func:`total_steps`).

    Returns
    -------
    list of dict
        The records: the reference (if computed) first, then one per case.
    """
    ctx = ctx if ctx is not None else Context()
    step = progress.step if progress is not None else None
    records: list[dict[str, Any]] = []
    if any(c.needs_reference for c in cases):
        ctx.reference()
        if step is not None:
            step("reference")
    for case in cases:
        records.append(run_case(case, ctx, max(1, case.repeats_for(quick)), step))
    compare(records, cases)
    check_targets(records, cases)
    if ctx.reference_record is not None:
        records.insert(0, ctx.reference_record)
    return records


def total_steps(cases: Sequence[Case], quick: bool) -> int:
    """Progress steps of :func:`run_cases`: one per repeat, plus one for the reference."""
    return sum(max(1, c.repeats_for(quick)) for c in cases) + any(c.needs_reference for c in cases)


def build_report(records: list[dict[str, Any]], *, quick: bool, command: str,
                 machine: dict[str, Any] | None = None,
                 load_before: list[float] | None = None) -> dict[str, Any]:
    """The saved report: schema, command, quick flag, machine info (load average at the end and
    ``load_before`` at the start of the run), reference provenance and the records."""
    ref = next((r for r in records if r.get("role") == "reference"), None)
    return {"schema": SCHEMA, "command": command, "quick": quick,
            "machine": machine if machine is not None else machine_info(),
            "load_average_before": load_before, "reference": ref, "cases": records}


def write_report(report: dict[str, Any], path: str | Path) -> Path:
    """Write the report as JSON (creating the folder); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=2, allow_nan=False) + "\n")
    return path


def _fmt_err(v: Any) -> str:
    return "-" if v is None else f"{v:.1e}"


def format_table(records: list[dict[str, Any]]) -> str:
    """Markdown table of the records (case, min, median, repeats, nfev, errors, RSS, target, met)."""
    head = ("| case | min | median | repeats | nfev | theta error (rad) | w(L) error (m) | peak RSS (MB) "
            "| target | met |")
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]
    for r in records:
        met = r.get("meets_target")
        if "target" not in r:
            met_s = "-"
        elif r.get("skipped"):
            met_s = "skipped"
        else:
            met_s = {True: "yes", False: "**no**", None: "?"}[met]
            failed = [c["quantity"] for c in r.get("checks", []) if c["ok"] is False]
            if failed:
                met_s += " (" + ", ".join(failed) + ")"
        rss = r.get("peak_rss_mb")
        target = r.get("target", "")
        if r.get("skipped"):
            target = f"{target} (skipped: {r['reason']})"
        lines.append(f"| {r['case']} | {format_time(r['wall_time_s_min'])} "
                     f"| {format_time(r['wall_time_s_median'])} "
                     f"| {r['repeats']} | {r.get('nfev', '-')} | {_fmt_err(r.get('theta_error'))} "
                     f"| {_fmt_err(r.get('w_tip_error'))} | {'-' if rss is None else f'{rss:.0f}'} "
                     f"| {target} | {met_s} |")
    return "\n".join(lines)


def profile_case(case: Case, ctx: Context | None = None, limit: int = 25, sort: str = "tottime") -> str:
    """cProfile one repeat of a case (after computing the reference, untimed); the top ``limit`` lines."""
    ctx = ctx if ctx is not None else Context()
    if case.needs_reference:
        ctx.reference()
    prof = cProfile.Profile()
    prof.enable()
    case.run(ctx)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).strip_dirs().sort_stats(sort).print_stats(limit)
    return buf.getvalue()
