import numpy as np
import pytest

from flexmodal import PAPER_BEAM, BeamParams
from flexmodal.free_hub import free_hub_beta_L, free_hub_determinant, free_hub_omegas
from flexmodal.modes import clamped_beta_L
from flexmodal.plant import galerkin_plant


def test_limits_independent_references():
    # I_h -> infinity: the hub does not move, clamped tip-mass roots
    np.testing.assert_allclose(free_hub_beta_L(BeamParams(I_h=1e12), 3), clamped_beta_L(3, 3.0),
                               rtol=1e-9)
    # I_h -> 0, m = 0: pinned-free beam, tan z = tanh z (3.926602312, 7.068582745, 10.21017612)
    np.testing.assert_allclose(free_hub_beta_L(BeamParams(I_h=1e-14, m=0.0), 3),
                               [3.926602312, 7.068582745, 10.21017612], rtol=1e-9)


def test_rigid_mode_not_a_root():
    z = np.linspace(1e-3, 0.5, 50)
    assert np.all(free_hub_determinant(z, PAPER_BEAM) > 0)


def test_galerkin_converges_from_above_and_interlaces():
    exact = free_hub_omegas(PAPER_BEAM, 5)
    prev = None
    for N in range(5, 21):
        pl = galerkin_plant(PAPER_BEAM, N)
        g = pl.free_hub_omegas()
        clamped = pl.modes.omega
        assert np.all(clamped < g) and np.all(g[:-1] < clamped[1:])  # interlacing
        err = g[:5] - exact
        # Rayleigh-Ritz: from above, up to the roots' rounding (4 eps relative)
        assert np.all(err > -1e-14 * exact)
        if prev is not None:
            assert np.all(err <= prev + 1e-14 * exact)
        prev = err


def test_observed_rate_is_seven():
    exact = free_hub_omegas(PAPER_BEAM, 1)[0]
    e = [galerkin_plant(PAPER_BEAM, N).free_hub_omegas()[0] - exact for N in (4, 8)]
    rate = np.log(e[0] / e[1]) / np.log(2)
    # secular-equation tail: c_i^2 lambda / omega_i^2 ~ i^-8 summed beyond N -> N^-7
    assert rate == pytest.approx(7.0, abs=0.3)
