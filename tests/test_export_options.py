"""plant_ss options (issue 15, points 18-20): clamped hub, modal damping, patch inputs,
point sensors, each against a closed form or a second method; the open-loop tip-force problem."""

from dataclasses import replace

import control
import numpy as np
import pytest

from flexmodal import PAPER_BEAM
from flexmodal.export import plant_ss
from flexmodal.modes import clamped_beta_L, clamped_modes
from flexmodal.plant import galerkin_plant

P = PAPER_BEAM


def test_default_call_unchanged():
    """The old call gives the old matrices (rebuilt here from the plant as the old code did)."""
    N = 6
    pl = galerkin_plant(P, N)
    n = pl.n_dof
    Minv = np.linalg.inv(pl.mass_matrix)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ pl.stiffness_matrix, np.zeros((n, n))]])
    Bq = pl.input_matrix[:, :2]
    B = np.vstack([np.zeros((n, 4)), np.hstack([Minv @ Bq, Minv @ Bq])])
    sys = plant_ss(P, N)
    assert np.array_equal(sys.A, A) and np.array_equal(sys.B, B)
    assert sys.input_labels == ["u0", "uL", "d0", "dL"]
    assert sys.output_labels == ["theta", "theta_dot", "w_tip", "tip_position", "w_xx0"]


# ------------------------------------------------------------------------------ damping

def test_damped_poles_left_half_plane_except_rigid_pair():
    poles = plant_ss(P, 8, damping=0.01).poles()
    rigid = np.abs(poles) < 1e-4  # the rigid double pole at 0 (Jordan block: ~sqrt(eps |A|))
    assert rigid.sum() == 2
    assert (poles[~rigid].real < 0).all()


@pytest.mark.parametrize("hub", ["free", "clamped"])
def test_damped_real_parts_are_minus_zeta_omega(hub):
    N = 8
    zeta = np.linspace(0.005, 0.05, N)
    poles = plant_ss(P, N, hub=hub, damping=zeta).poles()
    pl = galerkin_plant(P, N)
    om = pl.free_hub_omegas() if hub == "free" else pl.modes.omega
    up = poles[poles.imag > 1e-3]
    up = up[np.argsort(np.abs(up))]
    # closed form: -zeta Omega + i Omega sqrt(1 - zeta^2); 1e-8 relative: eigvals of a 18x18
    # matrix whose entries span omega_N^2 / omega_1 ~ 1e6
    np.testing.assert_allclose(up.real, -zeta * om, rtol=1e-8)
    np.testing.assert_allclose(up.imag, om * np.sqrt(1 - zeta**2), rtol=1e-9)


def test_damping_bad_input():
    with pytest.raises(ValueError, match="damping"):
        plant_ss(P, 4, damping=[0.1, 0.2])
    with pytest.raises(ValueError, match="damping must be a finite number >= 0"):
        plant_ss(P, 4, damping=-0.1)


# -------------------------------------------------------------------------------- clamped

def test_clamped_poles_are_clamped_tip_mass_frequencies():
    N = 8
    poles = plant_ss(P, N, hub="clamped").poles()
    z = clamped_beta_L(N, P.m / (P.rho * P.L))  # roots of the frequency equation
    om = (z / P.L) ** 2 * np.sqrt(P.EI / P.rho)
    np.testing.assert_allclose(np.sort(poles.imag[poles.imag > 0]), om, rtol=1e-9)
    assert np.abs(poles.real).max() < 1e-9 * om.max()


def test_clamped_without_tip_mass_textbook_root():
    q = replace(P, m=0.0)
    poles = plant_ss(q, 3, hub="clamped").poles()
    w1 = np.sort(poles.imag[poles.imag > 0])[0]
    # beta_1 L = 1.8751040687 for the clamped-free beam (textbook value, 10 digits)
    assert w1 == pytest.approx(1.8751040687**2 * np.sqrt(q.EI / q.rho) / q.L**2, rel=1e-9)


