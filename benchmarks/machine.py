"""Where benchmark numbers came from: platform, CPU model, core count, versions, date, commit."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import subprocess
from pathlib import Path

__all__ = ["machine_info", "cpu_model", "git_commit", "load_average", "REPO_ROOT"]

#: The repository (or worktree) this package lives in.
REPO_ROOT = Path(__file__).resolve().parents[1]


def cpu_model(cpuinfo: str | Path = "/proc/cpuinfo") -> str:
    """The CPU model name from ``/proc/cpuinfo`` (``platform.processor()`` if not readable).

    Parameters
    ----------
    cpuinfo : str or Path, optional
        The file to read (for tests).

    Returns
    -------
    str
    """
    try:
        text = Path(cpuinfo).read_text()
    except OSError:
        return platform.processor() or "unknown"
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() in ("model name", "Processor", "cpu model"):
            return value.strip()
    return platform.processor() or "unknown"


def git_commit(root: Path = REPO_ROOT) -> dict[str, object]:
    """Commit hash, branch and whether tracked files (except ``benchmarks/results``) have uncommitted
    changes (None values if not a git checkout)."""
    def git(*args: str) -> str | None:
        try:
            out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                                 timeout=10, check=True)
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip()

    # results files are written by the benchmark itself: they do not make the code "dirty"
    status = git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)benchmarks/results")
    return {"commit": git("rev-parse", "HEAD"), "branch": git("rev-parse", "--abbrev-ref", "HEAD"),
            "dirty": None if status is None else bool(status)}


def machine_info() -> dict[str, object]:
    """Machine and software description stored next to the benchmark results.

    Returns
    -------
    dict
        ``platform``, ``cpu_model``, ``nproc``, ``python``, ``numpy``, ``scipy``, ``date`` (UTC,
        ISO 8601), ``git`` (commit, branch, dirty) and ``load_average`` (when the info was taken).
    """
    import numpy
    import scipy

    from flexmodal.threads import usable_cpus

    nproc = usable_cpus()
    return {
        "platform": platform.platform(),
        "cpu_model": cpu_model(),
        "nproc": nproc,
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "git": git_commit(),
        "load_average": load_average(),
    }


def load_average() -> list[float] | None:
    """1, 5 and 15 minute load averages (other work on the machine skews timings), or None."""
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except (AttributeError, OSError):
        return None
