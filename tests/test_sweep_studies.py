"""The shipped sweep specs: the convergence study reproduces docs/convergence.md; the others parse."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from flexmodal.sweep import SPECS_DIR, load_spec, run_sweep, shipped_spec, spec_from_dict

ROOT = Path(__file__).resolve().parents[1]

#: summary metric -> key of docs/convergence/convergence.json
_DOC_KEYS = {"reference.theta": "theta", "reference.w_tip": "w_tip", "reference.w_mid": "w_mid",
             "reference.w_field": "w_field", "peaks.u0": "peak_u0", "peaks.uL": "peak_uL",
             "peaks.u": "peak_u"}


def test_convergence_sweep_reproduces_the_published_numbers(tmp_path):
    """N = 2, 4 and FD dx = 0.1 of the shipped spec (20 s, DOP853 rtol 1e-9, reference N = 64)."""
    data = tomllib.loads(shipped_spec("convergence").read_text())
    cases = data["sweep"]["cases"]
    modal = [c.get("simulation.n_modes") for c in cases if c["simulation.plant"] == "modal"]
    assert modal == [2, 4, 8, 16, 32]
    assert [c["simulation.dx"] for c in cases if c["simulation.plant"] == "fd"] == [0.1, 0.05, 0.025, 0.0125]
    data["sweep"]["cases"] = [c for c in cases if c.get("simulation.n_modes") in (2, 4)
                              or c.get("simulation.dx") == 0.1]
    rows = run_sweep(spec_from_dict(data, "convergence-subset"), tmp_path).rows
    doc = json.loads((ROOT / "docs" / "convergence" / "convergence.json").read_text())
    published = {("modal", r["N"]): r for r in doc["closed_loop_modal"]}
    published |= {("fd", r["dx"]): r for r in doc["closed_loop_fd"]}
    assert len(rows) == 3 and all(r["status"] == "ok" for r in rows)
    for r in rows:
        plant = r["simulation.plant"]
        pub = published[(plant, r["simulation.n_modes"] if plant == "modal" else r["simulation.dx"])]
        for metric, key in _DOC_KEYS.items():
            if plant == "fd" and metric == "reference.theta":
                # 5.9e-11 rad is the integrator's own floor at rtol 1e-9 (the page says so): it moves in
                # its third digit between library builds; the page prints 2 digits
                assert r[metric] == pytest.approx(pub[key], rel=1e-2), metric
            else:
                # same runs as `flexmodal converge`; measured agreement 1e-12..3e-7 relative (the reference
                # run's last digits); 1e-6 is far below the 3 digits the page prints
                assert r[metric] == pytest.approx(pub[key], rel=1e-6), (plant, metric)


def test_shipped_specs_parse_and_are_package_data():
    names = sorted(p.stem for p in SPECS_DIR.glob("*.toml"))
    assert names == ["convergence", "gain-tuning", "robustness-ei"]
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "sweep/specs/*.toml" in pyproject["tool"]["setuptools"]["package-data"]["flexmodal"]
    counts = {n: len(load_spec(shipped_spec(n)).runs()) for n in names}
    assert counts == {"convergence": 9, "gain-tuning": 25, "robustness-ei": 32}
    with pytest.raises(ValueError, match="no shipped sweep spec 'nope'"):
        shipped_spec("nope")


def test_gain_tuning_spec_runs_one_point(tmp_path):
    data = tomllib.loads(shipped_spec("gain-tuning").read_text())
    data["sweep"]["grid"] = {"gains.mu1": [5.0], "gains.mu3": [5.0]}  # the paper's gains only
    row = run_sweep(spec_from_dict(data, "gain-one"), tmp_path).rows[0]
    assert row["status"] == "ok"
    assert 0.0 < row["derived.settling_time"] < 20.0 and 0.0 < row["derived.peak_w_tip"] < 0.02  # below B2


@pytest.mark.parametrize("backend", ["numpy", "fast"])
def test_throughput_benchmark_spec_is_32_paper_runs_at_n8(backend):
    from flexmodal.benchmarks.sweep_throughput import EXECUTORS, SPEC

    from flexmodal.sweep import parse_spec

    spec = parse_spec(SPEC.format(backend=backend, n=32))
    runs = spec.runs()
    assert spec.backend == backend and len(runs) == 32 and len({r.key for r in runs}) == 32
    assert all(r.scenario["simulation"]["n_modes"] == 8 and r.scenario["simulation"]["t_final"] == 20.0
               for r in runs)
    assert all(1.95 <= r.values["beam.EI"] <= 2.05 for r in runs)
    assert set(EXECUTORS) == {"workers-1", "workers-2", "dask-local-2"}
