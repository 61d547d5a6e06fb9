"""The benchmark harness: statistics, case naming and selection, records, targets, report schema.

Only the logic is tested (fake cases, fake clocks); nothing here asserts a timing.
"""

from __future__ import annotations

import json
import math

import pytest
from flexmodal.benchmarks import cases as bc
from flexmodal.benchmarks import runner
from flexmodal.benchmarks.cases import (
    Case,
    Context,
    Limit,
    SkipCase,
    case_name,
    quick_case_names,
    select_cases,
)
from flexmodal.benchmarks.machine import cpu_model, machine_info
from flexmodal.benchmarks.stats import format_time, summarize, time_call

# ---- statistics -------------------------------------------------------------------------------


def test_summarize_min_median_count():
    s = summarize([0.3, 0.1, 0.2, 10.0])
    assert s == {"wall_time_s_min": 0.1, "wall_time_s_median": 0.25, "repeats": 4}
    assert summarize([2.0]) == {"wall_time_s_min": 2.0, "wall_time_s_median": 2.0, "repeats": 1}


@pytest.mark.parametrize("bad", [[], [-1.0], [math.nan], [math.inf]])
def test_summarize_rejects_bad_input(bad):
    with pytest.raises(ValueError):
        summarize(bad)


def test_time_call_uses_clock():
    ticks = iter([1.0, 3.5])
    seconds, value = time_call(lambda: "x", clock=lambda: next(ticks))
    assert (seconds, value) == (2.5, "x")


@pytest.mark.parametrize(("s", "text"), [(None, "-"), (5e-6, "5 us"), (0.0123, "12.3 ms"),
                                         (0.345, "0.345 s"), (45.06, "45.1 s")])
def test_format_time(s, text):
    assert format_time(s) == text


# ---- names and selection ------------------------------------------------------------------------


def test_case_names():
    assert case_name("modal", n_modes=8) == "modal-N8"
    assert case_name("modal", n_modes=8, rtol=1e-6) == "modal-N8-rtol1e-6"
    assert case_name("modal", n_modes=32, rtol=1e-10) == "modal-N32-rtol1e-10"
    assert case_name("fd", label="paper") == "fd-paper"
    assert case_name("fd", label="refined") == "fd-refined"
    for bad in ({"plant": "modal"}, {"plant": "fd"}, {"plant": "fem", "n_modes": 2}):
        with pytest.raises(ValueError):
            case_name(**bad)


def test_case_list_names_unique_and_required():
    names = [c.name for c in bc.all_cases()]
    assert len(names) == len(set(names))
    for required in ("modal-N4", "modal-N8", "modal-N16", "modal-N32", "modal-N8-rtol1e-6", "fd-paper",
                     "fd-refined", "verify", "modes-100", "assembly-N50", "rss-paper", "modal-N8-numpy",
                     "modal-N16-numpy", "modal-N32-numpy", "modal-N8-lsoda", "fd-paper-fast",
                     "fd-refined-fast", "compile-first", "compile-cached"):
        assert required in names


def test_quick_keeps_modal_n8_and_fd_paper():
    quick = quick_case_names()
    assert "modal-N8" in quick and "fd-paper" in quick and "modal-N8-numpy" in quick
    assert len(quick) < len(bc.all_cases())
    fd = next(c for c in bc.all_cases() if c.name == "fd-paper")
    assert fd.repeats_for(True) == 1 and fd.repeats_for(False) == 2


def test_select_cases_by_name():
    assert [c.name for c in select_cases(names=["fd-paper", "modal-N8"])] == ["modal-N8", "fd-paper"]
    (v,) = select_cases(quick=True, names=["verify"])  # not in the quick set: runs once
    assert v.repeats_for(True) == 1
    with pytest.raises(ValueError, match="unknown case"):
        select_cases(names=["modal-N7"])


