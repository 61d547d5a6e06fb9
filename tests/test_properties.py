"""Property tests (hypothesis) of the modal model over random parameters."""

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from flexmodal import BeamParams
from flexmodal.modes import clamped_modes
from flexmodal.plant import galerkin_plant
from flexmodal.quadrature import gauss_rule

positive = st.floats(min_value=0.05, max_value=20.0, allow_nan=False)


@settings(max_examples=30, deadline=None)
@given(ratio=st.floats(min_value=0.0, max_value=10.0), rho=positive, L=st.floats(0.2, 5.0), EI=positive,
       n=st.integers(1, 30))
def test_modes_orthonormal_and_frequencies_increase(ratio, rho, L, EI, n):
    p = BeamParams(rho=rho, L=L, EI=EI, m=ratio * rho * L)
    ms = clamped_modes(p, n)
    assert np.all(np.diff(ms.omega) > 0) and ms.omega[0] > 0
    r = gauss_rule(200, L)
    ph = ms.shapes(r.x)
    tip = ms.shapes(L)[:, 0]
    G = (rho * ph * r.weights) @ ph.T + p.m * np.outer(tip, tip)
    # 200 Gauss nodes integrate products of modes up to beta L ~ 95 (n <= 30) to rounding
    assert np.abs(G - np.eye(n)).max() < 1e-10


@settings(max_examples=30, deadline=None)
@given(ratio=st.floats(min_value=0.0, max_value=10.0), rho=positive, L=st.floats(0.2, 5.0), EI=positive,
       I_h=positive, n=st.integers(1, 20))
def test_mass_spd_stiffness_psd_one_rigid_mode(ratio, rho, L, EI, I_h, n):
    p = BeamParams(rho=rho, L=L, EI=EI, I_h=I_h, m=ratio * rho * L)
    pl = galerkin_plant(p, n)
    M, K = pl.mass_matrix, pl.stiffness_matrix
    assert np.array_equal(M, M.T) and np.array_equal(K, K.T)
    assert np.linalg.eigvalsh(M).min() > 0
    kev = np.linalg.eigvalsh(K)
    assert np.sum(np.abs(kev) <= 1e-12 * kev.max()) == 1 and kev.min() >= 0
    # M positive definite means the hub inertia I_h is what remains after the beam: Schur complement
    schur = M[0, 0] - M[0, 1:] @ np.linalg.solve(M[1:, 1:], M[1:, 0])
    assert schur > 0 and schur <= M[0, 0]


@settings(max_examples=10, deadline=None)
@given(ratio=st.floats(min_value=0.0, max_value=10.0), I_h=st.floats(0.05, 5.0),
       theta_dot=st.floats(-2.0, 2.0), q0=st.floats(-0.01, 0.01))
@example(ratio=0.0, I_h=1.0, theta_dot=0.0, q0=5.960464477539063e-08)  # tiny state: atol must scale with it
def test_open_loop_energy_conserved(ratio, I_h, theta_dot, q0):
    p = BeamParams(I_h=I_h, m=ratio * 0.2)
    pl = galerkin_plant(p, 4)
    y0 = pl.initial_state(0.0, theta_dot)
    y0[1] = q0
    y0[2] = -q0 / 2
    E0 = pl.energy(y0)
    if E0 < 1e-12:
        return
    f = np.zeros(pl.rule.n)
    # atol 1e-12 of the state's own size: an absolute 1e-12 let a 6e-8 state (E0 2.4e-12 J) drift 3e-6
    sol = solve_ivp(lambda t, y: pl.rhs(y, 0.0, 0.0, f), (0.0, 1.0), y0, method="DOP853", rtol=1e-10,
                    atol=1e-12 * np.abs(y0).max())
    E = np.array([pl.energy(y) for y in sol.y.T])
    # DOP853 at rtol 1e-10 (atol below it relative to the state): local errors ~1e-10 accumulated
    # over <= ~1e3 steps
    assert np.abs(E / E0 - 1).max() < 1e-7
