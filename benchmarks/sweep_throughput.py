"""Sweep throughput: the 20 s paper scenario at N = 8, many runs, on each executor and backend.

Run ``python -m flexmodal.benchmarks.sweep_throughput [--repeats R] [--rate-runs M] [--spawn] [--out FILE]``
(not a test: timings depend on the machine and its load).  The runs are the paper scenario with
EI drawn in [1.95, 2.05] N m^2 (seeded, so that the runs are distinct and cost about the same as
the paper run).  Two parts:

``scaling`` (issue 13)
    32 runs on the numpy backend with ``--workers 1`` (in this process), ``--workers 2`` (a
    process pool) and ``--dask local`` (a LocalCluster of 2 worker processes).  Targets:
    ``--workers 2`` at least 1.7x faster than ``--workers 1``; Dask within 20 % of the pool.
``rate`` (issue 14)
    ``M`` runs (default 128) on the fast backend (the compiled path) with 1 and 2 workers (and
    Dask); runs per second.  The numpy backend's runs per second come from the scaling part.
    Target: at least 50 runs/s on 2 workers.

Each case runs the whole sweep into a fresh folder, ``repeats`` times, the cases taking turns in
every round (so that a slow stretch of the shared machine, which lasts minutes, falls on all of them;
``ratios[...]["per_round"]`` gives the ratios within each round), and keeps the best of

* ``start_s``: making the executor (the pool is forked at its first run; a LocalCluster starts
  in its ``prepare``, so its start is in ``warm_s``);
* ``warm_s``: the executor's warm-up (:func:`flexmodal.sweep.run.warm_up` where the runs will
  execute: in this process before the pool or the LocalCluster forks its workers, on every
  worker of a spawned cluster; in this process for ``--workers 1``, whose executor leaves it to
  the first run), with the LocalCluster's start;
* ``runs_s``: :func:`flexmodal.sweep.run_sweep` on the started, warm executor (steady throughput);
* ``total_s``: the three together, i.e. what a user waits for (``runs_per_s`` is on ``runs_s``,
  ``runs_per_s_total`` on ``total_s``);

with, per repeat, the CPU time of this process and of its reaped children (pool and Dask workers
are reaped when the executor closes), ``sum_run_wall_s`` and ``sum_run_cpu_s`` (the runs' wall and
CPU time inside the workers: far more wall than CPU means the workers waited for a core), and the
load average before and after each case, because the machine may be shared.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from flexmodal.sweep import parse_spec, run_sweep
from flexmodal.sweep.executors import Dask, InProcess, ProcessPool
from flexmodal.sweep.run import warm_up

from .machine import REPO_ROOT, load_average, machine_info

SPEC = """\
[sweep]
scenario = "paper"
metrics = ["peaks.uL", "margins.B2", "wall_time_s"]
backend = "{backend}"
[sweep.set]
"simulation.t_final" = 20.0
"simulation.n_modes" = 8
[sweep.random]
n = {n}
seed = 2026
"beam.EI" = {{uniform = [1.95, 2.05]}}
"""

EXECUTORS = {
    "workers-1": lambda: InProcess(),
    "workers-2": lambda: ProcessPool(2),
    "dask-local-2": lambda: Dask(None, workers=2, processes=True),
}
#: With ``--spawn``: the LocalCluster with Dask's default start method (spawned, fresh workers).
SPAWN = {"dask-local-2-spawn": lambda: Dask(None, workers=2, processes=True, start_method="spawn")}

DEFAULT_OUT = REPO_ROOT / "benchmarks" / "results" / "sweep_throughput.json"


def _cpu() -> tuple[float, float]:
    """CPU time (user + system) of this process and of its reaped children, s."""
    t = os.times()
    return t.user + t.system, t.children_user + t.children_system


_KEYS = ("start_s", "warm_s", "runs_s", "total_s", "cpu_self_s", "cpu_children_s", "sum_run_wall_s",
         "sum_run_cpu_s")


def sweep_once(name: str, backend: str, n: int) -> dict[str, float]:
    """One sweep of ``n`` runs on executor ``name``: the :data:`_KEYS` of the module docstring."""
    spec = parse_spec(SPEC.format(backend=backend, n=n), "throughput")
    folder = Path(tempfile.mkdtemp(prefix="flexmodal-sweep-bench-"))
    try:
        c0 = _cpu()
        t0 = time.perf_counter()
        ex = {**EXECUTORS, **SPAWN}[name]()
        t1 = time.perf_counter()
        ex.prepare(functools.partial(warm_up, backend))
        if isinstance(ex, InProcess):  # its prepare does nothing (the first run imports): do it
            warm_up(backend)           # here, so that every case's runs_s starts warm
        t2 = time.perf_counter()
        outcome = run_sweep(spec, folder, ex)  # closes the executor (workers reaped)
        t3 = time.perf_counter()
        c1 = _cpu()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    assert outcome.done == n and outcome.failed == 0, outcome
    assert all(r["backend"] == backend for r in outcome.rows), "the fast path fell back to numpy"
    return dict(zip(_KEYS, (t1 - t0, t2 - t1, t3 - t2, t3 - t0, c1[0] - c0[0], c1[1] - c0[1],
                            sum(r["run_wall_time_s"] for r in outcome.rows),
                            sum(r["run_cpu_time_s"] for r in outcome.rows)), strict=True))


def summarise(name: str, backend: str, n: int, repeats: list[dict[str, float]]) -> dict:
    """The record of a case: the best (smallest) ``start_s``, ``warm_s``, ``runs_s``, ``total_s`` of its
    repeats, the runs per second on them, and every repeat's values under ``all``."""
    every = {k: [r[k] for r in repeats] for k in _KEYS}
    rec: dict = {"executor": name, "backend": backend, "n_runs": n}
    for k in ("start_s", "warm_s", "runs_s", "total_s"):
        rec[k] = min(every[k])
    rec["runs_per_s"] = n / rec["runs_s"]
    rec["runs_per_s_total"] = n / rec["total_s"]
    rec["all"] = every
    return rec


