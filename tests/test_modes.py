"""Clamped-free tip-mass modes: references independent of the code under test.

* the published m = 0 roots (beta_n L to 10 digits),
* a Chebyshev-collocation eigen-solve written here (second method) for m > 0,
* the textbook cosh/cos form evaluated in 200-digit arithmetic (mpmath) for mode 100.
"""

import mpmath
import numpy as np
import pytest
import scipy.linalg

from flexmodal import PAPER_BEAM, BeamParams
from flexmodal.modes import clamped_beta_L, clamped_frequency_function, clamped_modes
from flexmodal.quadrature import gauss_rule

PUBLISHED_M0 = [1.875104069, 4.694091133, 7.854757438, 10.99554073, 14.13716839]


def test_m0_roots_match_published_table():
    z = clamped_beta_L(5, 0.0)
    # the table has 10 significant digits: agreement to half an ulp of the last digit
    np.testing.assert_allclose(z, PUBLISHED_M0, rtol=0, atol=6e-9)


@pytest.mark.parametrize("mu", [0.0, 3.0, 10.0])
def test_roots_solve_equation_to_1e10_relative_up_to_N100(mu):
    z = clamped_beta_L(100, mu)
    assert np.all(np.diff(z) > 2.5)  # simple, separated roots (~pi apart)
    # refine each root in 50-digit arithmetic (equation divided by cosh z) and compare
    mpmath.mp.dps = 50
    for zi in z[[0, 1, 9, 49, 99]]:
        f = lambda s: 1 / mpmath.cosh(s) + mpmath.cos(s) + mu * s * (  # noqa: E731
            mpmath.cos(s) * mpmath.tanh(s) - mpmath.sin(s))
        ref = mpmath.findroot(f, mpmath.mpf(zi))
        assert abs(float((zi - ref) / ref)) < 1e-10


