"""Faults must not lose anything computed (issue 15, points 1-6), through the CLI.

Each run is a subprocess (like a user's shell) or ``main()`` in-process where a fault has to be
injected.  No wall-clock assertions: "before the run" is shown by the absence of the start
line ``[simulate] integrating`` that the integrator's first step prints.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from flexmodal.cli import main
from flexmodal.results import load_result

ROOT = Path(__file__).resolve().parents[1]
STARTED = "[simulate] integrating"


def cli(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "flexmodal", *args], capture_output=True, text=True,
                          cwd=kw.get("cwd", ROOT), env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=300)


def one_line_error(r: subprocess.CompletedProcess, *words: str) -> str:
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert STARTED not in r.stderr  # refused before integrating
    for w in words:
        assert w in r.stderr, (w, r.stderr)
    return r.stderr


# ------------------------------------------------------------- 1. output folder checked first

def test_out_is_a_file_refused_before_the_run(tmp_path):
    f = tmp_path / "FILE"
    f.write_text("not a folder")
    one_line_error(cli("simulate", "--plant", "fd", "--dx", "0.05", "--out", str(f)), "--out", str(f), "file")
    assert f.read_text() == "not a folder"


def test_out_not_creatable_refused_before_the_run(tmp_path):
    f = tmp_path / "FILE"
    f.write_text("")
    one_line_error(cli("simulate", "--out", str(f / "sub")), "--out", "not a writable folder")


def test_converge_out_is_a_file_refused(tmp_path):
    f = tmp_path / "FILE"
    f.write_text("")
    r = cli("converge", "--quick", "--quiet", "--out", str(f))
    assert r.returncode == 2 and "is a file" in r.stderr and "Traceback" not in r.stderr


def test_results_and_summary_on_disk_when_figures_fail(tmp_path, monkeypatch, capsys):
    import flexmodal.figures

    def broken(*a, **k):
        raise OSError("figure writer broke")

    monkeypatch.setattr(flexmodal.figures, "make_figures", broken)
    out = tmp_path / "o"
    assert main(["simulate", "--t-final", "0.05", "--quiet", "--out", str(out)]) == 2
    assert "figure writer broke" in capsys.readouterr().err
    assert load_result(out / "results.npz").t[-1] == pytest.approx(0.05, abs=0)
    assert json.loads((out / "summary.json").read_text())["status"] == "ok"
    manifest = json.loads((out / "manifest.json").read_text())
    assert sorted(manifest["files"]) == ["results.npz", "summary.json"]
    assert not list(out.glob(".*.part"))  # atomic writes leave no temporary files


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path):
    from flexmodal.output import atomic_write

    p = tmp_path / "a.txt"
    p.write_text("old")

    def fail(tmp):
        tmp.write_text("half")
        raise OSError("disk full")

    with pytest.raises(OSError):
        atomic_write(p, fail)
    assert p.read_text() == "old" and [q.name for q in tmp_path.iterdir()] == ["a.txt"]


# ------------------------------------------------------------------------------ 2. SIGINT

def _interrupted_run(tmp_path, *args: str, after: float) -> tuple[Path, dict]:
    """Run ``flexmodal simulate ARGS --out DIR``, send SIGINT ``after`` s after its start line, and
    check the interrupted exit (130, no traceback, the stop on its own line); (DIR, summary)."""
    out = tmp_path / "DIR"
    cmd = [sys.executable, "-m", "flexmodal", "simulate", *args, "--out", str(out)]
    err = tmp_path / "stderr.txt"
    with open(err, "w") as fh:
        proc = subprocess.Popen(cmd, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
                                stdout=subprocess.PIPE, stderr=fh, text=True)
        try:
            # wait until the integration has started (robust on a loaded machine), then let it run
            # a little longer so there are samples to keep
            for _ in range(1200):
                if STARTED in err.read_text() or proc.poll() is not None:
                    break
                time.sleep(0.1)
            assert STARTED in err.read_text(), err.read_text()
            time.sleep(after)
            proc.send_signal(signal.SIGINT)
            proc.communicate(timeout=120)
        finally:
            if proc.poll() is None:
                proc.kill()
    text = err.read_text()
    assert proc.returncode == 130, text
    assert "Traceback" not in text
    lines = text.splitlines()
    assert any(ln.startswith("flexmodal simulate: interrupted at t = ") for ln in lines), text  # own line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    return out, summary


def test_sigint_keeps_results_so_far(tmp_path):
    out, summary = _interrupted_run(tmp_path, "--plant", "fd", "--dx", "0.0125", "--dt", "2e-5", "--t-final",
                                    "200", after=2.0)
    r = load_result(out / "results.npz")
    reached = summary["t_final_reached"]
    assert 0 < reached < 200 and r.t[-1] == reached
    # samples every dt_out = 0.01 s from 0 up to the time reached, all finite
    assert np.allclose(np.diff(r.t), 0.01, rtol=0, atol=1e-9) and r.t[0] == 0
    assert np.isfinite(r["theta"]).all() and r["w"].shape == (r.t.size, 51)
    assert json.loads((out / "manifest.json").read_text())["run"]["status"] == "interrupted"


def test_sigint_keeps_results_so_far_on_the_fast_path(tmp_path):
    """``--backend fast``: DOP853 runs in compiled calls of INTERRUPT_EVALS evaluations (~1 s here)
    and a Ctrl-C between them keeps the samples so far, as on the numpy path (exit 130, results,
    summary and manifest "interrupted")."""
    pytest.importorskip("numba")
    from flexmodal.fast.api import simulate_fast
    from flexmodal.scenario import paper_scenario

    simulate_fast(paper_scenario(n_modes=8, t_final=0.5))  # the kernels compiled (cached) before
    out, summary = _interrupted_run(tmp_path, "--backend", "fast", "--t-final", "40000", "--dt-out", "1",
                                    after=2.5)
    r = load_result(out / "results.npz")
    reached = summary["t_final_reached"]
    assert 0 < reached < 40000 and r.t[-1] == reached and r.meta["backend"] == "fast"
    assert np.allclose(np.diff(r.t), 1.0, rtol=0, atol=1e-9) and r.t[0] == 0
    assert np.isfinite(r["theta"]).all() and np.isfinite(r["V"]).all()
    assert json.loads((out / "manifest.json").read_text())["run"]["status"] == "interrupted"


# -------------------------------------------------------------------------------- 3. sizes

def test_size_estimate_refused_before_the_run():
    err = one_line_error(cli("simulate", "--n-x-out", "100000", "--dt-out", "1e-6", "--json"),
                         "MB", "--max-output-mb", "100000 x_out points")
    assert "4.807e+07 MB" in err  # 2e7 samples x (3 x 100000 + ...) x 8 bytes


@pytest.mark.parametrize("command", ["simulate", "check"])
def test_size_estimate_from_a_scenario_file(tmp_path, command):
    f = tmp_path / "big.toml"
    f.write_text("[solver]\nn_x_out = 100000\ndt_out = 1e-6\n")
    args = (("simulate", "--scenario", str(f), "--json") if command == "simulate"
            else ("scenario", "check", str(f)))
    one_line_error(cli(*args), "MB", "above the limit")


def test_huge_horizon_refused_and_limit_can_be_raised(tmp_path):
    f = tmp_path / "long.toml"
    f.write_text("t_final = 1e300\n")
    one_line_error(cli("scenario", "check", str(f)), "MB")
    f.write_text("[solver]\nn_x_out = 100000\n")
    r = cli("scenario", "check", str(f), "--max-output-mb", "1e5")
    assert r.returncode == 0 and "results about 4.81e+03 MB" in r.stdout, r.stderr


@pytest.mark.parametrize("plant, extra", [("modal", {"n_modes": 8}), ("modal", {"n_modes": 40}),
                                          ("fd", {"dx": 0.05})])
def test_size_estimate_bounds_the_real_result(plant, extra):
    """The estimate is an upper bound of the arrays a run really holds, and not far above."""
    from flexmodal.scenario import paper_scenario
    from flexmodal.simulate import simulate
    from flexmodal.sizes import estimate_size

    sc = paper_scenario(plant=plant, t_final=0.2, **extra)
    r = simulate(sc)
    held = sum(v.nbytes for v in r.signals.values())
    est = estimate_size(sc)
    assert r.signals["x_nodes"].size <= est.n_nodes
    # upper bound; at most 2x (the estimate also counts the states at the samples)
    assert held <= est.bytes <= 2 * held


# ------------------------------------------------------------ 4. RK4 on the modal plant

def test_rk4_amplification_radius():
    from flexmodal.rk4_limit import rk4_radius

    r = rk4_radius(np.array([np.pi, np.pi / 2]))
    # classical RK4: 2.7853 on the negative real axis, 2 sqrt(2) on the imaginary axis (grid 1e-4)
    assert r[0] == pytest.approx(2.78529, abs=2e-4) and r[1] == pytest.approx(2 * np.sqrt(2), abs=2e-4)


def test_rk4_modal_step_above_limit_refused():
    one_line_error(cli("simulate", "--dt", "0.05", "--json"), "dt=0.05", "RK4 stability limit")


def test_rk4_modal_limit_is_the_closed_loop_one():
    """Below the limit the run completes; the limit is set by the closed loop (|lambda| ~ 98 1/s),
    not the open-loop omega_N (1642 rad/s for N = 8, which would give 1.7 ms)."""
    from dataclasses import replace

    from flexmodal.closedloop import ClosedLoop
    from flexmodal.rk4_limit import SAFETY, closed_loop_rk4_limit
    from flexmodal.scenario import paper_scenario
    from flexmodal.simulate import build_plant, simulate

    sc = paper_scenario(t_final=0.5)
    lim, lam = closed_loop_rk4_limit(ClosedLoop(build_plant(sc), sc))
    assert 50 < lam < 200 and lim > 10 * 2 * np.sqrt(2) / build_plant(sc).modes.omega.max()
    r = simulate(replace(sc, solver=replace(sc.solver, method="rk4", dt=0.95 * SAFETY * lim)))
    assert r.status == "ok" and np.isfinite(r["u0"]).all()


# ------------------------------------------------------------------ 5. one folder, one run

def test_one_folder_one_run(tmp_path):
    out = tmp_path / "o"
    r = cli("simulate", "--t-final", "0.05", "--quiet", "--out", str(out))
    assert r.returncode == 0, r.stderr
    figs = sorted(p.name for p in out.glob("fig*.png"))
    assert len(figs) == 10
    first = json.loads((out / "manifest.json").read_text())
    assert set(first["files"]) == {"results.npz", "summary.json", *figs}
    assert set(first["files"].values()) == {first["run"]["id"]}
    # a second run into the same folder is refused, and leaves the folder as it was
    r = cli("simulate", "--plant", "fd", "--dx", "0.05", "--t-final", "0.05", "--quiet", "--out", str(out))
    one_line_error(r, "already holds another run", "--force")
    assert json.loads((out / "manifest.json").read_text()) == first
    # with --force and --no-figures the stale figures are removed, and the message says so
    r = cli("simulate", "--plant", "fd", "--dx", "0.05", "--t-final", "0.05", "--quiet", "--no-figures",
            "--force", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "figures" not in r.stdout and "results and summary in" in r.stdout
    assert not list(out.glob("fig*.png"))
    second = json.loads((out / "manifest.json").read_text())
    assert set(second["files"]) == {"results.npz", "summary.json"}
    assert second["run"]["id"] != first["run"]["id"]
    assert load_result(out / "results.npz").meta["plant"] == "fd"


# -------------------------------------------------------------- 6. last sample at t_final

@pytest.mark.parametrize("t_final", [0.015, 0.1, 0.123])
def test_last_sample_at_t_final(t_final):
    r = cli("simulate", "--t-final", str(t_final), "--json", "--quiet")
    s = json.loads(r.stdout)
    assert r.returncode == 0 and s["status"] == "ok"
    assert s["t_final_reached"] == t_final  # exactly: t_final is appended as the last sample


def test_sample_grid_unchanged_when_t_final_is_on_it():
    from flexmodal.simulate import sample_times

    # the old grid (linspace to round(t_final/dt_out) dt_out), bit for bit
    assert np.array_equal(sample_times(20.0, 0.01), np.linspace(0.0, 20.0, 2001))
    assert sample_times(0.015, 0.01).tolist() == [0.0, 0.01, 0.015]


# -------------------------------------------------------------- CLI consistency (7-9)

def test_simulate_accepts_beam_flags():
    r = cli("simulate", "--EI", "3", "--t-final", "0.05", "--json", "--quiet")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["status"] == "ok"


def test_simulate_beam_flag_changes_the_beam(tmp_path):
    out = tmp_path / "o"
    assert cli("simulate", "--EI", "3", "--m", "0.2", "--t-final", "0.02", "--quiet", "--no-figures",
               "--out", str(out)).returncode == 0
    beam = load_result(out / "results.npz").meta["scenario"]["beam"]
    assert beam["EI"] == 3.0 and beam["m"] == 0.2


def test_scenario_check_builtin_names():
    for name in ("paper", "paper-fd"):
        r = cli("scenario", "check", name)
        assert r.returncode == 0 and r.stdout.startswith(f"OK: {name}:"), r.stderr


@pytest.mark.parametrize("args, word", [(("--dx", "0.05"), "--dx"),
                                        (("--plant", "fd", "--modes", "4"), "--modes")])
def test_flag_that_does_not_apply_warns(args, word):
    r = cli("simulate", *args, "--t-final", "0.02", "--json", "--quiet")
    assert r.returncode == 0 and f"warning: {word}" in r.stderr and "does not apply" in r.stderr


def test_dt_with_adaptive_method_is_an_error():
    one_line_error(cli("simulate", "--dt", "1e-3", "--method", "LSODA", "--json"), "--dt", "LSODA")