def measure(name: str, backend: str, n: int, repeats: int) -> dict:
    """Best ``start_s``, ``warm_s``, ``runs_s`` and ``total_s`` of ``repeats`` sweeps of ``n`` runs, one
    after the other (the bench case of one executor; :func:`main` interleaves the executors)."""
    before = load_average()
    rec = summarise(name, backend, n, [sweep_once(name, backend, n) for _ in range(repeats)])
    return {**rec, "load_average_before": before, "load_average_after": load_average()}


def _ratios(a: list[float], b: list[float]) -> list[float]:
    return [x / y for x, y in zip(a, b, strict=True)]


def _line(r: dict) -> str:
    return (f"{r['executor']:<13} {r['backend']:<5} {r['n_runs']:4d} runs: start {r['start_s']:5.2f} s  "
            f"warm {r['warm_s']:5.2f} s  runs {r['runs_s']:6.2f} s ({r['runs_per_s']:6.1f} runs/s)  "
            f"total {r['total_s']:6.2f} s  load {r['load_average_before'][0]:.2f} -> "
            f"{r['load_average_after'][0]:.2f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m flexmodal.benchmarks.sweep_throughput",
                                     description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--rate-runs", type=int, default=128, help="runs of the fast-backend rate cases")
    parser.add_argument("--only", choices=("scaling", "rate"), default=None, help="run one part only")
    parser.add_argument("--out", default=str(DEFAULT_OUT), help="JSON report ('-' to not save)")
    parser.add_argument("--spawn", action="store_true",
                        help="also a LocalCluster of spawned workers (Dask's default start method)")
    args = parser.parse_args(argv)
    from flexmodal.heap import keep_freed_memory

    keep_freed_memory()  # as `flexmodal sweep` and the workers do: --workers 1 runs in this process
    load_before = load_average()
    records = []
    cases = []
    names = [*EXECUTORS, *(SPAWN if args.spawn else ())]
    if args.only in (None, "scaling"):
        cases += [(name, "numpy", 32) for name in names]
    if args.only in (None, "rate"):
        cases += [(name, "fast", args.rate_runs) for name in names]
    # the executors take turns in every round (workers 1, 2, dask, then again), so that a slow
    # stretch of the shared machine falls on all of them instead of on whichever case ran then
    done: dict[tuple, list[dict[str, float]]] = {c: [] for c in cases}
    loads: dict[tuple, list] = {c: [] for c in cases}
    for rnd in range(args.repeats):
        for case in cases:
            loads[case].append(load_average())
            done[case].append(sweep_once(*case))
            r = summarise(*case, done[case][-1:])
            print(f"round {rnd + 1}/{args.repeats}: " + _line({**r, "load_average_before": loads[case][-1],
                                                                  "load_average_after": load_average()}),
                  file=sys.stderr)
    for case in cases:
        records.append({**summarise(*case, done[case]), "load_average_before": loads[case][0],
                        "load_averages": loads[case]})
    by = {(r["executor"], r["backend"]): r for r in records}
    ratios = {}
    for backend in ("numpy", "fast"):
        if ("workers-1", backend) not in by:
            continue
        one, two, dask = (by[(e, backend)] for e in EXECUTORS)
        ratios[backend] = {
            "speedup_workers2_vs_1_runs": one["runs_s"] / two["runs_s"],
            "speedup_workers2_vs_1_total": one["total_s"] / two["total_s"],
            "dask_over_pool_runs": dask["runs_s"] / two["runs_s"],
            "dask_over_pool_total": dask["total_s"] / two["total_s"],
            "runs_per_s": {e: by[(e, backend)]["runs_per_s"] for e in names},
            # the same ratios within each round (the executors ran minutes apart at most)
            "per_round": {
                "speedup_workers2_vs_1_runs": _ratios(one["all"]["runs_s"], two["all"]["runs_s"]),
                "dask_over_pool_total": _ratios(dask["all"]["total_s"], two["all"]["total_s"]),
            },
        }
        if (*SPAWN, backend) in by:
            spawn = by[(*SPAWN, backend)]
            ratios[backend]["dask_spawn_over_pool_total"] = spawn["total_s"] / two["total_s"]
    report = {"benchmark": "sweep throughput, the 20 s paper scenario at N = 8 (EI in [1.95, 2.05])",
              "command": "python -m flexmodal.benchmarks.sweep_throughput " + " ".join(
                  sys.argv[1:] if argv is None else argv),
              "machine": machine_info(), "load_average_before": load_before,
              "load_average_after": load_average(), "records": records, "ratios": ratios}
    print(json.dumps(ratios, indent=1))
    if args.out != "-":
        Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
