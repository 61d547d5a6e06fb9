"""``flexmodal simulate`` with sensor and actuator models: the issue's "Must show" commands."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "flexmodal", *args], capture_output=True, text=True,
                          cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=300)


NOISY = ("simulate", "--sample-period", "1e-3", "--noise-std", "theta=1e-5", "--t-final", "0.3",
         "--sample-times", "0,0.1,0.2,0.3", "--json", "--quiet")


def _summary(*extra):
    r = cli(*NOISY, *extra)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_seed_reproduces_the_samples_and_another_seed_changes_them():
    a, b, c = _summary("--seed", "1"), _summary("--seed", "1"), _summary("--seed", "2")
    assert a["samples"] == b["samples"]
    assert a["samples"]["theta"][1:] != c["samples"]["theta"][1:]
    assert a["samples"]["theta"][0] == c["samples"]["theta"][0]  # t = 0: the true initial state


def test_saturate_uL_on_the_paper_scenario():
    r = cli("simulate", "--saturate", "uL=5", "--json", "--quiet")
    assert "Traceback" not in r.stderr
    s = json.loads(r.stdout)
    assert (r.returncode, s["status"]) in ((0, "ok"), (1, "barrier_violated"))
    assert 0.0 <= s["saturation"]["uL"] <= 1.0
    assert s["peaks"]["uL"] <= 5.0 * (1 + 1e-12)


@pytest.mark.parametrize("args, words", [
    (("--noise-std", "tehta=1e-3", "--sample-period", "1e-3"), ("--noise-std", "tehta", "allowed: theta")),
    (("--noise-std", "theta=1e-3"), ("sample_period > 0",)),
    (("--saturate", "uX=1"), ("--saturate", "allowed: u0, uL, u")),
    (("--saturate", "uL=-1"), ("--saturate uL", "> 0")),
    (("--saturate", "uL"), ("NAME=VALUE",)),
    (("--sample-period", "-1"), ("--sample-period",)),
    (("--seed", "-3"), ("--seed",)),
    (("--model", "EJ=1"), ("--model", "allowed: rho, L, EI")),
])
def test_bad_options_are_one_line_usage_errors(args, words):
    r = cli("simulate", "--t-final", "0.01", "--json", *args)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and r.stderr.count("\n") == 1, r.stderr
    for w in words:
        assert w in r.stderr, (w, r.stderr)


def test_scenario_sections_round_trip(tmp_path):
    from flexmodal.scenario_file import dump_scenario, load_scenario

    text = """
