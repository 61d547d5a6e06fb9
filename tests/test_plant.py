import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexmodal import PAPER_BEAM, BeamParams
from flexmodal.measurements import Measurements
from flexmodal.plant import galerkin_plant


@pytest.fixture(scope="module")
def plant():
    return galerkin_plant(PAPER_BEAM, 8)


def test_mass_matrix_structure(plant):
    p = PAPER_BEAM
    M = plant.mass_matrix
    assert np.allclose(M, M.T, atol=0)
    assert np.linalg.eigvalsh(M).min() > 0
    assert M[0, 0] == pytest.approx(p.I_h + p.rho * p.L**3 / 3 + p.m * p.L**2, rel=1e-15)
    assert np.abs(M[1:, 1:] - np.eye(8)).max() < 1e-13
    # independent identity (integration by parts): omega_i^2 c_i = EI phi_i''(0)
    phi2_0 = plant.modes.shapes(0.0, 2)[:, 0]
    np.testing.assert_allclose(plant.coupling * plant.modes.omega**2, p.EI * phi2_0, rtol=1e-12)


def test_input_maps_generalised_forces(plant):
    """Virtual work of a uniform load f and a tip force equals the input map's output."""
    p = PAPER_BEAM
    B = plant.input_matrix
    f = np.full(plant.rule.n, 3.0)
    Q = B @ np.concatenate([[0.0, 0.0], f])
    assert Q[0] == pytest.approx(3.0 * p.L**2 / 2, rel=1e-13)  # int x f dx
    Qt = B @ np.concatenate([[0.0, 2.0], np.zeros(plant.rule.n)])
    assert Qt[0] == pytest.approx(2.0 * p.L)


