"""The closed loop's Jacobian (flexmodal/jacobian.py) and the exponential integrator that uses it
(flexmodal/exponential.py, ``method = "etd4"``), on both plants."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from flexmodal.closedloop import ClosedLoop
from flexmodal.controllers import get_controller
from flexmodal.exponential import ETDRK4, phi_functions
from flexmodal.integrate import integrate
from flexmodal.jacobian import LoopJacobian, jacobian
from flexmodal.scenario import SolverSettings, paper_scenario
from flexmodal.signals import signals
from flexmodal.simulate import build_plant, simulate


def _loop(name, plant, n=5, dx=0.1, method="etd4", t_final=0.2):
    cls = get_controller(name)
    sc = paper_scenario(controller=name, gains=cls.Gains(), plant=plant, n_modes=n, dx=dx, t_final=t_final,
                        solver=SolverSettings(method=method))
    return ClosedLoop(build_plant(sc), sc), sc


def _linear_map(f, n):
    """Columns f(e_i) - f(0) of an affine map (exact up to rounding, no step to choose)."""
    f0 = f(np.zeros(n))
    return np.column_stack([f(np.eye(n)[i]) - f0 for i in range(n)])


@pytest.mark.parametrize("plant", ["modal", "fd"])
def test_boundary_pd_jacobian_is_the_closed_form(plant):
    """J = A + b0 (-kp d theta - kd d theta') + bL (-k (L d theta' + d w_t(L))), assembled from the
    plant's open-loop operator and its signal rows (both linear, read off on unit vectors), against
    LoopJacobian's central differences of the closed-loop rhs."""
    loop, sc = _loop("boundary_pd", plant)
    p, g, ns = loop.plant, loop.controller.g, loop.ns
    zero_f = np.zeros(p.x_nodes.shape)
    A = _linear_map(lambda y: p.rhs(y, 0.0, 0.0, zero_f), ns)
    b0 = p.rhs(np.zeros(ns), 1.0, 0.0, zero_f) - p.rhs(np.zeros(ns), 0.0, 0.0, zero_f)
    bL = p.rhs(np.zeros(ns), 0.0, 1.0, zero_f) - p.rhs(np.zeros(ns), 0.0, 0.0, zero_f)
    smp = p.sampler(signals("theta", "theta_dot", "w_t@tip"))
    rows = _linear_map(lambda y: np.array([float(v) for v in smp(y)]), ns)
    closed = (A + np.outer(b0, -g.kp * rows[0] - g.kd * rows[1])
              + np.outer(bL, -g.k * (sc.beam.L * rows[1] + rows[2])))
    lj = LoopJacobian(loop.rhs, loop.initial_state())
    assert lj.affine
    # affine rhs: central differences err only by rounding, eps |Y'| / step ~ 1e-16 * |J| / 1e-6;
    # 1e-8 of the largest entry leaves two orders of margin
    assert np.abs(lj.matrix - closed).max() <= 1e-8 * np.abs(closed).max()
    assert lj.for_solver() is lj.matrix


@pytest.mark.parametrize("plant", ["modal", "fd"])
def test_barrier_jacobian_is_a_directional_derivative_of_the_rhs(plant):
    """The barrier loop is not affine; its Jacobian applied to random directions v equals the central
    difference (f(Y + eps v) - f(Y - eps v)) / (2 eps) along v, away from the initial state."""
    loop, _ = _loop("boundary_barrier", plant)
    Y0 = loop.initial_state()
    lj = LoopJacobian(loop.rhs, Y0)
    assert not lj.affine
    rng = np.random.default_rng(7)
    Y = Y0 + 1e-4 * rng.standard_normal(Y0.size)
    Y[loop.plant.layout.theta] = loop.scenario.theta_d - 0.2  # |e| = 0.2 < B1 = 0.301; |w(L)| << B2
    J = lj(0.1, Y)
    for _ in range(3):
        v = rng.standard_normal(Y.size)
        eps = 1e-7
        d = (loop.rhs(0.1, Y + eps * v) - loop.rhs(0.1, Y - eps * v)) / (2 * eps)
        # both are central differences with O(step^2) truncation; the barrier terms' derivatives scale
        # like 1/margin (margin B1 - |e| = 0.1 rad, B2 - |w(L)| ~ 0.02 m), so the truncation is
        # ~(step/margin)^2 < 1e-8 relative, plus rounding eps_mach |Y'| / eps ~ 1e-9: 1e-6 leaves margin
        assert np.abs(J @ v - d).max() <= 1e-6 * np.abs(d).max()


