"""The malloc policy of flexmodal's own processes (flexmodal.heap)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from flexmodal import heap

PROBE = """
import ctypes, json, sys
from flexmodal.heap import keep_freed_memory
applied = keep_freed_memory()
again = keep_freed_memory()
import numpy as np
faults = []
import resource
for _ in range(3):  # a run's pattern: many arrays of ~1 MB live together, then all freed
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    arrays = [np.ones(1024 * 1024 // 8) for _ in range(40)]
    del arrays
    faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
print(json.dumps({"applied": applied, "again": again, "faults": faults}))
"""


def _probe(env_value: str | None) -> dict:
    import json

    env = {k: v for k, v in os.environ.items() if k != heap.ENV}
    if env_value is not None:
        env[heap.ENV] = env_value
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_freed_memory_is_reused_instead_of_faulted_back_in():
    kept, system = _probe(None), _probe("system")
    assert kept["applied"] and kept["again"]
    assert not system["applied"] and not system["again"]
    # 40 arrays of 1 MiB are 10 240 pages: glibc's own policy returns them when they are freed and
    # faults them in again every time (a count of pages, not a timing: >= 5 000 allows for pages
    # mapped two at a time); kept, the second and third rounds reuse the first one's pages
    assert min(system["faults"][1:]) >= 5000, system
    assert max(kept["faults"][1:]) < 500, kept


def test_the_command_line_applies_it(monkeypatch):
    from flexmodal import cli

    calls = []
    monkeypatch.setattr(heap, "keep_freed_memory", lambda: calls.append(1) or True)
    assert cli.main(["scenario", "show", "paper"]) == 0
    assert calls == [1]
