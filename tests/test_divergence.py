"""The divergence guard (flexmodal.divergence): a run whose deflection reaches divergence_limit * L stops
with status "diverged", names the signal and the time, keeps its samples and exits 1.

Two diverging loops:

* sampled: boundary_pd_shear at Ts = 10 ms, N = 8 (its digital loop is unstable for Ts >= 1 ms: the
  delayed cancellation of EI w_xxx(L) becomes a force at omega_N; docs/implementation.md). Without the
  guard it grows to ~1e240 and never produces a non-finite number;
* continuous: a plug-in with positive tip-velocity feedback uL = +k r_t(L): it supplies the power
  k r_t(L)^2 >= 0, so the energy grows and the loop is unstable whatever the plant order.

The reference for "what the guard keeps" is the same run with the guard out of reach
(divergence_limit = 1e300): the guard only reads the state, so the samples before the stop must be
bit-identical to it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace

import numpy as np
import pytest

from flexmodal.controllers import Controller
from flexmodal.scenario import SolverSettings, paper_scenario
from flexmodal.signals import signals
from flexmodal.simulate import simulate

FAR = 1e300  # a divergence limit no run reaches: the run without the guard


@dataclass(frozen=True)
class _AntiGains:
    """Gain of the destabilising tip feedback."""

    k: float = field(default=20.0, metadata={"doc": "N s/m, positive tip-velocity feedback, >= 0"})

    def check(self, strict: bool = False) -> None:
        """No conditions to check."""


class _AntiDamping(Controller):
    """PD hub torque, and a tip force that pumps energy in: uL = +k (L theta_dot + w_t(L))."""

    name = "test-anti-damping"
    Gains = _AntiGains
    measures = signals("theta", "theta_dot", "w_t@tip")
    inputs = ("u0", "uL")

    def hub_torque(self, s, obs):
        return -4.0 * (s.theta - self.scenario.theta_d) - 3.0 * s.theta_dot

    def tip_force(self, s, obs, theta_ddot):
        return self.gains.k * (self.params.L * s.theta_dot + s.w_t_tip)


@pytest.fixture()
def anti():
    from flexmodal.controllers import register, unregister

    register(_AntiDamping)
    try:
        yield _AntiDamping.name
    finally:
        unregister(_AntiDamping.name)


def _with_limit(sc, limit):
    return replace(sc, solver=replace(sc.solver, divergence_limit=limit))


def _sampled(t_final=0.3):
    from flexmodal.controllers import get_controller

    sc = paper_scenario(controller="boundary_pd_shear", gains=get_controller("boundary_pd_shear").Gains(),
                        t_final=t_final, n_modes=8)
    return replace(sc, sensors=replace(sc.sensors, sample_period=0.01))


def _continuous(name, plant="modal"):
    return paper_scenario(controller=name, gains=_AntiGains(), t_final=1.0, n_modes=4, plant=plant, dx=0.1)


def _check_stop(r, ref, L):
    """r stopped where |w| first reaches L; its samples before the stop are ref's, bit for bit."""
    assert r.status == "diverged" and r.meta["message"].startswith("diverged: signal w ")
    d = r.meta["divergence"]
    assert d["signal"] == "w" and d["limit"] == L and d["t"] == pytest.approx(r.t[-1], abs=1e-12)
    assert f"t = {d['t']:.6g} s" in r.meta["message"]
    # the stop is located on the crossing: |w| = L there (Brent's method in t to 1e-12 s; the deflection
    # moves at most ~1e3 m/s here, so 1e-6 m is generous), and every earlier sample is inside the limit
    assert abs(d["w"]) == pytest.approx(L, abs=1e-6)
    assert np.abs(r["w"][:-1]).max() < L
    n = r.t.size - 1  # the samples before the stop, on the same grid as the unguarded run's
    np.testing.assert_array_equal(r.t[:n], ref.t[:n])
    for k in ("theta", "w_tip", "w", "uL"):
        np.testing.assert_array_equal(r[k][:n], ref[k][:n])
    # the unguarded run does leave the model's range, just after the located time: its first sample
    # beyond L is the first output sample after the stop (or the stop lies exactly on a sample)
    beyond = np.flatnonzero(np.abs(ref["w"]).max(axis=1) > L)
    assert beyond.size and ref.t[beyond[0] - 1] <= d["t"] <= ref.t[beyond[0]]
    return d


def test_sampled_loop_that_diverges_stops_names_the_signal_and_keeps_its_samples():
    sc = _sampled()
    ref = simulate(_with_limit(sc, FAR))
    # without the guard nothing is non-finite: the loop grows far beyond the beam and reports ok
    assert ref.status == "ok" and np.all(np.isfinite(ref["w"])) and np.abs(ref["w_tip"]).max() > 1e3
    r = simulate(sc)
    d = _check_stop(r, ref, sc.beam.L)
    assert 0.0 < d["t"] < sc.t_final and r.meta["n_samples"] == r.t.size


def test_continuous_loop_that_diverges_stops_names_the_signal_and_keeps_its_samples(anti):
    sc = _continuous(anti)
    ref = simulate(_with_limit(sc, FAR))
    assert ref.status == "ok" and np.abs(ref["w_tip"]).max() > sc.beam.L
    r = simulate(sc)
    _check_stop(r, ref, sc.beam.L)