def _chebyshev_clamped_omegas(p: BeamParams, n: int = 28) -> np.ndarray:
    """Independent second method: Chebyshev collocation of EI Y'''' = omega^2 rho Y with
    Y(0)=Y'(0)=Y''(L)=0 and EI Y'''(L) = -omega^2 m Y(L) (generalised eigenproblem)."""
    k = np.arange(n + 1)
    t = np.cos(np.pi * k / n)
    c = np.where((k == 0) | (k == n), 2.0, 1.0) * (-1.0) ** k
    X = np.tile(t, (n + 1, 1)).T
    dX = X - X.T
    D = np.outer(c, 1 / c) / (dX + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    D = D * (2.0 / p.L)  # x = L (t + 1) / 2, so d/dx = (2/L) d/dt; t=1 <-> x=L (row 0)
    D2, D3 = D @ D, D @ D @ D
    D4 = D2 @ D2
    A = p.EI * D4.copy()
    B = p.rho * np.eye(n + 1)
    iL, i0 = 0, n
    rows = {i0: np.eye(n + 1)[i0], 1: D[i0], n - 1: D2[iL]}
    for r, v in rows.items():
        A[r] = v
        B[r] = 0.0
    A[iL] = p.EI * D3[iL]
    B[iL] = -p.m * np.eye(n + 1)[iL]
    lam = scipy.linalg.eigvals(A, B)
    lam = lam[np.isfinite(lam)].real
    return np.sqrt(np.sort(lam[lam > 1e-8]))


@pytest.mark.parametrize("m", [0.0, 0.6, 2.0])
def test_tip_mass_frequencies_against_chebyshev(m):
    p = BeamParams(m=m)
    ref = _chebyshev_clamped_omegas(p)[:5]
    om = clamped_modes(p, 5).omega
    # 28 Chebyshev points: spectral truncation error < 1e-11 for modes 1-5, but D4 is
    # conditioned like n^8 ~ 4e11, so rounding limits the lowest eigenvalue: measured floor
    # 0.4e-8 (m=0) .. 1.6e-8 (m=2) for n = 24..32.  5e-8 is that floor with margin 3; a wrong
    # boundary condition or frequency equation shows up at 1e-3 or more.
    np.testing.assert_allclose(om, ref, rtol=5e-8)


def test_orthonormal_with_tip_to_1e10_for_N50():
    p = PAPER_BEAM
    ms = clamped_modes(p, 50)
    r = gauss_rule(400, p.L)  # independent of the rule used for normalisation
    ph = ms.shapes(r.x)
    tip = ms.shapes(p.L)[:, 0]
    G = (p.rho * ph * r.weights) @ ph.T + p.m * np.outer(tip, tip)
    d2 = ms.shapes(r.x, 2)
    K = (p.EI * d2 * r.weights) @ d2.T
    assert np.abs(G - np.eye(50)).max() < 1e-10
    assert np.abs(K / np.outer(ms.omega, ms.omega) - np.eye(50)).max() < 1e-10


def test_shapes_satisfy_boundary_conditions():
    p = PAPER_BEAM
    ms = clamped_modes(p, 30)
    scale = ms.beta ** np.arange(5)[:, None]  # derivative k scales like beta^k
    a = ms.all_shapes(np.array([0.0, p.L]))[..., :] / scale[..., None]
    assert np.abs(a[0, :, 0]).max() < 1e-12 and np.abs(a[1, :, 0]).max() < 1e-12
    assert np.abs(a[2, :, 1]).max() < 1e-12
    # tip: EI phi'''(L) = -omega^2 m phi(L)
    lhs = p.EI * ms.shapes(p.L, 3)[:, 0]
    rhs = -(ms.omega**2) * p.m * ms.shapes(p.L)[:, 0]
    np.testing.assert_allclose(lhs, rhs, rtol=1e-10)


def test_mode_100_accurate_against_200_digit_textbook_form():
    """The cos/cosh form loses ~beta L / ln 10 = 136 digits at mode 100 in double precision;
    evaluated in 200-digit arithmetic (mpmath) it is a valid reference for shape ratios."""
    p = PAPER_BEAM
    ms = clamped_modes(p, 100)
    mu = p.tip_mass_ratio
    mpmath.mp.dps = 200
    f = lambda s: 1 / mpmath.cosh(s) + mpmath.cos(s) + mu * s * (  # noqa: E731
        mpmath.cos(s) * mpmath.tanh(s) - mpmath.sin(s))
    z = mpmath.findroot(f, mpmath.mpf(ms.beta[-1] * p.L))
    sigma = (mpmath.cosh(z) + mpmath.cos(z)) / (mpmath.sinh(z) + mpmath.sin(z))

    def ref(x, k):
        s = z * x
        ch, c, sh, sn = mpmath.cosh(s), mpmath.cos(s), mpmath.sinh(s), mpmath.sin(s)
        d = [(ch - c) - sigma * (sh - sn), (sh + sn) - sigma * (ch - c),
             (ch + c) - sigma * (sh + sn), (sh - sn) - sigma * (ch + c)]
        return d[k % 4] * z**k  # derivative w.r.t. x/L, times L^k

    xs = np.array([0.013, 0.25, 0.5, 0.77, 0.999])
    tip_num = ms.shapes(p.L)[-1, 0]
    tip_ref = ref(mpmath.mpf(1), 0)
    for k in range(5):
        num = ms.shapes(xs, k)[-1] * p.L**k / tip_num / ms.beta[-1] ** k
        refv = np.array([float(ref(mpmath.mpf(float(x)), k) / tip_ref / z**k) for x in xs])
        # the shape ratio is O(1..40); double-precision evaluation of an O(300)-rad argument
        # costs ~300 eps relative in the phase, so 1e-11 absolute is the honest tolerance
        assert np.abs(num - refv).max() < 1e-11 * max(1.0, np.abs(refv).max()), k


def test_frequency_function_is_scaled_not_overflowing():
    z = np.array([1.0, 100.0, 700.0, 1000.0])
    v = clamped_frequency_function(z, 2.0)
    assert np.all(np.isfinite(v))


def test_bad_arguments():
    with pytest.raises(ValueError, match="n_modes"):
        clamped_modes(PAPER_BEAM, 0)
    with pytest.raises(ValueError, match="derivative"):
        clamped_modes(PAPER_BEAM, 2).shapes([0.5], derivative=5)
    with pytest.raises(ValueError, match=r"x must lie in \[0, L\]"):
        clamped_modes(PAPER_BEAM, 2).shapes([1.5])