def test_measurements_reconstruct_field(plant):
    rng = np.random.default_rng(0)
    y = rng.normal(size=plant.n_states)
    m = plant.measure(y)
    assert isinstance(m, Measurements)
    w, wt = plant.field(y, m.x)
    np.testing.assert_allclose(m.w, w, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(m.w_t, wt, rtol=1e-13, atol=1e-15)
    # The derivative readings against a second method, not the same modal sums: differentiate a degree-40
    # Chebyshev interpolant of the deflection field(y, x) itself (spectrally accurate for this analytic
    # field).  Measured relative errors 6.0e-10 (w_xxxx, max over nodes), 1.6e-12 (w_xx(0)), 9.6e-11
    # (w_xxx(L)); tolerances 1e-8, 1e-10, 1e-9 (~ 10x: the interpolant's rounding amplified by the k-th
    # derivative, ~ eps deg^(2k)).
    from numpy.polynomial import chebyshev as cheb

    L, deg = PAPER_BEAM.L, 40
    xc = L / 2 * (1 - np.cos(np.pi * np.arange(deg + 1) / deg))
    coef = cheb.chebfit(2 * xc / L - 1, plant.field(y, xc)[0], deg)

    def deriv(k, x):
        return cheb.chebval(2 * np.asarray(x) / L - 1, cheb.chebder(coef, k)) * (2 / L) ** k

    np.testing.assert_allclose(m.w_xxxx, deriv(4, m.x), rtol=0, atol=1e-8 * np.abs(m.w_xxxx).max())
    assert m.w_xx_0 == pytest.approx(float(deriv(2, 0.0)), rel=1e-10)
    assert m.w_xxx_L == pytest.approx(float(deriv(3, L)), rel=1e-9)
    assert m.r_t_L == pytest.approx(PAPER_BEAM.L * y[9] + float(plant.field(y, [1.0])[1][0]))


def test_initial_state_projects_a_mode_exactly(plant):
    ms = plant.modes
    y = plant.initial_state(0.2, 0.1, w0=lambda x: 0.01 * ms.shapes(x)[2])
    assert y[0] == 0.2 and y[plant.n_dof] == 0.1
    np.testing.assert_allclose(y[1:9], 0.01 * np.eye(8)[2], atol=1e-14)


def test_rhs_is_affine_in_forces(plant):
    rng = np.random.default_rng(1)
    y = rng.normal(size=plant.n_states)
    f1, f2 = rng.normal(size=(2, plant.rule.n))
    z = np.zeros(plant.n_states)
    lhs = plant.rhs(y, 1.0 + 2.0, 0.5 - 1.0, f1 + f2) - plant.rhs(y, 1.0, 0.5, f1)
    rhs = plant.rhs(z, 2.0, -1.0, f2) - plant.rhs(z, 0.0, 0.0, 0 * f2)
    np.testing.assert_allclose(lhs, rhs, atol=1e-12)


def test_open_loop_energy_conserved_to_integrator_tolerance(plant):
    y0 = plant.initial_state(0.0, 0.3, w0=lambda x: 0.01 * x**2)
    sol = solve_ivp(lambda t, y: plant.rhs(y, 0.0, 0.0, np.zeros(plant.rule.n)), (0, 2), y0,
                    method="DOP853", rtol=1e-11, atol=1e-13)
    E = np.array([plant.energy(y) for y in sol.y.T])
    # DOP853 local error ~ rtol per step, accumulated over ~1e3 steps: 1e-8 relative
    assert np.abs(E / E[0] - 1).max() < 1e-8


def test_reaction_form_residual_vanishes_as_N_grows():
    """Eq. (1) holds on solutions of the continuum; in the Galerkin model the residual
    I_h theta'' - EI w_xx(0) - f0 is a Parseval tail (see flexmodal.plant) and must shrink
    with N.  Load: uniform distributed force, zero state."""
    p = PAPER_BEAM
    res = []
    for N in (2, 4, 8, 16, 32):
        pl = galerkin_plant(p, N)
        y = np.zeros(pl.n_states)
        f = np.full(pl.rule.n, 1.0)
        ydot = pl.rhs(y, 0.0, 0.0, f)
        th_dd = pl.theta_ddot(ydot)
        m = pl.measure(y)
        res.append(abs(p.I_h * th_dd - p.EI * m.w_xx_0))
    res = np.array(res)
    assert np.all(np.diff(np.log(res)) < 0)
    rates = -np.diff(np.log(res)) / np.log(2)
    # c_i ~ i^-2 and Q_i = int phi_i f ~ i^-1 for a load that violates the BCs: the tail
    # sum_{i>N} c_i Q_i ~ N^-2 (docs/modal-model.md); measured 1.99 at N = 16 -> 32
    # asymptotic rate 2; the next term of the tail is O(1/N) relative: 1.99 at N = 16 -> 32
    assert rates[-1] == pytest.approx(2.0, abs=0.03)


def test_m0_plant_builds():
    pl = galerkin_plant(BeamParams(m=0.0), 3)
    assert pl.free_hub_omegas().shape == (3,)


def test_field_shapes_are_kept_and_are_the_fresh_ones():
    """``field`` keeps the mode shapes of the last point sets (the compiled path asks for x_out once
    per block of samples): the values are those of a fresh evaluation, the kept matrix is read-only,
    and at most 8 point sets are kept."""
    plant = galerkin_plant(PAPER_BEAM, 6)
    y = np.random.default_rng(4).standard_normal((plant.n_states, 3))
    x = np.linspace(0.0, PAPER_BEAM.L, 11)
    first = plant.field(y, x)
    again = plant.field(y, x.copy())  # equal points, another array: kept
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a, b)
    P = plant.modes.shapes(x, 2).T
    np.testing.assert_array_equal(plant.field(y, x, derivative=2)[0], P @ y[1:plant.n_dof])
    kept = plant._shapes_at(x, 0)
    assert not kept.flags.writeable and kept is plant._shapes_at(x.copy(), 0)
    for k in range(12):
        plant.field(y, x * (1 - 0.01 * k))
    assert len(plant._shapes_cache) <= 8
