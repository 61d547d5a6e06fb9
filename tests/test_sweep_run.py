"""Running sweeps: the issue's 4-run spec, resume, failing runs, tidy tables, kept results, interrupt."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from test_sweep_spec import ISSUE_SPEC

from flexmodal.cli import main
from flexmodal.results import load_result
from flexmodal.sweep import parse_spec, run_sweep
from flexmodal.sweep.executors import InProcess, ProcessPool

ROOT = Path(__file__).resolve().parents[1]

#: The issue's spec with a shorter horizon (0.5 s), for the tests that only need some runs.
SHORT_SPEC = ISSUE_SPEC.replace('"simulation.t_final" = 2.0', '"simulation.t_final" = 0.5')

INFO = ["status", "message", "backend", "run_wall_time_s", "run_cpu_time_s", "finished_at", "host",
        "version.flexmodal", "version.numpy", "version.scipy"]


def _json_run(capsys, argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_issue_spec_with_two_workers_then_rerun_skips_all(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(ISSUE_SPEC)  # exactly the spec of issue 13 (4 runs of 2 s)
    out = tmp_path / "out"
    first = _json_run(capsys, ["sweep", str(spec), "--out", str(out), "--workers", "2"])
    assert list(first) == ["done", "skipped", "failed", "runs"]
    assert (first["done"], first["skipped"], first["failed"]) == (4, 0, 0)
    assert [r["status"] for r in first["runs"]] == ["ok"] * 4
    assert len(list((out / "runs").glob("*.json"))) == 4
    again = _json_run(capsys, ["sweep", str(spec), "--out", str(out), "--workers", "2"])
    assert (again["done"], again["skipped"], again["failed"]) == (0, 4, 0)
    assert again["runs"] == first["runs"]  # nothing was run again: the rows are the stored ones
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "2"]) == 0
    assert "0 run now (0 failed), 4 skipped" in capsys.readouterr().out


def test_table_columns_and_pandas_xarray_read_it(tmp_path):
    pd = pytest.importorskip("pandas")
    xr = pytest.importorskip("xarray")
    spec = parse_spec(SHORT_SPEC)
    outcome = run_sweep(spec, tmp_path)
    df = pd.read_csv(tmp_path / "runs.csv")
    assert list(df.columns) == ["run", "simulation.n_modes", "beam.EI", "peaks.uL", "margins.B2",
                                "wall_time_s", *INFO]
    assert len(df) == 4 and (df["status"] == "ok").all()
    assert df["run"].tolist() == [r.key for r in spec.runs()]
    assert df["simulation.n_modes"].dtype.kind == "i" and df["peaks.uL"].dtype.kind == "f"
    # the CSV holds the floats exactly (repr round-trips)
    assert df["peaks.uL"].tolist() == [r["peaks.uL"] for r in outcome.rows]
    ds = xr.Dataset.from_dataframe(df.set_index(["simulation.n_modes", "beam.EI"]))
    assert ds["peaks.uL"].shape == (2, 2)
    assert float(ds["peaks.uL"].sel({"simulation.n_modes": 8, "beam.EI": 2.0})) == outcome.rows[3]["peaks.uL"]
    side = json.loads((tmp_path / "runs.json").read_text())
    units = {c["name"]: c["unit"] for c in side["columns"]}
    assert units["peaks.uL"] == "N" and units["margins.B2"] == "m" and units["beam.EI"] == "N m^2"
    assert [c["name"] for c in side["columns"]] == list(df.columns)
    assert side["spec"]["axes"] == ["simulation.n_modes", "beam.EI"] and side["n_rows"] == 4


def test_metrics_match_the_saved_results(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(SHORT_SPEC.replace('"peaks.uL", "margins.B2", "wall_time_s"',
                                       '"peaks.uL", "margins.B2", "derived.peak_w_tip", '
                                       '"derived.final_theta_error"'))
    res = _json_run(capsys, ["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", "1",
                             "--keep-results"])
    for row in res["runs"]:
        r = load_result(tmp_path / "o" / "results" / f"{row['run']}.npz")
        assert r.meta["scenario"]["beam"]["EI"] == row["beam.EI"]
        assert r.meta["scenario"]["n_modes"] == row["simulation.n_modes"]
        # the metrics are these reductions of the saved signals, exactly (same arrays, same float ops)
        assert row["peaks.uL"] == float(np.abs(r["uL"]).max())
        assert row["margins.B2"] == float(r["margin_B2"].min())
        assert row["derived.peak_w_tip"] == float(np.abs(r["w_tip"]).max())
        assert row["derived.final_theta_error"] == float(abs(r["theta"][-1] - 0.5))


FAILING = """\
[sweep]
scenario = "paper"
metrics = ["peaks.uL", "margins.B2"]
[sweep.set]
"simulation.t_final" = 0.3
[[sweep.cases]]
"beam.EI" = -1.0          # bad parameter: rejected by the scenario loader
[[sweep.cases]]
"bounds.B2" = 0.0001      # the tip bound is reached at once
[[sweep.cases]]
"initial.theta_dot" = 1e200  # the laws overflow at t = 0 (an RK4 step over its limit is now refused
                             # before the run, issue 15, so it is an error row, not a non-finite one)
