"""Dask executor: the same numbers as the process pool; a clear message without the extra."""

from __future__ import annotations

import json
import os
import sys

import pytest
from test_sweep_run import SHORT_SPEC

from flexmodal.cli import main
from flexmodal.sweep import parse_spec, run_sweep
from flexmodal.sweep.executors import DASK_MISSING, Dask, ProcessPool, make_executor

METRICS_SPEC = SHORT_SPEC.replace('"wall_time_s"]', '"margins.B1", "peaks.u", "derived.peak_w_tip"]')


def test_dask_local_cluster_gives_the_process_pool_numbers(tmp_path):
    pytest.importorskip("distributed")
    spec = parse_spec(METRICS_SPEC)
    pool = run_sweep(spec, tmp_path / "pool", ProcessPool(2)).rows
    dask = run_sweep(spec, tmp_path / "dask", Dask(None, workers=2, processes=False)).rows
    assert [r["run"] for r in pool] == [r["run"] for r in dask]
    assert all(r["status"] == "ok" for r in pool + dask)
    for rp, rd in zip(pool, dask, strict=True):
        for m in spec.metrics:
            # the tolerance; the same code on the same inputs gives bitwise-equal floats
            assert abs(rp[m] - rd[m]) <= 1e-12 * max(1.0, abs(rp[m])), m


def test_cli_dask_local(tmp_path, capsys):
    pytest.importorskip("distributed")
    spec = tmp_path / "spec.toml"
    spec.write_text(SHORT_SPEC)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--dask", "local", "--workers", "2",
                 "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert (res["done"], res["skipped"], res["failed"]) == (4, 0, 0)
    ref = run_sweep(parse_spec(SHORT_SPEC), tmp_path / "ref").rows
    for rd, ri in zip(res["runs"], ref, strict=True):
        assert abs(rd["peaks.uL"] - ri["peaks.uL"]) <= 1e-12 * abs(ri["peaks.uL"])  # as above
        assert rd["host"].split(":")[1] != ri["host"].split(":")[1]  # it did run in the cluster's workers


def test_without_dask_the_message_names_the_extra(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ModuleNotFoundError
    with pytest.raises(ValueError, match=r"pip install 'flexmodal\[dask\]'"):
        make_executor(2, "local")
    spec = tmp_path / "spec.toml"
    spec.write_text(SHORT_SPEC)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--dask", "local"]) == 2
    assert capsys.readouterr().err.strip().endswith(DASK_MISSING)


def test_bad_dask_address_is_a_usage_error(tmp_path, capsys):
    pytest.importorskip("distributed")
    spec = tmp_path / "spec.toml"
    spec.write_text(SHORT_SPEC)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--dask", "notanaddress"]) == 2
    err = capsys.readouterr().err
    assert "--dask notanaddress: cannot reach the scheduler" in err and err.count("\n") == 1


_MARK: list[int] = []


def _mark() -> None:
    """A warm-up that leaves a trace in the process that runs it."""
    _MARK.append(1)


def _probe(_task) -> dict:
    from flexmodal.blas_threads import blas_thread_counts

    return {"marked": bool(_MARK), "blas": blas_thread_counts(), "pid": os.getpid()}


def test_forked_local_cluster_inherits_the_warm_up_and_runs_one_blas_thread():
    pytest.importorskip("distributed")
    _MARK.clear()
    ex = Dask(None, workers=2, processes=True)
    if not ex.forks:
        pytest.skip("no fork start method on this platform")
    try:
        ex.prepare(_mark)  # runs here, before the workers are forked
        assert _MARK == [1]
        rows = list(ex.map_unordered(_probe, range(6)))
    finally:
        ex.close()
    assert all(r["marked"] for r in rows)  # the workers inherited the warm-up (it did not run there)
    assert os.getpid() not in {r["pid"] for r in rows}  # and they are other processes
    # one BLAS thread in every worker, though the parent's libraries were loaded with more
    assert all(set(r["blas"].values()) <= {1} for r in rows), rows


def test_spawned_local_cluster_warms_up_on_the_workers():
    pytest.importorskip("distributed")
    ex = Dask(None, workers=1, processes=True, start_method="spawn")
    try:
        ex.prepare(_mark)  # on the worker (Client.run), not here
        rows = list(ex.map_unordered(_probe, range(2)))
    finally:
        ex.close()
    assert all(r["marked"] for r in rows)
    assert all(set(r["blas"].values()) <= {1} for r in rows), rows


def test_bad_start_method_names_the_choices():
    pytest.importorskip("distributed")
    with pytest.raises(ValueError, match="start_method must be one of"):
        Dask(None, start_method="teleport")
