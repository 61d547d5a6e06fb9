"""Gauss-Legendre quadrature on the beam, [0, L].

Every integral over x in the package (mode normalisation, mass-matrix
couplings, generalised forces of distributed loads) uses a fixed rule from here,
never adaptive quadrature per pair.

Choosing the number of nodes
----------------------------
An n-point Gauss-Legendre rule integrates polynomials of degree 2n-1 exactly.
For an oscillatory integrand of highest wavenumber ``k`` (rad/m) on an interval
of length ``L`` the error falls like ``(k L / 2)^(2n) / (2n)!`` once
``2n > e k L / 2`` (Stirling), i.e. super-exponentially beyond
``n ~ 0.68 k L``.  Products of two mode shapes of wavenumber ``beta`` have
``k = 2 beta``, so :func:`nodes_for_wavenumber` takes ``n = ceil(0.7 * 2 beta L) + 24``:
at that ``n`` the truncation term is below 1e-16 relative for every ``beta L`` we
use (the +24 covers the small-``kL`` regime where the asymptotic is not yet
sharp).  ``tests/test_quadrature.py`` checks the estimate by doubling ``n``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ._validate import check_int, check_real

__all__ = ["GaussRule", "gauss_rule", "nodes_for_wavenumber"]


@dataclass(frozen=True, eq=False)
class GaussRule:
    """A Gauss-Legendre rule on [0, L].

    Attributes
    ----------
    x : ndarray, shape (n,)
        Nodes in m, strictly inside (0, L) (the rule never samples the clamped root or the tip).
    weights : ndarray, shape (n,)
        Weights in m; ``sum(weights * f(x))`` approximates ``int_0^L f dx``.
    """

    x: np.ndarray
    weights: np.ndarray

    @property
    def n(self) -> int:
        """Number of nodes."""
        return int(self.x.size)

    def integrate(self, values: np.ndarray) -> np.ndarray:
        """Integrate samples at the nodes over x; the last axis of ``values`` is x."""
        return np.asarray(values) @ self.weights


@lru_cache(maxsize=64)
def _legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    xi, wi = np.polynomial.legendre.leggauss(n)
    xi.setflags(write=False)
    wi.setflags(write=False)
    return xi, wi


def gauss_rule(n: int, L: float) -> GaussRule:
    """Return the ``n``-point Gauss-Legendre rule on ``[0, L]``.

    Parameters
    ----------
    n : int
        Number of nodes, >= 1.
    L : float
        Interval length in m, > 0.
    """
    n = check_int("n_quad", n, lo=1)
    L = check_real("L", L, lo=0.0, lo_open=True)
    xi, wi = _legendre(n)
    x = 0.5 * L * (xi + 1.0)
    w = 0.5 * L * wi
    x.setflags(write=False)
    w.setflags(write=False)
    return GaussRule(x=x, weights=w)


def nodes_for_wavenumber(beta_max: float, L: float) -> int:
    """Number of Gauss nodes that integrates products of two modes of wavenumber <= beta_max.

    Parameters
    ----------
    beta_max : float
        Largest mode wavenumber, rad/m.
    L : float
        Beam length, m.

    Returns
    -------
    int
        ``ceil(1.4 * beta_max * L) + 24`` (see the module docstring for the estimate).
    """
    return int(np.ceil(1.4 * float(beta_max) * float(L))) + 24