def test_targets_are_the_issue_targets():
    by = {c.name: c for c in bc.all_cases()}
    lim = {(x.quantity, x.op): x.limit for x in by["modal-N8-lsoda"].limits}
    assert lim[("wall_time_s_median", "<=")] == 0.2 and lim[("theta_error", "<=")] == 1e-6
    assert lim[("speedup_vs_fd_paper", ">=")] == 30.0
    assert by["modal-N8-rtol1e-6"].limits == by["modal-N8-lsoda"].limits
    # issue 14: the fast path
    lim = {(x.quantity, x.op): x.limit for x in by["modal-N8"].limits}
    assert lim[("wall_time_s_median", "<=")] == 0.020 and lim[("theta_error", "<=")] == 1e-6
    assert lim[("speedup_vs_modal_N8_numpy", ">=")] == 5.0
    assert lim[("theta_max_diff_vs_modal_N8_numpy", "<=")] == 1e-10
    assert by["modal-N8"].compare_to == "modal-N8-numpy"
    assert by["modal-N32"].limits == (Limit("wall_time_s_median", "<=", 0.060),)
    assert by["fd-refined-fast"].limits[0] == Limit("wall_time_s_median", "<=", 0.050)
    assert by["fd-paper-fast"].limits[0] == Limit("wall_time_s_median", "<=", 1.0)
    assert by["compile-first"].limits == (Limit("compile_s", "<=", 10.0),)
    assert by["compile-cached"].limits == (Limit("load_s", "<=", 0.5),)
    assert by["verify"].limits[0].limit == 20.0
    assert by["modes-100"].limits[0].limit == 0.020
    assert by["assembly-N50"].limits[0].limit == 0.050
    assert by["rss-paper"].limits[0] == Limit("peak_rss_mb", "<=", 250.0)
    # issue 14: sweep throughput >= 50 runs/s on 2 workers, i.e. SWEEP_RUNS runs in <= SWEEP_RUNS / 50 s
    assert by["sweep-fast-workers2"].limits == (Limit("wall_time_s_median", "<=", bc.SWEEP_RUNS / 50.0),)
    assert by["sweep-fast-workers2"].compare_to == "sweep-fast-workers1"
    assert {"sweep-fast-workers1", "sweep-fast-workers2"} <= set(quick_case_names())


# ---- records, comparisons, targets --------------------------------------------------------------


def _fake(name, walls, extras=None, **kw):
    it = iter(walls)

    def run(ctx):
        return {"wall_time_s": next(it), **(extras or {})}

    return Case(name, run, repeats=len(walls), quick_repeats=1, description=f"fake {name}", **kw)


def test_sweep_case_record_has_its_throughput_at_the_median():
    case = _fake("sweep-x", [2.0, 1.0, 4.0], {"n_runs": 64, "runs_per_s": 16.0})
    rec = runner.run_case(case, Context(), 3)
    assert rec["wall_time_s_median"] == 2.0 and rec["runs_per_s_median"] == 32.0


def test_limit_check():
    assert Limit("x", "<=", 1.0).check({"x": 1.0})["ok"] is True
    assert Limit("x", "<", 1.0).check({"x": 1.0})["ok"] is False
    assert Limit("x", ">=", 30.0).check({})["ok"] is None
    with pytest.raises(ValueError):
        Limit("x", "==", 1.0)


def test_run_case_record_and_step():
    steps = []
    case = _fake("a", [0.3, 0.1, 0.2], {"nfev": 7, "integration_time_s": 0.05, "theta_error": 1e-7},
                 target="<= 0.25 s", limits=(Limit("wall_time_s_median", "<=", 0.25),))
    rec = runner.run_case(case, Context(), 3, steps.append)
    assert rec["case"] == "a" and rec["repeats"] == 3 and rec["nfev"] == 7
    assert rec["wall_time_s_min"] == 0.1 and rec["wall_time_s_median"] == 0.2
    assert rec["wall_times_s"] == [0.3, 0.1, 0.2]
    assert rec["integration_time_s_median"] == 0.05 and "integration_time_s" not in rec
    assert rec["target"] == "<= 0.25 s" and len(steps) == 3


