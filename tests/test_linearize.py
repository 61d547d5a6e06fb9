import numpy as np

from flexmodal.linearize import closed_loop_nlsys, equilibrium, slowest_eigenvalue
from flexmodal.plant import galerkin_plant
from flexmodal.scenario import paper_scenario


def test_equilibrium_and_slowest_eigenvalue_against_eq38():
    sc = paper_scenario()
    plant = galerkin_plant(sc.beam, 4)
    sys, loop = closed_loop_nlsys(sc, plant)
    xeq = equilibrium(loop)
    assert np.abs(loop.rhs(0.0, xeq)).max() < 1e-9
    lam_slow, n_zero, ev = slowest_eigenvalue(sc, plant)
    assert np.all(ev.real < 1e-8)  # no unstable direction
    # eq. (38): V decays at lambda = 2 at least; V is quadratic near the equilibrium, so the state must
    # decay at >= lambda/2 = 1: the slowest non-zero eigenvalue must have real part <= -1 (measured -1.313)
    assert lam_slow.real < -1.0
    # the distributed observer's part outside the modal span has zero eigenvalues (unobservable, unfelt)
    assert n_zero >= loop.nq - plant.n_modes


def test_hub_eigenvalue_matches_the_linearised_hub_channel():
    """At e = 0 the hub closed loop is I_h S' = -e - (mu1 + mu2 ln2) S - e/ln2, e' = S - e: its slow root
    is an independent closed form."""
    sc = paper_scenario()
    g, Ih = sc.gains, sc.beam.I_h
    ln2 = np.log(2)
    A = np.array([[-1.0, 1.0], [-(1 + 1 / ln2) / Ih, -(g.mu1 + g.mu2 * ln2) / Ih]])
    hub = np.linalg.eigvals(A)
    lam_slow, _, ev = slowest_eigenvalue(sc, galerkin_plant(sc.beam, 4))
    assert np.min(np.abs(ev - hub.max())) < 1e-6