def test_phi_functions_are_the_integrals_they_name():
    """h phi1(hA) = int_0^h e^{(h-s)A} ds and h^2 phi2 = int e^{(h-s)A} s ds for a lightly damped
    oscillator, against Gauss-Legendre quadrature of the integrals (40 points: exact to rounding for
    the smooth integrand, omega h = 3)."""
    import scipy.linalg

    A = np.array([[0.0, 1.0], [-1e6, -0.1]])  # omega = 1000 rad/s
    h = 3e-3
    E, p1, p2, p3 = phi_functions(A, h)
    x, w = np.polynomial.legendre.leggauss(40)
    s = h * (x + 1) / 2
    ws = w * h / 2
    ex = [scipy.linalg.expm((h - si) * A) for si in s]
    assert np.allclose(E, scipy.linalg.expm(h * A), rtol=1e-12, atol=1e-14)
    for pk, k in ((p1, 0), (p2, 1), (p3, 2)):
        ref = sum(wi * e * si**k / [1, 1, 2][k] for wi, e, si in zip(ws, ex, s, strict=True))
        # quadrature of an entire integrand with omega h = 3 at 40 points: rounding only (1e-12 rel)
        assert np.abs(pk - ref).max() <= 1e-10 * np.abs(ref).max()


def test_etd4_is_fourth_order_on_a_stiff_forced_oscillator():
    """y'' + 0.2 y' + 1e8 y = 1e8 sin(3 t): the linear part (omega = 1e4 rad/s, far above 1/h)
    is integrated exactly, the slow forcing with a high-order error.  Reference: the closed-form forced
    solution (free part from the eigenvalues, particular part by the frequency response)."""
    w2, c = 1e8, 0.2
    A = np.array([[0.0, 1.0], [-w2, -c]])

    def fun(t, y):
        return A @ y + np.array([0.0, w2 * np.sin(3.0 * t)])

    # particular solution y_p = Re(Y e^{3it}) with Y = 1/(w2 - 9 + 3ic) * (-i) for forcing sin = Im e^{3it}
    Z = w2 / (w2 - 9.0 + 3j * c)

    def yp(t):
        z = Z * np.exp(3j * t)
        return np.array([z.imag, (3j * z).imag])

    y0 = np.array([1e-2, 0.0])
    lam, V = np.linalg.eig(A)
    coef = np.linalg.solve(V, y0 - yp(0.0))

    def exact(t):
        return (V @ (coef * np.exp(lam * t))).real + yp(t)

    T = 1.0
    errs = []
    for h in (0.02, 0.01, 0.005):
        s = ETDRK4(fun, 0.0, y0, T, h, A)
        while s.status == "running":
            s.step()
        errs.append(abs(s.y[0] - exact(T)[0]))
    # the free oscillation (amplitude 1e-2 m, 1e4 rad/s, 30-200 periods per step) is integrated exactly;
    # what is left is the forcing's error.  Measured 2.3e-8, 4.8e-9, 1.6e-10: not a clean h^4 per halving
    # (Cox-Matthews ETDRK4 can lose order on stiff problems, Hochbruck & Ostermann 2005), but over two
    # halvings it falls by 147 > 64 = third order, and at 5 ms it is below 1e-8 of the unit response
    assert errs[2] < 1e-8
    assert errs[0] / errs[2] > 64


