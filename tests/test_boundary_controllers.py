"""The boundary controllers of issue #11 as registered plug-ins (flexmodal/controllers/boundary.py).

Fast checks of each "Must show" point run in the default suite on short horizons; the full paper
scenario (20 s) numbers are in docs/controllers.md and the report (marked ``slow`` here).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from flexmodal.controllers import get_controller
from flexmodal.scenario import SolverSettings, paper_scenario
from flexmodal.signals import signals
from flexmodal.simulate import build_plant, simulate
from flexmodal.summary import summarize

BOUNDARY = ("boundary_pd", "boundary_pd_shear", "boundary_pd_damped", "boundary_barrier", "paper_no_u")


def _scenario(name, plant="modal", n=4, dx=0.1, t_final=0.3, **kw):
    cls = get_controller(name)
    solver = SolverSettings(method=cls.solver_method or "LSODA")
    return paper_scenario(controller=name, gains=cls.Gains(), plant=plant, n_modes=n, dx=dx, t_final=t_final,
                          solver=solver, **kw)


def test_listed_by_the_cli(capsys):
    from flexmodal.cli import main

    assert main(["controllers", "--json"]) == 0
    recs = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert set(BOUNDARY) <= set(recs) and len(set(recs) - {"paper"}) >= 3
    assert recs["boundary_pd"]["inputs"] == ["u0", "uL"] and recs["boundary_pd"]["measures"] == [
        "theta", "theta_dot", "w_t@tip"]
    assert "w_xxx_t@tip" in recs["boundary_pd_shear"]["measures"]
    assert recs["boundary_barrier"]["states"] == [{"name": "phi0", "kind": "scalar"},
                                                  {"name": "phiL", "kind": "scalar"}]
    assert recs["boundary_barrier"]["constraints"] == ["theta", "w@tip"]
    assert recs["paper_no_u"]["inputs"] == ["u0", "uL"]
    # the paper keeps its own default integrator; the stiff boundary loops prefer etd4
    assert recs["paper"]["solver_method"] is None and recs["boundary_pd"]["solver_method"] == "etd4"


def test_cli_takes_the_preferred_method_only_when_none_is_given():
    import argparse

    from flexmodal.cli.simulate import add_arguments, build_scenario

    p = argparse.ArgumentParser()
    add_arguments(p)
    assert build_scenario(p.parse_args(["--controller", "boundary_pd"])).solver.method == "etd4"
    assert build_scenario(p.parse_args(["--controller", "boundary_pd", "--method", "LSODA"])).solver.method \
        == "LSODA"
    assert build_scenario(p.parse_args(["--controller", "paper"])).solver.method == "LSODA"
    assert build_scenario(p.parse_args([])).solver.method == "LSODA"


@pytest.mark.parametrize("plant", ["modal", "fd"])
def test_shear_rate_signal_is_the_time_derivative_of_the_shear(plant):
    """w_xxx_t@tip equals d/dt w_xxx@tip along the plant's own flow (central difference of the
    position rows along ydot: exact up to rounding, the reading being linear in the state)."""
    sc = _scenario("boundary_pd", plant=plant, n=6, dx=0.1)
    p = build_plant(sc)
    rng = np.random.default_rng(3)
    y = rng.standard_normal(p.n_states) * 1e-2
    ydot = p.rhs(y, 0.3, -0.2, np.zeros(p.x_nodes.shape))
    req = signals("w_xxx@tip", "w_xxx_t@tip", "w_t@tip", "w@tip")
    h = 1e-3
    plus, minus, here = p.sample(y + h * ydot, req), p.sample(y - h * ydot, req), p.sample(y, req)
    fd_rate = (plus["w_xxx_tip"] - minus["w_xxx_tip"]) / (2 * h)
    scale = abs(here["w_xxx_t_tip"]) + abs(fd_rate) + 1e-12
    assert here["w_xxx_t_tip"] != 0.0
    assert abs(fd_rate - here["w_xxx_t_tip"]) <= 1e-9 * scale  # linear: only rounding
    # the same construction gives w_t from w (the sampler's existing rate rows)
    w_rate = (plus["w_tip"] - minus["w_tip"]) / (2 * h)
    assert abs(w_rate - here["w_t_tip"]) <= 1e-9 * (abs(here["w_t_tip"]) + 1e-12)


@pytest.mark.parametrize("name", BOUNDARY[:4])
def test_plugin_runs_the_law_module_and_its_symbolic_form_is_the_same_law(name):
    """u0, uL of the plug-in at a random reading equal its symbolic() form evaluated there."""
    import sympy as sp
    from flexmodal.derivation.plant import P

    cls = get_controller(name)
    sc = _scenario(name)
    p = build_plant(sc)
    c = cls(sc, p.x_nodes, p.node_weights)
    rng = np.random.default_rng(5)
    y = rng.standard_normal(p.n_states) * 1e-3
    s = c.readings(p.sampler(c.measures)(y))
    z = (0.01, -0.02) if c.states else ()
    obs = c.observe(s, z)
    u0, uL = c.hub_torque(s, obs), c.tip_force(s, obs, 0.0)
    sym = cls.symbolic()
    g = c.g
    vals = {sp.Symbol(k, positive=True): v for k, v in vars(g).items() if k != "theta_d"}
    vals[sp.Symbol("theta_d", real=True)] = g.theta_d
    beam = sc.beam
    vals.update({P.L: beam.L, P.EI: beam.EI, P.m: beam.m, P.I_h: beam.I_h, P.theta: s.theta,
                 P.theta_dot: s.theta_dot, P.w_t_L: s.w_t_tip})
    if name == "boundary_pd_shear":
        vals.update({P.w_xxxL: s.w_xxx_tip, sp.Symbol("w_xxxtL", real=True): s.w_xxx_t_tip})
    if name == "boundary_barrier":
        vals.update({P.w_L: s.w_tip, P.d0_hat: obs.d0, P.dL_hat: obs.dL})
    for key, num in (("u0", u0), ("uL", uL)):
        ref = float(sym[key].subs(vals))
        assert abs(ref - float(num)) <= 1e-12 * (1 + abs(ref)), key  # same formula, rounding only


def test_claims_come_through_the_registry_and_verify_selects_them(capsys):
    from flexmodal.derivation.checks import STANDALONE_GROUPS, claim_groups

    from flexmodal.cli import main

    assert STANDALONE_GROUPS == ()
    specs = {owner: spec for owner, _g, spec in claim_groups()}
    for name in BOUNDARY:
        assert specs[name] == get_controller(name).claim_modules[0][1]
    assert main(["verify", "--controller", "boundary_pd", "--json"]) == 0
    got = [c["id"] for c in json.loads(capsys.readouterr().out)["claims"]]
    assert got == list(get_controller("boundary_pd").claims)
    # the paper's ids are not prefixed: selected by the registry's list
    assert main(["verify", "--controller", "paper", "--json"]) == 0
    got = {c["id"] for c in json.loads(capsys.readouterr().out)["claims"]}
    assert got == set(get_controller("paper").claims)
    for name in BOUNDARY:  # every declared id is produced by its claim module
        assert main(["verify", "--controller", name, "--json"]) == 0
        got = [c["id"] for c in json.loads(capsys.readouterr().out)["claims"]]
        assert got == list(get_controller(name).claims), name


@pytest.mark.parametrize("plant", ["modal", "fd"])
@pytest.mark.parametrize("name", BOUNDARY)
def test_simulates_on_both_plants(name, plant):
    r = simulate(_scenario(name, plant=plant))
    assert r.status == "ok", r.meta["message"]
    assert r.meta["controller"] == name
    assert ("u" in r.signals) == (name == "boundary_pd_damped")


@pytest.mark.parametrize("plant,sizes", [("modal", (16, 32)), ("fd", (0.05, 0.025))])
@pytest.mark.parametrize("name", ["boundary_pd", "boundary_barrier"])
def test_effort_converges_fast(name, plant, sizes):
    """Peaks of u0 and uL agree within 10 % between N = 16 and 32 (dx = 0.05 and 0.025); here over
    the first 0.2 s (where the peaks of the 20 s runs occur for u0; the slow test runs 20 s)."""
    peaks = []
    for s in sizes:
        kw = {"n": s} if plant == "modal" else {"dx": s}
        peaks.append(summarize(simulate(_scenario(name, plant=plant, t_final=0.2, **kw)))["peaks"])
    for k in ("u0", "uL"):
        assert abs(peaks[1][k] - peaks[0][k]) <= 0.10 * abs(peaks[0][k]), (k, peaks)


def test_paper_tip_effort_grows_fast():
    """The paper's law cancels the tip shear: peak uL grows more than 3x from N = 16 to 32 (like N^3)
    already over the first 0.05 s.  (For paper_no_u the first 1 s is not enough: its peak uL there is
    the t = 0 value 17.46 N at both N; see the slow test.)"""
    peaks = [summarize(simulate(_scenario("paper", n=n, t_final=0.05)))["peaks"]["uL"] for n in (16, 32)]
    assert peaks[1] > 3 * peaks[0], peaks


_NO_U_FINDING = ("measured (etd4, 20 s): paper_no_u peak uL 17.460603 N (N = 16) -> 17.460552 N (N = 32), "
                 "17.460545 N at dx = 0.05 and 0.025: the t = 0 value m L theta''(0); after 0.5 s 1.021 -> "
                 "1.026 N. Without u(x) the cancelled tip shear converges (docs/controllers.md)")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper", pytest.param("paper_no_u", marks=pytest.mark.xfail(
    strict=True, reason=_NO_U_FINDING))])
def test_paper_tip_effort_grows_on_the_paper_scenario(name):
    """Issue #11: over the 20 s paper scenario peak uL grows > 3x from N = 16 to 32 for the paper
    (docs/convergence.md: 56.1 -> 465 N) and, the issue expected, for paper_no_u.  Measured: it does not
    for paper_no_u (xfail, strict: the finding of docs/controllers.md stays checked)."""
    peaks = [summarize(simulate(_scenario(name, n=n, t_final=20.0)))["peaks"]["uL"] for n in (16, 32)]
    assert peaks[1] > 3 * peaks[0], peaks


@pytest.mark.slow
@pytest.mark.parametrize("plant,sizes", [("modal", (16, 32)), ("fd", (0.05, 0.025))])
@pytest.mark.parametrize("name", ["boundary_pd", "boundary_pd_shear", "boundary_barrier"])
def test_effort_converges_on_the_paper_scenario(name, plant, sizes):
    """The 20 s version of :func:`test_effort_converges_fast` (the issue's statement), with etd4:
    docs/controllers/effort.json holds the measured peaks (ratios within 0.1 % for boundary_pd and the
    barrier controller; see the page for boundary_pd_shear)."""
    peaks = []
    for s in sizes:
        kw = {"n": s} if plant == "modal" else {"dx": s}
        peaks.append(summarize(simulate(_scenario(name, plant=plant, t_final=20.0, **kw)))["peaks"])
    for k in ("u0", "uL"):
        assert abs(peaks[1][k] - peaks[0][k]) <= 0.10 * abs(peaks[0][k]), (k, peaks)


def test_shear_feedback_decays_at_least_at_the_certified_rate():
    """boundary_pd_shear without disturbances (N = 4, 3 s, etd4): the closed-loop energy
    E + kp e^2/2 decays at a fitted rate (1.5-3 s) of at least the certificate's lambda (V' <= -lambda V,
    V >= c E_cl), and at twice the largest real part of the loop's Jacobian (E ~ amplitude^2), to 2 %
    (the fit window still sees the second-slowest modes: at N = 8 over 2-20 s the two agree to 5e-4)."""
    from flexmodal.derivation.boundary import pds_certificate
    from flexmodal.verification.boundary_decay import measure

    from flexmodal.closedloop import ClosedLoop
    from flexmodal.jacobian import LoopJacobian

    r = measure("boundary_pd_shear", 4, t_final=3.0, window=(1.5, 3.0))
    assert r["status"] == "ok"
    lam = float(pds_certificate()["lambda"])
    sc = _scenario("boundary_pd_shear", n=4)
    loop = ClosedLoop(build_plant(sc), sc)
    top = np.linalg.eigvals(LoopJacobian(loop.rhs, loop.initial_state()).matrix).real.max()
    assert r["rate"] >= lam
    assert abs(r["rate"] - 2 * abs(top)) <= 0.02 * 2 * abs(top), (r["rate"], top)


@pytest.mark.slow
@pytest.mark.parametrize("plant", ["modal", "fd"])
def test_barrier_keeps_the_constraints_on_the_paper_scenario(plant):
    r = simulate(_scenario("boundary_barrier", plant=plant, n=8, dx=0.05, t_final=20.0))
    s = summarize(r)
    assert r.status == "ok" and s["margins"]["B1"] > 0 and s["margins"]["B2"] > 0, (r.status, s["margins"])


def test_linearised_spectra_agree_with_the_second_construction():
    """python-control's linearisation (saved, docs/controllers/linearised.json) and the central-difference
    closed-loop matrices of verification.boundary_spectrum (saved, spectrum.json) give the same largest
    real part for every boundary controller and N (two constructions of one matrix: 1e-6 relative covers
    the finite-difference steps of both), and N = 8 is recomputed here."""
    from flexmodal.derivation.controllers_report import LINEARISED, SPECTRUM
    from flexmodal.verification.compare import linearised_spectra

    lin = json.loads(LINEARISED.read_text())
    spec = json.loads(SPECTRUM.read_text())
    for name in BOUNDARY[:4]:
        for N in ("8", "16", "32", "64"):
            a, b = lin[name][N]["max_real"], spec["modal"][name][N]["max_real"]
            # barrier: nonlinear terms, so the two finite-difference steps differ at O((h/B2)^2): 1e-4
            rel = 1e-4 if name == "boundary_barrier" else 1e-6
            assert abs(a - b) <= rel * abs(b) + 1e-9, (name, N, a, b)
    again = linearised_spectra(("boundary_pd_shear", "paper_no_u"), n_modes=(8,))
    for name in again:  # recomputed = saved (same code, same machine arithmetic up to BLAS order)
        saved = lin[name]["8"]["max_real"]
        assert abs(again[name]["8"]["max_real"] - saved) <= 1e-9 * abs(saved)
    # the shear variant's rate beats the proof's lambda/2 (V quadratic: state ~ exp(-lambda t / 2))
    from flexmodal.derivation.boundary import pds_certificate

    lam = float(pds_certificate()["lambda"])
    assert all(v["max_real"] <= -lam / 2 for v in lin["boundary_pd_shear"].values())


def test_compare_metrics_of_one_short_run():
    """The comparison's metrics on a short run: margins are B - max|e| (independently recomputed), RMS
    below peak, the 2 % settling time None when the run ends outside the band."""
    from flexmodal.verification.compare import run_one, table

    m, r = run_one("boundary_pd", 4, t_final=0.2)
    s = r.signals
    assert m["margin_B1"] == pytest.approx(0.301 - np.abs(s["theta"] - 0.5).max(), abs=1e-15)
    assert m["margin_B2"] == pytest.approx(0.02 - np.abs(s["w_tip"]).max(), abs=1e-15)
    assert m["settling_time_s"] is None  # theta is still far from theta_d after 0.2 s
    for v in m["inputs"].values():
        assert 0 < v["rms"] <= v["peak"]
    assert set(m["inputs"]) == {"u0", "uL"}
    text = table({"runs": [m], "controllers": {"boundary_pd": {"measures": ["theta"], "n_hold": 3, "n": 4}}})
    assert "boundary_pd" in text and "claims hold 3/4" in text


@pytest.mark.parametrize("plant", ["modal", "fd"])
def test_barrier_keeps_the_constraints_fast(plant):
    """Over the first 1 s (the transient where w(L) peaks) B1 and B2 are kept with positive margins."""
    r = simulate(_scenario("boundary_barrier", plant=plant, n=8, dx=0.1, t_final=1.0))
    s = summarize(r)
    assert r.status == "ok" and s["margins"]["B1"] > 0 and s["margins"]["B2"] > 0, (r.status, s["margins"])
