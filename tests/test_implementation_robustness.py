"""The robustness study (``flexmodal robustness``): its metrics, the controllers it compares, and the
tables and figures of docs/implementation.md as the saved study (docs/robustness/)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexmodal.implementation import robustness as rob

ROOT = Path(__file__).resolve().parents[1]
SAVED = ROOT / "docs" / "robustness"
PAGE = ROOT / "docs" / "implementation.md"
HEADING = "## Study tables as produced\n"


def _study() -> dict:
    return json.loads((SAVED / "robustness.json").read_text())


def test_rms_is_scaled_skips_non_finite_entries_and_never_overflows():
    assert rob.rms([3.0, 4.0]) == pytest.approx(np.sqrt(12.5), rel=1e-15)  # closed form
    assert rob.rms([1e200, -1e200]) == pytest.approx(1e200, rel=1e-15)  # unscaled squares overflow
    assert rob.rms([np.nan, 2.0, np.inf]) == 2.0 and rob.rms([]) == 0.0 and rob.rms([0.0]) == 0.0


def test_controllers_are_every_registered_one_the_papers_first():
    from flexmodal.controllers import list_controllers

    names = rob.controllers()
    assert names[0] == "paper" and sorted(names) == sorted(list_controllers())
    assert rob.controllers(["boundary_pd", "paper"]) == ("boundary_pd", "paper")
    with pytest.raises(ValueError, match=r"--controllers: unknown controller\(s\) nope \(registered: "):
        rob.controllers(["nope"])


def test_boundary_pd_reads_no_model_parameter_but_L():
    """u0 = -kp e - kd theta', uL = -k (L theta' + w_t(L)): the controller's EI does not enter, so
    the mismatch axis leaves boundary_pd's run bit for bit unchanged (the paper's law, by contrast,
    cancels EI w_xxxx: tests/test_cli_implementation.py::test_mismatch_that_reaches_a_barrier_exits_1)."""
    cases = {c["value"]: c for c in rob.study_cases() if c["axis"] == "mismatch"}
    a, b = (rob.run_case("boundary_pd", cases[v], 0.1) for v in (0.8, 1.0))
    for k in ("tip_rms", "theta_rms", "effort_u0", "effort_uL"):
        assert a[k] == b[k], k


def test_a_diverging_digital_loop_is_flagged_with_its_time():
    """boundary_pd_shear cancels the tip shear EI w_xxx(L) and feeds back its rate: at Ts = 1 ms the
    N = 8 loop is unstable (omega_8 Ts = 1.64; docs/implementation.md), the tip passes |w(L)| = L
    within 0.1 s; the metrics stay finite (scaled RMS)."""
    case = next(c for c in rob.study_cases() if c["axis"] == "Ts" and c["value"] == 1e-3)
    row = rob.run_case("boundary_pd_shear", case, 0.1)
    assert row["diverged"] and 0 < row["t_diverged"] <= 0.1
    assert all(np.isfinite(row[k]) for k in ("tip_rms", "effort_u0", "effort_uL"))
    ok = rob.run_case("boundary_pd", case, 0.1)  # the plain PD at the same Ts does not diverge
    assert not ok["diverged"] and ok["t_diverged"] is None


def test_tables_mark_barriers_and_divergence():
    rows = [{"controller": "a", "axis": "Ts", "value": 1e-3, "seed": 0, "barrier": False, "diverged": True,
             "t_diverged": 0.04, "t_reached": 1.0, "tip_rms": 1e200, "theta_rms": 1.0, "effort_u0": 1.0,
             "effort_uL": 1.0, "effort_u": None},
            {"controller": "b", "axis": "Ts", "value": 1e-3, "seed": 0, "barrier": True, "diverged": False,
             "t_diverged": None, "t_reached": 0.5, "tip_rms": 2e-3, "theta_rms": 1.0, "effort_u0": 1.0,
             "effort_uL": 1.0, "effort_u": 3.0}]
    text = rob.pivot({"rows": rows, "controllers": ["a", "b"]})
    assert "| Ts | 0.001 | D at 0.04 s | 0.002 B |" in text and "1e+200" not in text
    assert "| a | Ts | 0.001 | 1 | 0% | 100% | 1 | - |" in rob.table({"rows": rows})  # no diverged numbers


# ---- the page: docs/implementation.md holds the saved study's tables and figures -----------------

def test_saved_tables_are_the_saved_study():
    assert (SAVED / "robustness_tables.md").read_text() == rob.tables(_study()) + "\n"


def test_page_reproduces_the_generated_tables_and_shows_the_figures():
    page = PAGE.read_text()
    section = page[page.index(HEADING) + len(HEADING):]
    assert section == (SAVED / "robustness_tables.md").read_text()
    for fig in ("fig_robustness_tip.png", "fig_robustness_effort.png", "fig_robustness_field.png"):
        assert f"](robustness/{fig})" in page and (SAVED / fig).stat().st_size > 10_000, fig


def test_saved_study_covers_every_controller_axis_and_seed():
    study = _study()
    from flexmodal.controllers import get_controller, list_controllers

    # the package's controllers (other tests register plug-ins of their own in this process)
    shipped = [n for n in list_controllers() if get_controller(n).__module__.startswith("flexmodal.")]
    assert sorted(study["controllers"]) == sorted(shipped) and not study["quick"]
    keys = {(r["controller"], r["axis"], r["value"], r["seed"]) for r in study["rows"]}
    assert len(keys) == len(study["rows"]) == len(study["controllers"]) * len(rob.study_cases())
    seeds = {r["seed"] for r in study["rows"] if r["axis"] == "noise" and r["value"] > 0}
    assert seeds == set(rob._FULL["seeds"]) and len(seeds) >= 3


def test_noise_reaches_the_efforts_as_the_rate_gains_predict():
    """docs/implementation.md: at nu = 10 (sigma_theta = sigma_w(L) = 1e-4, Ts = 1 ms) backward
    differences give rate noise sqrt(2) sigma / Ts on theta' and sqrt(2) sqrt(L^2 s_th^2 + s_w^2) / Ts on
    r_t(L); each law multiplies it by its rate gain and it adds in quadrature to the nu = 0 effort.
    Tolerance 4 % for the boundary laws (the other sensors' noise and the noise's effect on the
    trajectory are left out: measured 0.2-1.8 % off), 6 % for the paper's u0 (its curvature-derived
    terms add more: 5.1 % off)."""
    from flexmodal.laws.boundary import BarrierGains, PDGains
    from flexmodal.scenario import paper_scenario

    study = _study()
    Ts, s_th, s_w, L = 1e-3, 10 * rob.BASE_NOISE["theta"], 10 * rob.BASE_NOISE["w_tip"], 1.0
    v_th = np.sqrt(2) * s_th / Ts
    v_rt = np.sqrt(2) * np.hypot(L * s_th, s_w) / Ts
    pd, bb = PDGains(), BarrierGains()  # the defaults the study runs
    I_h, m = paper_scenario().beam.I_h, paper_scenario().beam.m  # kg m^2, kg
    gains = {"boundary_pd": (pd.kd, pd.k), "boundary_pd_damped": (pd.kd, pd.k),
             "boundary_barrier": (bb.kd + bb.k1 * I_h, bb.k + bb.k2 * m), "paper": (16.5, None)}

    def mean(name, nu, key):
        return np.mean([r[key] for r in study["rows"]
                        if r["controller"] == name and r["axis"] == "noise" and r["value"] == nu])

    for name, (g0, gL) in gains.items():
        tol = 0.06 if name == "paper" else 0.04
        assert mean(name, 10, "effort_u0") == pytest.approx(np.hypot(mean(name, 0, "effort_u0"), g0 * v_th),
                                                            rel=tol), name
        if gL is not None:
            assert mean(name, 10, "effort_uL") == pytest.approx(
                np.hypot(mean(name, 0, "effort_uL"), gL * v_rt), rel=tol), name