[sensors]
sample_period = 1e-3
velocity = "exact"
seed = 4
strain_gauges = [0.1, 0.3, 0.5, 0.7, 0.9]
[sensors.noise_std]
theta = 1e-5
w_xx = 1e-3
[actuators]
patches = 4
[actuators.saturation]
uL = 5.0
[actuators.lag]
u0 = 0.01
[controller.model]
EI = 1.8
"""
    p = tmp_path / "s.toml"
    p.write_text(text)
    sc = load_scenario(p)
    assert sc.sensors.sample_period == 1e-3 and dict(sc.sensors.noise_std) == {"theta": 1e-5, "w_xx": 1e-3}
    assert sc.actuators.patches == 4 and dict(sc.actuators.lag) == {"u0": 0.01}
    assert sc.model_beam.EI == 1.8 and sc.beam.EI == 2.0
    p2 = tmp_path / "s2.toml"
    p2.write_text(dump_scenario(sc))
    assert load_scenario(p2).to_dict() == sc.to_dict()
    from flexmodal.scenario_file import scenario_from_dict

    d = sc.to_dict()  # the dict form keeps the controller's name beside its model
    assert d["controller"] == "paper" and d["controller_model"] == {"EI": 1.8}
    assert scenario_from_dict(d).to_dict() == d
    p.write_text("[sensors]\nsample_perod = 1e-3\n")
    with pytest.raises(ValueError, match=r"unknown key 'sensors.sample_perod' \(allowed: sample_period"):
        load_scenario(p)
    p.write_text("[controller.model]\nEI = -1.0\n")
    with pytest.raises(ValueError, match="controller.model: EI must be"):
        load_scenario(p)


def test_a_singular_law_stops_names_the_signal_keeps_results_and_exits_1(tmp_path):
    """Deflection noise of 1e-4 m at the nodes: the measured |w| exceeds B3 next to the clamped root
    (B3 = 9.1e-6 m at the first node), the barrier law is singular there."""
    r = cli("simulate", "--sample-period", "1e-3", "--noise-std", "w_nodes=1e-4", "--seed", "1",
            "--t-final", "0.1", "--json", "--quiet", "--out", str(tmp_path), "--no-figures")
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    s = json.loads(r.stdout)
    assert s["status"] == "non_finite"
    assert "signal u is not finite" in s["message"] and "barrier law is singular" in s["message"]
    assert (tmp_path / "results.npz").exists()  # the results so far are kept


def test_mismatch_that_reaches_a_barrier_exits_1():
    r = cli("simulate", "--model", "EI=2.2", "--t-final", "0.5", "--json", "--quiet")
    s = json.loads(r.stdout)
    assert r.returncode == 1 and s["status"] == "barrier_violated" and s["violation"]["bound"] == "B3"


@pytest.mark.slow
def test_robustness_quick_json(tmp_path):
    """The command end to end on three controllers (paper_no_u's continuous mismatch runs are the
    slow part of the full study and add nothing to this check)."""
    r = cli("robustness", "--quick", "--json", "--quiet", "--out", str(tmp_path),
            "--controllers", "paper,boundary_pd,boundary_pd_shear")
    assert r.returncode == 0, r.stderr
    study = json.loads(r.stdout)
    assert study["controllers"] == ["paper", "boundary_pd", "boundary_pd_shear"]
    axes = {row["axis"] for row in study["rows"]}
    assert axes == {"noise", "Ts", "mismatch"}
    assert all(0 <= row["t_reached"] <= study["t_final"] + 1e-9 for row in study["rows"])
    # the shear law's digital loop at Ts = 1 ms diverges (docs/implementation.md), the PD's does not
    ts1 = {row["controller"]: row for row in study["rows"] if row["axis"] == "Ts" and row["value"] == 1e-3}
    assert ts1["boundary_pd_shear"]["diverged"] and not ts1["boundary_pd"]["diverged"]
    for name in ("robustness.csv", "robustness_tables.md", "fig_robustness_tip.png",
                 "fig_robustness_effort.png", "fig_robustness_field.png"):
        assert (tmp_path / name).exists(), name


# ---- the sensor and actuator options that were TOML-only: one CLI run per flag (in process: fast) ----

FAST = ("simulate", "--t-final", "0.05", "--modes", "4", "--dt-out", "1e-3", "--json", "--quiet",
        "--no-figures", "--force")
TS = 1e-3


def _run_main(tmp_path, *extra):
    """``flexmodal simulate`` in this process (the CLI's main()); the saved result."""
    from flexmodal.cli import main
    from flexmodal.results import load_result

    assert main([*FAST, "--out", str(tmp_path), *extra]) == 0
    return load_result(tmp_path / "results.npz")


def test_quantise_flag_rounds_the_encoder_readings(tmp_path):
    r = _run_main(tmp_path, "--sample-period", str(TS), "--quantise", "theta=1e-3")
    assert r.meta["sensors"]["quantisation"] == {"theta": 1e-3}
    k = r["theta_meas"] / 1e-3
    assert np.abs(k - np.round(k)).max() < 1e-9  # multiples of the step up to the division's rounding
    assert 0 < np.abs(r["theta_meas"] - r["theta"]).max() <= 0.5e-3 * (1 + 1e-12)  # |error| <= q/2


def test_delay_flag_delays_every_reading_by_k_samples(tmp_path):
    r = _run_main(tmp_path, "--sample-period", str(TS), "--delay", "3")
    assert r.meta["sensors"]["delay"] == 3
    # noise-free readings are the true signal three samples late (dt_out = Ts: one output per sample);
    # theta is a state (exactly equal); w(L) is a row of modal values times the state, evaluated by the
    # sensor's and the output's samplers in different summation orders (rtol 1e-12, atol 1e-15 m)
    assert np.array_equal(r["theta_meas"][3:], r["theta"][:-3])
    assert np.allclose(r["w_tip_meas"][3:], r["w_tip"][:-3], rtol=1e-12, atol=1e-15)
    assert not np.allclose(r["w_tip_meas"][2:], r["w_tip"][:-2], rtol=1e-6, atol=0)  # not 2 samples


def test_velocity_flag_selects_rate_sensors_or_backward_differences(tmp_path):
    ex = _run_main(tmp_path / "e", "--sample-period", str(TS), "--velocity", "exact")
    bw = _run_main(tmp_path / "b", "--sample-period", str(TS), "--velocity", "backward")
    assert ex.meta["sensors"]["velocity"] == "exact" and bw.meta["sensors"]["velocity"] == "backward"
    assert np.array_equal(ex["theta_dot_meas"], ex["theta_dot"])  # a rate sensor reads the state's rate
    # a backward difference is (theta_k - theta_{k-1}) / Ts: compare with the readings themselves
    # (rtol 1e-9: one subtraction and division of O(1) floats)
    bd = np.diff(bw["theta_meas"]) / TS
    assert np.allclose(bw["theta_dot_meas"][1:], bd, rtol=1e-9, atol=1e-12)


def test_strain_gauges_flag_serves_the_spatial_derivatives_from_a_spline(tmp_path):
    gauges = ",".join(f"{x:g}" for x in np.linspace(0.05, 0.95, 10))
    r = _run_main(tmp_path, "--sample-period", str(TS), "--strain-gauges", gauges)
    assert r.meta["sensors"]["strain_gauges"] == pytest.approx(np.linspace(0.05, 0.95, 10), abs=1e-12)
    direct = _run_main(tmp_path / "d", "--sample-period", str(TS))  # w_xx(0) read by a root gauge
    # the same plant states (the loop is the same up to the readings' O(h^2) spline error), so the
    # readings differ by that error: w_xx at the root is extrapolated by the spline, not read
    diff = np.abs(r["w_xx_root_meas"][1:] - direct["w_xx_root_meas"][1:])
    assert diff.max() > 1e-9 * np.abs(direct["w_xx_root_meas"]).max()


def test_deflection_flag_takes_w_from_the_gauges(tmp_path):
    r = _run_main(tmp_path, "--sample-period", str(TS), "--strain-gauges", "0.1,0.3,0.5,0.7,0.9",
                  "--deflection", "strain")
    assert r.meta["sensors"]["deflection"] == "strain"
    pt = _run_main(tmp_path / "p", "--sample-period", str(TS), "--strain-gauges", "0.1,0.3,0.5,0.7,0.9")
    # a point sensor reads w(L) exactly (up to the samplers' summation order: rtol 1e-12, atol 1e-15 m);
    # the double integral of the gauges' spline does not
    assert np.allclose(pt["w_tip_meas"], pt["w_tip"], rtol=1e-12, atol=1e-15)
    assert not np.allclose(r["w_tip_meas"][1:], r["w_tip"][1:], rtol=1e-6, atol=0)


def test_rate_limit_flag_bounds_the_change_per_sample(tmp_path):
    r = _run_main(tmp_path, "--sample-period", str(TS), "--rate-limit", "u0=5")
    assert r.meta["actuators"]["rate_limit"] == {"u0": 5.0}
    steps = np.abs(np.diff(r["u0"]))
    assert steps.max() <= 5.0 * TS * (1 + 1e-9)  # 5 N m/s x 1 ms; 1e-9: float rounding of the clip
    assert steps.max() >= 5.0 * TS * (1 - 1e-9)  # and the limit is active (the command jumps faster)


def test_lag_flag_filters_the_hub_torque(tmp_path):
    r = _run_main(tmp_path, "--sample-period", str(TS), "--lag", "u0=0.01")
    assert r.meta["actuators"]["lag"] == {"u0": 0.01}
    a = np.exp(-TS / 0.01)  # exact ZOH discretisation of tau y' + y = u
    # rtol/atol 1e-12: the recursion is evaluated in the same floats
    assert np.allclose(r["u0"][1:], a * r["u0"][:-1] + (1 - a) * r["u0_cmd"][:-1], rtol=1e-12, atol=1e-12)


def test_patches_flag_makes_u_piecewise_constant(tmp_path):
    r = _run_main(tmp_path, "--patches", "4")  # also on the continuous loop (Ts = 0)
    x = r["x_nodes"]
    for j in range(4):
        sel = (x >= j / 4) & (x < (j + 1) / 4)
        assert sel.any() and np.ptp(r["u"][:, sel], axis=1).max() == 0.0  # one value per patch, exactly
    assert np.ptp(r["u"][-1]) > 0  # and the patches differ (the field is not constant)


@pytest.mark.parametrize("args, words", [
    (("--quantise", "theta=1e-3"), ("--quantise", "--sample-period")),
    (("--sample-period", "1e-3", "--quantise", "thet=1"), ("--quantise", "allowed: theta")),
    (("--sample-period", "1e-3", "--quantise", "theta=-1"), ("--quantise theta", ">= 0")),
    (("--sample-period", "1e-3", "--delay", "x"), ("--delay", "integer >= 0")),
    (("--sample-period", "1e-3", "--delay", "-1"), ("--delay", "integer >= 0")),
    (("--velocity", "fast"), ("--velocity", "backward, exact")),
    (("--sample-period", "1e-3", "--strain-gauges", "0.1,abc"), ("--strain-gauges", "positions in m")),
    (("--sample-period", "1e-3", "--strain-gauges", "0.1,2"), ("--strain-gauges", "[0, L = 1] m")),
    (("--sample-period", "1e-3", "--strain-gauges", "0.5"), ("--strain-gauges", "at least 2")),
    (("--sample-period", "1e-3", "--deflection", "strain"), ("--deflection strain", "--strain-gauges")),
    (("--deflection", "lines"), ("--deflection", "point, strain")),
    (("--sample-period", "1e-3", "--rate-limit", "u0=0"), ("--rate-limit u0", "> 0")),
    (("--sample-period", "1e-3", "--rate-limit", "uX=1"), ("--rate-limit", "allowed: u0, uL, u")),
    (("--lag", "u0=0.01"), ("--lag", "--sample-period")),
    (("--sample-period", "1e-3", "--lag", "u0=-1"), ("--lag u0", "> 0")),
    (("--patches", "-2"), ("--patches", "integer >= 0")),
    (("--patches", "2.5"), ("--patches", "integer >= 0")),
])
def test_bad_sensor_and_actuator_flags_are_one_line_usage_errors(args, words, capsys):
    from flexmodal.cli import main

    assert main([*FAST, *args]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    for w in words:
        assert w in err, (w, err)


def test_robustness_unknown_controller_is_a_usage_error(capsys):
    from flexmodal.cli import main

    assert main(["robustness", "--controllers", "paper,nope", "--quick"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--controllers" in err and "nope" in err and "boundary_pd" in err, err
    assert main(["robustness", "--controllers", ",", "--quick"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--controllers needs at least one name" in err, err


# ---- the "Must show" reliability points on a registered boundary controller -------------------------

def _main_json(capsys, *args):
    from flexmodal.cli import main

    rc = main(list(args))
    out = capsys.readouterr().out
    return rc, json.loads(out)


def test_boundary_controller_seed_reproduces_the_samples_and_another_seed_changes_them(capsys):
    """As test_seed_reproduces_the_samples_and_another_seed_changes_them, for boundary_barrier (its
    laws and observer read the noisy encoder, its rate by backward differences)."""
    args = ("simulate", "--controller", "boundary_barrier", "--sample-period", "1e-3", "--noise-std",
            "theta=1e-5", "--t-final", "0.3", "--sample-times", "0,0.1,0.2,0.3", "--json", "--quiet")
    (ra, a), (rb, b), (rc, c) = (_main_json(capsys, *args, "--seed", s) for s in ("1", "1", "2"))
    assert ra == rb == rc == 0
    assert a["samples"] == b["samples"]
    assert a["samples"]["theta"][1:] != c["samples"]["theta"][1:]
    assert a["samples"]["theta"][0] == c["samples"]["theta"][0]  # t = 0: the true initial state


@pytest.mark.parametrize("ts", ["0", "1e-3"])
def test_boundary_controller_saturated_tip_force_is_reported(ts, capsys):
    """boundary_barrier's tip force peaks at 2.1 N on the paper scenario (20 s), so its own limit of
    interest is lower: uL <= 0.5 N is active over the first 0.3 s on the continuous loop and on the
    digital one; the run ends ok or with a barrier report, and saturation.uL is a fraction."""
    rc, s = _main_json(capsys, "simulate", "--controller", "boundary_barrier", "--saturate", "uL=0.5",
                       "--sample-period", ts, "--t-final", "0.3", "--json", "--quiet")
    assert (rc, s["status"]) in ((0, "ok"), (1, "barrier_violated"))
    assert 0.0 < s["saturation"]["uL"] <= 1.0
    assert s["peaks"]["uL"] <= 0.5 * (1 + 1e-12)  # the clip is exact; 1e-12 for the float compare