def test_clamped_names():
    sys = plant_ss(P, 4, hub="clamped")
    assert sys.input_labels == ["uL", "dL"] and sys.output_labels == ["w_tip", "w_xx0"]
    assert sys.state_labels[0] == "q1" and sys.nstates == 8
    with pytest.raises(ValueError, match="hub must be 'free' or 'clamped'"):
        plant_ss(P, 4, hub="pinned")


# -------------------------------------------------------------------------------- patches

@pytest.mark.parametrize("hub", ["free", "clamped"])
def test_full_patch_equals_sum_of_node_forces(hub):
    """u[0:L] = 1 N/m gives the generalised forces of the plant's distributed-force quadrature
    (input_matrix columns 2.. = samples times Gauss weights) with every node force at 1 N/m."""
    N = 8
    pl = galerkin_plant(P, N)
    sys = plant_ss(P, N, hub=hub, patches=[(0.0, P.L)], plant=pl)
    assert sys.input_labels[-1] == "u[0:1]"
    Q = pl.input_matrix[:, 2:].sum(axis=1)
    n = pl.n_dof if hub == "free" else N
    M = pl.mass_matrix if hub == "free" else np.eye(N)
    Bcol = np.asarray(sys.B)[n:, -1]
    expected = np.linalg.solve(M, Q if hub == "free" else Q[1:])
    np.testing.assert_allclose(Bcol, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_patches_add_up_and_hub_moment_closed_form():
    N = 6
    pl = galerkin_plant(P, N)
    M = pl.mass_matrix
    sys = plant_ss(P, N, patches=[(0.0, 0.3), (0.3, 1.0), (0.0, 1.0), (0.2, 0.7)], plant=pl)
    Bq = M @ np.asarray(sys.B)[N + 1:, 4:]  # generalised forces of the patches
    np.testing.assert_allclose(Bq[:, 0] + Bq[:, 1], Bq[:, 2], rtol=0, atol=1e-13)
    # hub row: int_a^b x dx = (b^2 - a^2) / 2
    assert Bq[0, 3] == pytest.approx((0.7**2 - 0.2**2) / 2, rel=1e-13)
    # mode rows: int_a^b phi_i by a dense trapezoid rule (second method), 1e-7 relative
    x = np.linspace(0.2, 0.7, 20001)
    np.testing.assert_allclose(Bq[1:, 3], np.trapezoid(pl.modes.shapes(x), x, axis=1), rtol=1e-7, atol=1e-9)


def test_patch_bad_input():
    with pytest.raises(ValueError, match="a < b"):
        plant_ss(P, 4, patches=[(0.5, 0.5)])
    with pytest.raises(ValueError, match="patch end b"):
        plant_ss(P, 4, patches=[(0.5, 2.0)])


# -------------------------------------------------------------------------------- sensors

def test_sensor_named_w_of_x():
    sys = plant_ss(P, 8, sensors=[0.5])
    assert "w(0.5)" in sys.output_labels


@pytest.mark.parametrize("hub", ["free", "clamped"])
def test_w_sensor_equals_plant_field(hub):
    N = 8
    pl = galerkin_plant(P, N)
    xs = [0.0, 0.25, 0.5, 1.0]
    sys = plant_ss(P, N, hub=hub, sensors=xs, plant=pl)
    rng = np.random.default_rng(0)
    y = rng.standard_normal(2 * (N + 1))
    if hub == "clamped":
        y[0] = y[N + 1] = 0.0
        state = np.delete(y, [0, N + 1])
    else:
        state = y
    out = np.asarray(sys.C) @ state
    w, _ = pl.field(y, np.array(xs))
    got = [out[sys.output_labels.index(f"w({x:g})")] for x in xs]
    np.testing.assert_allclose(got, w, rtol=1e-13, atol=1e-15)


def test_curvature_sensor_matches_finite_differences_of_w():
    N, h = 4, 1e-3
    x0 = 0.4
    sys = plant_ss(P, N, sensors=[x0 - h, x0, x0 + h, f"w_xx({x0})"])
    C = np.asarray(sys.C)
    k = [sys.output_labels.index(s) for s in (f"w({x0 - h:g})", f"w({x0:g})", f"w({x0 + h:g})", "w_xx(0.4)")]
    fd = (C[k[0]] - 2 * C[k[1]] + C[k[2]]) / h**2
    # central second difference: error h^2/12 w'''' ~ (beta_4 h)^2 / 12 ~ 1e-5 of the scale
    np.testing.assert_allclose(fd, C[k[3]], rtol=0, atol=1e-4 * np.abs(C[k[3]]).max())


def test_sensor_bad_input():
    with pytest.raises(ValueError, match="sensor x"):
        plant_ss(P, 4, sensors=[1.5])
    with pytest.raises(ValueError, match="sensor must be"):
        plant_ss(P, 4, sensors=["v(0.5)"])


# ---------------------------------------------------------------- open-loop tip-force problem

def duhamel_tip(params, n_modes, t, w_f=3.0):
    """w(L, t) of the clamped tip-mass cantilever under uL = sin(w_f t) from rest, by modal
    superposition with Duhamel's integral in closed form:
    q_i = phi_i(L) (sin(w_f t) - (w_f / omega_i) sin(omega_i t)) / (omega_i^2 - w_f^2)."""
    m = clamped_modes(params, n_modes)
    phiL = m.shapes(params.L)[:, 0]
    om = m.omega[:, None]
    q = phiL[:, None] * (np.sin(w_f * t) - w_f / om * np.sin(om * t)) / (om**2 - w_f**2)
    return phiL @ q


@pytest.mark.parametrize("N", [8, 16])
def test_open_loop_tip_force_against_duhamel(N):
    t = np.arange(0, 1001) * 0.01
    sys = plant_ss(P, N, hub="clamped")
    u = np.zeros((2, t.size))
    u[0] = np.sin(3 * t)
    r = control.forced_response(sys, t, u)
    w = r.outputs[sys.output_labels.index("w_tip")]
    ref = duhamel_tip(P, N, t)
    # forced_response interpolates the sampled input between samples (h = 10 ms): an input error
    # ~ (3 h)^2 / 8 ~ 1e-4 near the 3 rad/s forcing; measured 7.5e-5 of max |w| for N = 8 and 16
    assert np.abs(w - ref).max() < 1.5e-4 * np.abs(ref).max()


def test_balanced_truncation_error_bounds():
    """Balanced truncation obeys its Hankel bound, and the H-infinity norm (slycot) agrees with
    a dense frequency grid through the resonances (second method)."""
    pytest.importorskip("slycot")
    full = plant_ss(P, 16, hub="clamped", damping=0.02)
    G = full[0, 0]
    hsv = control.hsvd(G)
    for r in (4, 8):
        bal = control.balred(G, r, method="truncate")
        e = control.norm(G - bal, p="inf")
        assert e <= 2 * hsv[r:].sum() * (1 + 1e-6)  # the textbook bound 2 sum of the tail
        mod = plant_ss(P, r // 2, hub="clamped", damping=0.02)[0, 0]
        # a geometric grid of relative spacing 5e-4 over 0.1 .. 1e4 rad/s: every peak is within
        # 2.5e-4 (relative) of a sample, where a resonance of damping zeta = 0.02 has dropped by about
        # (2.5e-4 / zeta)^2 / 2 = 8e-5 of its height (half-power width 2 zeta = 4 %): 1e-3
        om = np.geomspace(0.1, 1e4, int(np.log(1e5) / 5e-4) + 1)
        grid = np.abs((G - mod)(1j * om)).max()
        assert grid == pytest.approx(control.norm(G - mod, p="inf"), rel=1e-3)