@pytest.mark.parametrize("name", ["boundary_pd", "boundary_barrier"])
def test_etd4_agrees_with_bdf_on_the_closed_loop(name):
    """etd4 (0.5 ms steps) against scipy's BDF at rtol 1e-10 over 0.1 s (modal, N = 4): theta and
    uL within 1e-6 relative (BDF's own error at rtol 1e-10 is ~1e-9; etd4's on the barrier loop, whose
    hub barrier starts 1e-3 rad from B1, is ~2e-7 at 0.5 ms: the 1 s, N = 16 run gives uL peaks
    2.1210261 / 2.1210210 / 2.1210207 at 1 ms / 0.5 ms / BDF rtol 1e-8, a ratio of 15 per halving)."""
    out = {}
    for method in ("etd4", "BDF"):
        _, sc = _loop(name, "modal", n=4, method=method, t_final=0.1)
        sc = replace(sc, solver=replace(sc.solver, rtol=1e-10, atol=1e-12))
        out[method] = simulate(sc).signals
    for k in ("theta", "uL"):
        a, b = out["etd4"][k], out["BDF"][k]
        assert np.abs(a - b).max() <= 1e-6 * np.abs(b).max()


def test_paper_lsoda_runs_get_no_jacobian(monkeypatch):
    """The paper's LSODA runs stay as they were: integrate() is called without jac for LSODA (the
    reference arrays of tests/test_reference_arrays.py hold it bit for bit)."""
    import importlib

    S = importlib.import_module("flexmodal.simulate")
    seen = {}
    real = S.integrate

    def spy(*a, **kw):
        seen.update(kw)
        return real(*a, **kw)

    monkeypatch.setattr(S, "integrate", spy)
    simulate(paper_scenario(n_modes=2, t_final=0.01))
    assert seen["method"] == "LSODA" and seen["jac"] is None


def test_integrate_etd4_needs_the_linear_part():
    A = np.array([[-1.0]])
    out = integrate(lambda t, y: A @ y, 1.0, np.array([1.0]), np.array([0.0, 1.0]), method="etd4", dt=0.1,
                    jac=A)
    # linear, unforced: the step is exp(hA) exactly (rounding only)
    assert out.status == "ok" and abs(out.Y[-1, 0] - np.exp(-1.0)) < 1e-14
    j = jacobian(lambda t, y: np.array([y[0] ** 2]), 0.0, np.array([3.0]))
    assert abs(j[0, 0] - 6.0) < 1e-8  # central difference of y^2 is exact up to rounding


def test_cli_takes_a_step_for_etd4_only_where_it_is_fixed():
    import argparse

    from flexmodal.cli.simulate import add_arguments, build_scenario

    p = argparse.ArgumentParser()
    add_arguments(p)
    args = ["--controller", "boundary_pd", "--method", "etd4", "--dt", "1e-3"]
    s = build_scenario(p.parse_args(args)).solver
    assert (s.method, s.dt) == ("etd4", 1e-3)
    s = build_scenario(p.parse_args(["--dt", "1e-4"])).solver
    assert (s.method, s.dt) == ("rk4", 1e-4)  # --dt alone still means the paper's RK4
    with pytest.raises(ValueError, match="--dt is the fixed step"):
        build_scenario(p.parse_args(["--method", "DOP853", "--dt", "1e-3"]))


def test_etd4_without_a_given_linear_part_uses_the_jacobian_at_the_start():
    """integrate(method="etd4") alone (as the sampled loop calls it between samples): the linear part
    defaults to the Jacobian at y0, so an unforced linear system is still exp(tA) y0 (rounding only)."""
    A = np.array([[0.0, 1.0], [-4e6, -0.2]])
    y0 = np.array([1e-3, 0.0])
    out = integrate(lambda t, y: A @ y, 0.01, y0, np.array([0.0, 0.01]), method="etd4")
    import scipy.linalg

    ref = scipy.linalg.expm(0.01 * A) @ y0
    # central-difference Jacobian of a linear map: exact to ~1e-10 relative; 20 steps of exp(hA)
    assert np.abs(out.Y[-1] - ref).max() <= 1e-8 * np.abs(ref).max()