def test_skipped_case():
    def run(ctx):
        raise SkipCase("not here")

    steps = []
    case = Case("verify", run, 2, 0, "skips", target="<= 20 s",
                limits=(Limit("wall_time_s_median", "<=", 20),))
    (rec,) = runner.run_cases([case], progress=type("P", (), {"step": lambda self, m: steps.append(m)})())
    assert rec["skipped"] and rec["reason"] == "not here" and rec["repeats"] == 0
    assert rec["wall_time_s_min"] is None and rec["meets_target"] is None
    assert len(steps) == 2


def test_comparison_and_targets():
    limits = (Limit("wall_time_s_median", "<=", 0.2), Limit("speedup_vs_slow", ">=", 30.0),
              Limit("theta_error_ratio_vs_slow", "<", 1.0))
    fast = _fake("fast", [0.1, 0.1], {"theta_error": 1e-7, "w_tip_error": 1e-8}, target="t", limits=limits,
                 compare_to="slow")
    slower = _fake("fast2", [0.3], {"theta_error": 1e-7, "w_tip_error": 1e-8}, target="t", limits=limits,
                   compare_to="slow")
    slow = _fake("slow", [4.0], {"theta_error": 1e-5, "w_tip_error": 1e-6})
    recs = runner.run_cases([fast, slower, slow])
    by = {r["case"]: r for r in recs}
    assert by["fast"]["speedup_vs_slow"] == pytest.approx(40.0)
    assert by["fast"]["theta_error_ratio_vs_slow"] == pytest.approx(1e-2)
    assert by["fast"]["w_tip_error_ratio_vs_slow"] == pytest.approx(1e-2)
    assert by["fast"]["meets_target"] is True
    assert by["fast2"]["meets_target"] is False
    assert [c["ok"] for c in by["fast2"]["checks"]] == [False, False, True]
    assert "meets_target" not in by["slow"]


def test_total_steps():
    cases = [_fake("a", [1, 1, 1]), _fake("b", [1])]
    assert runner.total_steps(cases, quick=False) == 4
    assert runner.total_steps(cases, quick=True) == 2
    assert runner.total_steps([bc.all_cases()[0]], quick=False) == 5 + 1  # + the reference


# ---- report -------------------------------------------------------------------------------------


def test_report_schema_roundtrip(tmp_path):
    recs = runner.run_cases([_fake("tiny", [0.01, 0.02, 0.03], {"nfev": 3}, target="<= 1 s",
                                   limits=(Limit("wall_time_s_median", "<=", 1.0),))])
    machine = {"platform": "p", "cpu_model": "c", "nproc": 2, "python": "3", "numpy": "n", "scipy": "s",
               "date": "d", "git": {"commit": "abc", "branch": "b", "dirty": False}}
    report = runner.build_report(recs, quick=True, command="flexmodal bench --quick", machine=machine)
    path = runner.write_report(report, tmp_path / "sub" / "r.json")
    data = json.loads(path.read_text())
    assert data["schema"] == runner.SCHEMA and data["quick"] is True and data["machine"] == machine
    (rec,) = data["cases"]
    for key in ("case", "wall_time_s_min", "wall_time_s_median", "repeats", "target", "meets_target"):
        assert key in rec
    assert rec["meets_target"] is True and rec["nfev"] == 3
    table = runner.format_table(data["cases"])
    assert "| tiny |" in table and "| yes |" in table


def test_machine_info(tmp_path):
    f = tmp_path / "cpuinfo"
    f.write_text("processor\t: 0\nmodel name\t: Test CPU 3000\n")
    assert cpu_model(f) == "Test CPU 3000"
    assert isinstance(cpu_model(tmp_path / "missing"), str)
    info = machine_info()
    for key in ("platform", "cpu_model", "nproc", "python", "numpy", "scipy", "date", "git"):
        assert key in info
    assert info["nproc"] >= 1