[[sweep.cases]]
"gains.mu1" = 6.0         # a good run after the failures
"""


@pytest.mark.parametrize("workers", [1, 2])
def test_failing_runs_become_rows_and_do_not_abort(tmp_path, capsys, workers):
    spec = tmp_path / "spec.toml"
    spec.write_text(FAILING)
    res = _json_run(capsys, ["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", str(workers)])
    rows = res["runs"]
    assert [r["status"] for r in rows] == ["error", "barrier", "non-finite", "ok"]
    assert (res["done"], res["failed"]) == (4, 3)
    assert "'beam.EI'" in rows[0]["message"] and "EI must be a finite number > 0" in rows[0]["message"]
    assert rows[0]["peaks.uL"] is None  # no run, no metrics
    assert rows[1]["message"].startswith("barrier reached at t = ")
    assert rows[1]["margins.B2"] is not None  # metrics of the samples up to the stop
    assert "not finite" in rows[2]["message"]
    assert rows[3]["message"] == "" and rows[3]["peaks.uL"] > 0
    # failed runs are done: a re-run skips them too
    again = _json_run(capsys, ["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", str(workers)])
    assert (again["done"], again["skipped"]) == (0, 4)


def test_new_metric_reruns_the_rows_that_lack_it(tmp_path):
    run_sweep(parse_spec(SHORT_SPEC), tmp_path)
    more = parse_spec(SHORT_SPEC.replace('"wall_time_s"]', '"wall_time_s", "nfev"]'))
    outcome = run_sweep(more, tmp_path)
    assert (outcome.done, outcome.skipped) == (4, 0)
    assert all(r["nfev"] > 0 for r in outcome.rows)


def test_no_progress_lines_when_quiet_or_not_a_tty(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(SHORT_SPEC)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
    assert capsys.readouterr().err == ""  # stderr is not a terminal under pytest


def test_progress_lines_show_eta(tmp_path, monkeypatch):
    import io

    from flexmodal import progress

    monkeypatch.setattr(progress, "_is_tty", lambda stream: True)
    buf = io.StringIO()
    monkeypatch.setattr(sys, "stderr", buf)
    run_sweep(parse_spec(SHORT_SPEC), tmp_path, InProcess(), quiet=False)
    lines = buf.getvalue().splitlines()
    assert lines and lines[-1].startswith("[sweep] 4/4 ok ")
    # the first step is always shown, with the ETA of the 3 runs left
    assert lines[0].startswith("[sweep] 1/4 ok ") and lines[0].endswith(" left)")


INTERRUPT_SPEC = """\
[sweep]
scenario = "paper"
metrics = ["peaks.uL", "margins.B2"]
[sweep.set]
"simulation.t_final" = 4.0
"simulation.n_modes" = 16
[sweep.grid]
"gains.mu1" = [4.0, 5.0, 6.0, 7.0]
"gains.mu3" = [4.0, 5.0, 6.0, 7.0]
"""


@pytest.mark.parametrize("executor", [["--workers", "1"], ["--workers", "2"],
                                      ["--dask", "local", "--workers", "2"]],
                         ids=["in-process", "pool", "dask"])
def test_interrupt_then_resume_runs_only_the_missing(tmp_path, executor):
    if "--dask" in executor:
        pytest.importorskip("distributed")
    spec = tmp_path / "spec.toml"
    spec.write_text(INTERRUPT_SPEC)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "flexmodal", "sweep", str(spec), "--out", str(out), *executor]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while (len(list((out / "runs").glob("*.json"))) < 2 and proc.poll() is None
           and time.monotonic() < deadline):
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err and "WARNING" not in err, err
    files = list((out / "runs").glob("*.json"))
    present = len(files)
    assert 2 <= present < 16  # interrupted mid-sweep, the finished runs kept
    for f in files:  # every stored row is complete (atomic writes)
        assert json.loads(f.read_text())["status"] == "ok"
    import csv

    with (out / "runs.csv").open() as f:
        assert len(list(csv.DictReader(f))) == present  # the table was rebuilt at the interrupt
    res = subprocess.run([*cmd, "--json"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["skipped"] == present and summary["done"] == 16 - present
    assert len(summary["runs"]) == 16 and all(r["status"] == "ok" for r in summary["runs"])
    assert len(list((out / "runs").glob("*.json"))) == 16


def test_process_pool_gives_the_in_process_numbers(tmp_path):
    spec = parse_spec(SHORT_SPEC)
    a = run_sweep(spec, tmp_path / "a", InProcess()).rows
    b = run_sweep(spec, tmp_path / "b", ProcessPool(2)).rows
    for ra, rb in zip(a, b, strict=True):
        assert ra["run"] == rb["run"]
        # same code, same inputs, same floating-point operations: identical numbers
        assert (ra["peaks.uL"], ra["margins.B2"]) == (rb["peaks.uL"], rb["margins.B2"])


def _dies_on_second_run(task):
    """A run function whose worker dies on the run of EI = 2.0, N = 4 (a killed worker)."""
    from flexmodal.sweep.run import run_task

    if task.values == {"simulation.n_modes": 4, "beam.EI": 2.0}:
        os._exit(9)
    return run_task(task)


def test_killed_worker_keeps_the_rows_and_the_rerun_completes(tmp_path, monkeypatch):
    from flexmodal.sweep import driver

    spec = parse_spec(SHORT_SPEC)
    monkeypatch.setattr(driver, "run_task", _dies_on_second_run)
    broken = run_sweep(spec, tmp_path, ProcessPool(1))
    assert broken.reason.startswith("a worker process died") and broken.interrupted == 4 - broken.done
    assert broken.done == 1 and [r["status"] for r in broken.rows] == ["ok"]  # the run before it
    monkeypatch.undo()
    again = run_sweep(spec, tmp_path, ProcessPool(2))
    assert (again.skipped, again.done, len(again.rows)) == (1, 3, 4)


def test_ctrl_c_caught_by_the_integrator_stops_an_in_process_sweep(tmp_path, monkeypatch):
    # flexmodal.integrate turns a KeyboardInterrupt in its step loop into an "interrupted" result (so
    # `flexmodal simulate` keeps its samples); in a sweep that run is not done: the sweep stops as at
    # any Ctrl-C instead of storing an "error" row and going on (the in-process case of the SIGINT test
    # above failed whenever the signal landed inside the integrator)
    from flexmodal.closedloop import ClosedLoop

    spec = parse_spec(SHORT_SPEC)
    loops: list[ClosedLoop] = []  # the loops themselves: a freed loop's id() can come back for the next
    evaluate = ClosedLoop.evaluate

    def ctrl_c_in_the_second_run(self, t, Y):
        if not any(loop is self for loop in loops):
            loops.append(self)
        if len(loops) == 2 and t > 0.1:
            raise KeyboardInterrupt
        return evaluate(self, t, Y)

    monkeypatch.setattr(ClosedLoop, "evaluate", ctrl_c_in_the_second_run)
    out = run_sweep(spec, tmp_path, InProcess())
    assert (out.done, out.interrupted, out.reason) == (1, 3, "interrupted")
    assert [r["status"] for r in out.rows] == ["ok"]
    assert len(list((tmp_path / "runs").glob("*.json"))) == 1
