"""Sweeps on the compiled path (backend = "fast") and the one-BLAS-thread workers."""

from __future__ import annotations

import json

import pytest
from test_sweep_run import SHORT_SPEC

from flexmodal.blas_threads import blas_thread_counts, loaded_openblas
from flexmodal.cli import main
from flexmodal.sweep import parse_spec, run_sweep
from flexmodal.sweep.executors import InProcess, ProcessPool

pytest.importorskip("numba")

#: SHORT_SPEC on DOP853, the method both paths integrate with the same steps (LSODA runs as DOP853
#: on the fast path, so with LSODA the two would differ at the integrator tolerance, not 1e-10).
DOP_SPEC = SHORT_SPEC.replace('"simulation.t_final" = 0.5',
                              '"simulation.t_final" = 0.5\n"solver.method" = "DOP853"')
FAST_SPEC = DOP_SPEC.replace('[sweep.set]', 'backend = "fast"\n[sweep.set]')


def test_fast_backend_gives_the_numpy_numbers(tmp_path):
    numpy_rows = run_sweep(parse_spec(DOP_SPEC), tmp_path / "numpy").rows
    spec = parse_spec(FAST_SPEC)
    assert spec.backend == "fast"
    fast_rows = run_sweep(spec, tmp_path / "fast").rows
    assert [r["backend"] for r in numpy_rows] == ["numpy"] * 4
    assert [r["backend"] for r in fast_rows] == ["fast"] * 4
    for rn, rf in zip(numpy_rows, fast_rows, strict=True):
        assert rn["status"] == rf["status"] == "ok" and rn["run"] != rf["run"]  # backend is in the key
        assert rn["simulation.n_modes"] == rf["simulation.n_modes"] and rn["beam.EI"] == rf["beam.EI"]
        # issue 14: the paths agree to 1e-10 on theta(t) (tests/test_fast_path.py); the peak of uL
        # (about 2 N) over the same samples, and the B2 margin (about 0.02 m), to 1e-9 of their size
        assert abs(rf["peaks.uL"] - rn["peaks.uL"]) <= 1e-9 * abs(rn["peaks.uL"])
        assert abs(rf["margins.B2"] - rn["margins.B2"]) <= 1e-9 * abs(rn["margins.B2"])


def test_cli_backend_overrides_the_spec_and_keys_the_runs_apart(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(DOP_SPEC)
    out = str(tmp_path / "o")
    assert main(["sweep", str(spec), "--out", out, "--workers", "2", "--backend", "fast", "--json"]) == 0
    fast = json.loads(capsys.readouterr().out)
    assert (fast["done"], fast["skipped"]) == (4, 0) and {r["backend"] for r in fast["runs"]} == {"fast"}
    # the numpy runs of the same spec are other runs (other keys): done, not skipped
    assert main(["sweep", str(spec), "--out", out, "--workers", "1", "--json"]) == 0
    numpy = json.loads(capsys.readouterr().out)
    assert (numpy["done"], numpy["skipped"]) == (4, 0) and {r["backend"] for r in numpy["runs"]} == {"numpy"}
    assert not {r["run"] for r in fast["runs"]} & {r["run"] for r in numpy["runs"]}


@pytest.mark.parametrize("value", ['"slow"', "1"])
def test_bad_backend_is_one_line_naming_the_key(value):
    with pytest.raises(ValueError, match=r"^<spec>: 'sweep.backend' must be one of 'numpy', 'fast', got") \
            as err:
        parse_spec(SHORT_SPEC.replace("[sweep.set]", f"backend = {value}\n[sweep.set]"))
    assert "\n" not in str(err.value)


def _worker_blas(key):
    """A run function that reports the worker's BLAS thread counts instead of running."""
    return {"run": key, "blas": blas_thread_counts()}


def test_workers_run_with_one_blas_thread_and_the_parent_keeps_its_own(tmp_path, monkeypatch):
    import numpy  # noqa: F401 - numpy's and scipy's OpenBLAS loaded in this process
    import scipy.linalg  # noqa: F401

    if not loaded_openblas():
        pytest.skip("no OpenBLAS found in this process (not Linux, or another BLAS)")
    before = blas_thread_counts()
    pool = ProcessPool(2)
    rows = list(pool.map_unordered(_worker_blas, ["a", "b"]))
    pool.close()
    for row in rows:  # every OpenBLAS of each forked worker set to 1 by the pool's initializer
        assert set(row["blas"]) == set(before) and set(row["blas"].values()) == {1}, row
    inproc = InProcess().map_unordered(_worker_blas, ["c"])
    assert set(next(inproc)["blas"].values()) == {1}  # one thread while the in-process runs execute
    inproc.close()
    assert blas_thread_counts() == before  # and restored afterwards; the parent's own untouched