def test_the_limit_is_a_setting_and_scales_the_stop(anti):
    sc = _continuous(anti)
    r_half = simulate(_with_limit(sc, 0.5))
    r_one = simulate(sc)
    assert r_half.status == r_one.status == "diverged"
    half, one = r_half.meta["divergence"], r_one.meta["divergence"]
    assert half["limit"] == 0.5 and abs(half["w"]) == pytest.approx(0.5, abs=1e-6) and half["t"] < one["t"]


def test_fd_plant_is_guarded_too(anti):
    sc = _continuous(anti, plant="fd")
    r = simulate(sc)
    assert r.status == "diverged" and abs(r.meta["divergence"]["w"]) == pytest.approx(1.0, abs=1e-6)


def test_guard_on_samples_from_elsewhere_stops_at_the_first_one_beyond():
    """truncate_diverged (finish() applies it to the compiled path's samples) against a hand-made outcome."""
    from flexmodal.divergence import DeflectionGuard, truncate_diverged
    from flexmodal.integrate import IntegrationOutcome
    from flexmodal.simulate import build_plant

    sc = paper_scenario(n_modes=4)
    plant = build_plant(sc)
    g = DeflectionGuard(plant, sc.beam.L, 1.0)
    y = np.zeros(plant.n_states)
    tip_rows = plant.signal_rows(0, "tip")[0]
    y[plant.layout.position] = tip_rows / (tip_rows @ tip_rows)  # w(L) = 1 exactly in the first mode mix
    Y = np.array([0.5 * y, 0.9 * y, 1.5 * y, 3.0 * y])
    out = IntegrationOutcome(np.array([0.0, 0.1, 0.2, 0.3]), Y, "ok", None, "completed", 0)
    cut = truncate_diverged(out, g)
    assert cut.status == "diverged" and cut.t.tolist() == [0.0, 0.1, 0.2] and cut.event["t"] == 0.2
    assert truncate_diverged(replace(out, Y=Y[:2], t=out.t[:2]), g).status == "ok"


def test_default_limit_does_not_trigger_on_the_paper_scenario():
    """The paper's deflections are millimetres: |w| <= 2 B2-ish, far from L = 1 m."""
    r = simulate(paper_scenario(t_final=1.0))
    assert r.status == "ok" and r.meta["divergence"] is None
    assert np.abs(r["w"]).max() < 1e-2 * r.meta["scenario"]["beam"]["L"]


@pytest.mark.parametrize("value", [0, -1.0, float("inf"), float("nan"), True, "1"])
def test_bad_limit_is_a_clear_error(value):
    with pytest.raises(ValueError, match=r"^divergence_limit must be"):
        SolverSettings(divergence_limit=value)


def test_bad_limit_in_a_scenario_file_names_the_key():
    from flexmodal.scenario_file import parse_scenario

    with pytest.raises(ValueError, match="divergence_limit"):
        parse_scenario("[solver]\ndivergence_limit = -2.0\n")
    assert parse_scenario("[solver]\ndivergence_limit = 0.25\n").solver.divergence_limit == 0.25


@pytest.mark.parametrize("Ts", [0.0, 0.01])
def test_initial_deflection_beyond_the_limit_is_refused(anti, Ts):
    from flexmodal.scenario import InitialConditions

    sc = replace(_continuous(anti), initial=InitialConditions(w0_modes=(2e-3,)))  # w(L, 0) = 2 mm
    sc = replace(sc, sensors=replace(sc.sensors, sample_period=Ts))
    with pytest.raises(ValueError, match=r"initial deflection .* = 0.002 m .* solver.divergence_limit"):
        simulate(_with_limit(sc, 1e-3))  # limit 1 mm


def _cli_run(tmp_path, capsys, scenario, *flags):
    from flexmodal.cli import main
    from flexmodal.scenario_file import dump_scenario

    f = tmp_path / "s.toml"
    f.write_text(dump_scenario(scenario))
    out = tmp_path / "out"
    code = main(["simulate", "--scenario", str(f), "--json", "--no-figures", "--out", str(out), *flags])
    cap = capsys.readouterr()
    return code, json.loads(cap.out), cap.err, out


@pytest.mark.parametrize("kind", ["sampled", "continuous"])
def test_cli_exits_1_with_a_one_line_reason_and_writes_its_files(kind, tmp_path, capsys, request):
    from flexmodal.results import load_result

    sc = _sampled() if kind == "sampled" else _continuous(request.getfixturevalue("anti"))
    code, summary, err, out = _cli_run(tmp_path, capsys, sc)
    assert code == 1
    lines = err.strip().splitlines()
    reason = [ln for ln in lines if "diverged" in ln]
    assert len(reason) == 1 and "signal w" in reason[0] and "t = " in reason[0]
    assert summary["status"] == "diverged" and summary["divergence"]["signal"] == "w"
    assert summary["t_final_reached"] == pytest.approx(summary["divergence"]["t"])
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "results.npz", "summary.json"]
    back = load_result(out / "results.npz")
    assert back.status == "diverged" and back.t[-1] == pytest.approx(summary["divergence"]["t"])
    assert np.all(np.isfinite(back["w"]))  # never a NaN
    assert json.loads((out / "manifest.json").read_text())["run"]["status"] == "diverged"


def test_cli_bad_limit_is_a_one_line_usage_error(tmp_path, capsys):
    from flexmodal.cli import main

    f = tmp_path / "bad.toml"
    f.write_text("[solver]\ndivergence_limit = 0\n")
    assert main(["simulate", "--scenario", str(f), "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'solver.divergence_limit'" in err[0] and "> 0" in err[0]
