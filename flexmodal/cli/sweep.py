"""``flexmodal sweep``: run a sweep spec (resumable), or plot its results.

* ``flexmodal sweep SPEC.toml --out DIR [--workers N] [--dask local|ADDRESS] [--backend numpy|fast]
  [--json]`` runs the runs of the spec that ``DIR`` does not hold yet and writes ``DIR/runs.csv``
  (+ ``runs.json``).  ``--backend`` overrides the spec's ``backend`` (default numpy).
  ``SPEC`` is a file, or the name of a shipped spec (``convergence``, ``gain-tuning``, ...).
* ``flexmodal sweep plot DIR --x AXIS --y METRIC [--hue AXIS] [--heatmap]`` draws the table.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from pathlib import Path

from ._common import print_json

HELP = "run many scenarios from a sweep spec (resumable; processes or Dask), or plot a sweep's results"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", metavar="SPEC|plot",
                        help="sweep spec TOML file or shipped spec name; or 'plot' to draw a sweep's results")
    parser.add_argument("dir", metavar="DIR", nargs="?", default=None,
                        help="(plot) the sweep's results folder")
    g = parser.add_argument_group("running a sweep")
    g.add_argument("--out", metavar="DIR", default=None,
                   help="results folder (runs there already are skipped); for plot: the PNG file")
    g.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes (default: the number of CPUs; 1 runs in this process)")
    g.add_argument("--dask", metavar="local|ADDRESS", default=None,
                   help="run on Dask: a LocalCluster of --workers processes, or an existing scheduler")
    g.add_argument("--backend", choices=("numpy", "fast"), default=None,
                   help="numpy, or the compiled path (default: the spec's 'backend', else numpy)")
    g.add_argument("--keep-results", action="store_true",
                   help="save each run's results to DIR/results/KEY.npz")
    g.add_argument("--json", action="store_true", help='print {"done", "skipped", "failed", "runs"} as JSON')
    g.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p = parser.add_argument_group("plot")
    p.add_argument("--x", metavar="AXIS", help="column on the x axis")
    p.add_argument("--y", metavar="METRIC", help="metric to plot (the colour of a heatmap)")
    p.add_argument("--hue", metavar="AXIS", default=None, help="one line per value of this column")
    p.add_argument("--heatmap", action="store_true", help="heatmap of METRIC over --x and --hue")
    p.add_argument("--where", metavar="PATH=VALUE", action="append", default=[],
                   help="keep only rows with this value (repeatable), to fix the other axes")
    p.add_argument("--logx", action="store_true", help="logarithmic x axis")
    p.add_argument("--logy", action="store_true", help="logarithmic y axis")


def run(args: argparse.Namespace) -> int:
    if args.spec == "plot":
        return _plot(args)
    if args.dir is not None:
        raise ValueError(f"unexpected argument {args.dir!r} (a sweep takes one SPEC; use --out DIR)")
    return _run(args)


def _run(args: argparse.Namespace) -> int:
    from flexmodal.sweep import load_spec, run_sweep, shipped_spec
    from flexmodal.sweep.executors import make_executor

    plot_only = [opt for opt, v in (("--x", args.x), ("--y", args.y), ("--hue", args.hue),
                                    ("--heatmap", args.heatmap), ("--where", args.where),
                                    ("--logx", args.logx), ("--logy", args.logy)) if v]
    if plot_only:
        raise ValueError(f"{plot_only[0]} is an option of 'flexmodal sweep plot DIR', not of a sweep run")
    if args.out is None:
        raise ValueError("--out DIR is required: the folder of the results (re-runs resume there)")
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise ValueError(f"--workers must be an integer >= 1, got {workers}")
    path = Path(args.spec)
    spec = load_spec(path if path.exists() or path.suffix == ".toml" else shipped_spec(args.spec))
    if args.backend is not None:
        spec = dataclasses.replace(spec, backend=args.backend)
    n = len(spec.runs())  # validates the axes before any worker starts
    executor = make_executor(workers, args.dask)
    outcome = run_sweep(spec, args.out, executor, keep_results=args.keep_results,
                        quiet=args.quiet or args.json)
    if args.json:
        print_json(_json_safe(outcome.to_json()))
    else:
        print(f"sweep {spec.origin}: {n} runs: {outcome.done} run now ({outcome.failed} failed), "
              f"{outcome.skipped} skipped (already done)"
              + (f", {outcome.interrupted} not run (interrupted)" if outcome.interrupted else "")
              + f"; {outcome.executor}, backend {spec.backend}")
        print(f"table: {Path(args.out) / 'runs.csv'} (columns described in {Path(args.out) / 'runs.json'})")
    if outcome.interrupted:
        print(f"{outcome.reason}: {outcome.interrupted} runs not done; re-run the same command to do them",
              file=sys.stderr)
        return 130 if outcome.reason == "interrupted" else 1
    return 0


def _json_safe(obj):
    import math

    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_json_safe(v) for v in obj]
    return obj


def _plot(args: argparse.Namespace) -> int:
    from flexmodal.sweep.plot import plot_sweep

    if args.dir is None:
        raise ValueError("sweep plot needs the results folder: flexmodal sweep plot DIR --x AXIS --y METRIC")
    run_only = [opt for opt, v in (("--workers", args.workers), ("--dask", args.dask),
                                   ("--backend", args.backend), ("--keep-results", args.keep_results),
                                   ("--json", args.json)) if v]
    if run_only:
        raise ValueError(f"{run_only[0]} is an option of a sweep run, not of 'sweep plot'")
    if not args.x or not args.y:
        raise ValueError("sweep plot needs --x AXIS and --y METRIC")
    path = plot_sweep(args.dir, x=args.x, y=args.y, hue=args.hue, heatmap=args.heatmap, where=args.where,
                      out=args.out, logx=args.logx, logy=args.logy)
    print(f"written: {path}")
    return 0
