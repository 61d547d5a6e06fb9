"""What keeping freed memory (:mod:`flexmodal.heap`) saves: runs of the paper scenario in one process.

Run ``python -m flexmodal.benchmarks.heap_policy [--backend fast|numpy] [--runs N] [--rounds R]``
(not a test: timings depend on the machine and its load).  Each round starts two fresh processes
one after the other, one with glibc's own policy (``FLEXMODAL_MALLOC=system``) and one with
:func:`flexmodal.heap.keep_freed_memory`; each does one untimed run, then ``N`` timed runs of the
20 s paper scenario at N = 8 (modes cache cleared before each, one BLAS thread), and reports the
median wall time of a run and the page faults (``ru_minflt``) of the timed runs.  Interleaving the
rounds spreads the machine's load changes over both policies.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

CHILD = """
import json, resource, sys, time
from flexmodal.blas_threads import limit_blas_threads
from flexmodal.heap import keep_freed_memory
from flexmodal.modes import clamped_modes
from flexmodal.scenario import paper_scenario
from flexmodal.simulate import simulate
applied = keep_freed_memory()
limit_blas_threads(1)
backend, n = sys.argv[1], int(sys.argv[2])
sc = paper_scenario(n_modes=8, t_final=20.0)
simulate(sc, backend=backend)
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
times = []
for _ in range(n):
    clamped_modes.cache_clear()
    t = time.perf_counter()
    simulate(sc, backend=backend)
    times.append(time.perf_counter() - t)
print(json.dumps({"applied": applied, "times": times,
                  "faults": resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0}))
"""


def _child(backend: str, runs: int, system: bool) -> dict:
    env = dict(os.environ)
    env.pop("FLEXMODAL_MALLOC", None)
    if system:
        env["FLEXMODAL_MALLOC"] = "system"
    out = subprocess.run([sys.executable, "-c", CHILD, backend, str(runs)], env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m flexmodal.benchmarks.heap_policy", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--backend", choices=("fast", "numpy"), default="fast")
    parser.add_argument("--runs", type=int, default=25)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    rec: dict[str, dict[str, list[float]]] = {k: {"median_ms": [], "faults_per_run": []}
                                               for k in ("system", "kept")}
    for _ in range(args.rounds):
        for name in ("system", "kept"):
            r = _child(args.backend, args.runs, name == "system")
            assert r["applied"] == (name == "kept"), r
            rec[name]["median_ms"].append(1e3 * statistics.median(r["times"]))
            rec[name]["faults_per_run"].append(r["faults"] / args.runs)
    report = {"backend": args.backend, "runs": args.runs, "rounds": args.rounds, **rec,
              "median_of_medians_ms": {k: statistics.median(v["median_ms"]) for k, v in rec.items()}}
    print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
