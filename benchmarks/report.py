"""Markdown summary of a saved ``flexmodal bench`` report (for ``docs/performance.md``).

``python -m flexmodal.benchmarks.report [FILE]`` prints the machine line, the command and the table of
``FILE`` (default ``benchmarks/results/latest.json``).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .runner import DEFAULT_OUT, format_table

__all__ = ["machine_line", "markdown", "main"]


def machine_line(machine: dict[str, Any]) -> str:
    """One line naming the machine and software of a report."""
    git = machine.get("git") or {}
    commit = str(git.get("commit") or "unknown")[:10] + (" (dirty)" if git.get("dirty") else "")
    return (f"{machine['cpu_model']}, {machine['nproc']} cores, {machine['platform']}; "
            f"python {machine['python']}, numpy {machine['numpy']}, scipy {machine['scipy']}; "
            f"{machine['date']}; commit {commit}")


def markdown(report: dict[str, Any]) -> str:
    """Machine line, command and the case table of a report, as markdown."""
    load = (f"Load average (1, 5, 15 min) at start {report.get('load_average_before')}, at end "
            f"{report['machine'].get('load_average')} (other sessions share the 2 cores).")
    return "\n".join([f"Machine: {machine_line(report['machine'])}.", "", load, "",
                      f"Command: `{report['command']}`{' (quick)' if report.get('quick') else ''}.", "",
                      format_table(report["cases"])])


def main(argv: Sequence[str] | None = None) -> int:
    """Print :func:`markdown` of the report file given as the only argument (or the default).

    Returns 0, or 2 (a one-line message on stderr) if the file cannot be read or is not a report.
    """
    import argparse

    parser = argparse.ArgumentParser(prog="python -m flexmodal.benchmarks.report",
                                     description="Markdown table of a saved flexmodal bench report.")
    parser.add_argument("file", nargs="?", default=str(DEFAULT_OUT),
                        help=f"a report written by flexmodal bench (default {DEFAULT_OUT})")
    args = parser.parse_args(argv)
    path = Path(args.file)
    try:
        report = json.loads(path.read_text())
        text = markdown(report)
    except OSError as exc:
        print(f"report: cannot read FILE {path}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except (ValueError, KeyError, TypeError) as exc:
        print(f"report: FILE {path} is not a flexmodal bench report (JSON with 'machine', 'command' and "
              f"'cases'): {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    print(text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