def test_cli_list_and_bad_case(capsys):
    from flexmodal.cli import main

    assert main(["bench", "--list"]) == 0
    out = capsys.readouterr().out
    assert "modal-N8" in out and "fd-paper" in out
    assert main(["bench", "--case", "nope", "--out", "-"]) == 2
    assert "unknown case" in capsys.readouterr().err


def test_cli_json_tiny_case(capsys, tmp_path):
    from flexmodal.cli import main

    out = tmp_path / "r.json"
    assert main(["bench", "--case", "modes-100", "--quick", "--json", "--quiet", "--out", str(out)]) == 0
    recs = json.loads(capsys.readouterr().out)
    assert [r["case"] for r in recs] == ["modes-100"] and recs[0]["repeats"] == 5
    saved = json.loads(out.read_text())
    assert saved["cases"] == recs and "machine" in saved


def test_report_markdown_and_failed_checks():
    from flexmodal.benchmarks.report import markdown

    rec = {"case": "modal-N8", "wall_time_s_min": 0.3, "wall_time_s_median": 0.31, "repeats": 5, "nfev": 10,
           "theta_error": 1e-7, "w_tip_error": 1e-5, "target": "t", "meets_target": False,
           "checks": [{"quantity": "wall_time_s_median", "op": "<=", "limit": 0.2, "value": 0.31,
                       "ok": False}]}
    machine = {"platform": "p", "cpu_model": "c", "nproc": 2, "python": "3", "numpy": "n", "scipy": "s",
               "date": "d", "git": {"commit": "0123456789abc", "branch": "b", "dirty": True}}
    text = markdown({"machine": machine, "command": "flexmodal bench", "quick": False, "cases": [rec]})
    assert "commit 0123456789 (dirty)" in text
    assert "**no** (wall_time_s_median)" in text and "1.0e-07" in text


def test_report_command_bad_file_is_a_usage_error(tmp_path, capsys):
    """``python -m flexmodal.benchmarks.report FILE``: a missing or non-report FILE gives one line
    naming it (exit 2), not a traceback; ``--help`` is help."""
    from flexmodal.benchmarks.report import main

    assert main([str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot read FILE" in err and "none.json" in err
    bad = tmp_path / "bad.json"
    bad.write_text('{"cases": []}')
    assert main([str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is not a flexmodal bench report" in err
    bad.write_text("not json")
    assert main([str(bad)]) == 2 and "is not a flexmodal bench report" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0 and "flexmodal bench" in capsys.readouterr().out


def test_figures_from_fake_data(tmp_path):
    from flexmodal.benchmarks.work_precision import plot_scaling, plot_work_precision

    pt = {"wall_time_s": 0.3, "integration_time_s": 0.2, "nfev": 3000, "theta_error": 1e-7,
          "w_tip_error": 1e-5}
    wp = {"points": [{"family": "modal", "N": 8, "rtol": 1e-6, **pt},
                     {"family": "modal", "N": 8, "rtol": 1e-8, **pt, "wall_time_s": 0.5},
                     {"family": "fd-dop853", "dx": 0.1, "rtol": 1e-8, **pt},
                     {"family": "fd-rk4", "dx": 0.1, "dt": 1e-4, **pt, "wall_time_s": 40.0},
                     {"family": "modal", "N": 4, "rtol": 1e-6, **pt, "theta_error": None}],
          "reference_checks": [{"family": "reference-check", "N": 48, "rtol": 1e-10, **pt}]}
    sc = {"points": [{"N": n, "rtol": r, **pt, "us_per_rhs": 50.0} for n in (2, 4) for r in (1e-6, 1e-8)]}
    # a real figure, not an empty file: PNG signature and more than a blank canvas (measured > 20 kB)
    fast = {"points": [{**p, "backend": "fast", "wall_time_s": p["wall_time_s"] / 10} for p in wp["points"]]}
    for path in (plot_work_precision(wp, tmp_path / "wp.png"), plot_scaling(sc, tmp_path / "sc.png"),
                 plot_work_precision(wp, tmp_path / "wp2.png", fast=fast)):
        data = path.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, path.name
