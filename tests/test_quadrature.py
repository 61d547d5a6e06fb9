import numpy as np

from flexmodal import PAPER_BEAM
from flexmodal.modes import clamped_modes
from flexmodal.quadrature import gauss_rule, nodes_for_wavenumber


def test_rule_exact_for_polynomials():
    r = gauss_rule(5, 2.0)
    assert np.all((r.x > 0) & (r.x < 2.0))
    # degree 2n-1 = 9 is integrated exactly: int_0^2 x^9 dx = 2^10/10
    assert abs(r.integrate(r.x**9) - 2**10 / 10) < 1e-12


def test_node_count_estimate_by_doubling():
    """The chosen n integrates products of the highest modes to rounding: doubling n changes nothing."""
    ms = clamped_modes(PAPER_BEAM, 60)
    n = nodes_for_wavenumber(ms.beta[-1], 1.0)
    vals = []
    for k in (n, 2 * n):
        r = gauss_rule(k, 1.0)
        ph = ms.shapes(r.x)[-5:]
        vals.append((ph * r.weights) @ ph.T)
    # products are O(1) (phi ~ kg^-1/2 with rho = 0.2): rounding level is ~1e-13
    assert np.abs(vals[0] - vals[1]).max() < 1e-12
