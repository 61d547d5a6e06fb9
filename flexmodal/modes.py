"""Clamped-free Euler-Bernoulli beam modes with a tip mass.

The beam is clamped at the hub (x = 0) and carries a point mass ``m`` at its
free end (x = L):

    Y(0) = 0,  Y'(0) = 0,  Y''(L) = 0,  EI Y'''(L) = -omega^2 m Y(L),

with ``rho omega^2 = EI beta^4``.  The frequency equation, divided by
``cosh(beta L)`` so that it is bounded for every root, is

    sech(z) + cos(z) + mu z (cos(z) tanh(z) - sin(z)) = 0,   z = beta L,  mu = m / (rho L).

Stable evaluation
-----------------
The textbook form ``cosh - cos - sigma (sinh - sin)`` subtracts two numbers of
size ``e^(beta L)/2`` and loses about ``beta L / ln 10`` digits (all of them by
mode 15).  Here a mode is written in the basis

    cos(beta x), sin(beta x), exp(-beta x), exp(-beta (L - x)),

whose members are all bounded by 1 on [0, L]; the coefficients come from the
4x4 boundary matrix (entries bounded by ``1 + mu z``) by SVD.  Every derivative
is exact in the same basis (times ``beta^k``), so ``phi`` and its first four
x-derivatives keep full relative accuracy up to at least mode 100
(``tests/test_modes.py``).

Normalisation (with the tip):

    int_0^L rho phi_i phi_j dx + m phi_i(L) phi_j(L) = delta_ij,
    int_0^L EI phi_i'' phi_j'' dx = omega_i^2 delta_ij.

The sign is fixed by ``phi_i(L) > 0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from ._validate import check_int, check_real
from .params import BeamParams
from .quadrature import gauss_rule, nodes_for_wavenumber

__all__ = [
    "ModeSet",
    "clamped_modes",
    "clamped_frequency_function",
    "clamped_beta_L",
    "find_roots",
]


def clamped_frequency_function(z: np.ndarray | float, mu: float) -> np.ndarray | float:
    """Scaled clamped-free tip-mass frequency function of ``z = beta L`` (dimensionless).

    ``(1 + cos z cosh z + mu z (cos z sinh z - sin z cosh z)) / cosh z`` with ``mu = m / (rho L)``.
    """
    z = np.asarray(z, dtype=float)
    sech = 2.0 * np.exp(-z) / (1.0 + np.exp(-2.0 * z))  # 1/cosh without overflow
    return sech + np.cos(z) + mu * z * (np.cos(z) * np.tanh(z) - np.sin(z))


def find_roots(f, n_roots: int, z_step: float = np.pi / 64, z_max: float | None = None) -> np.ndarray:
    """First ``n_roots`` positive roots of a continuous scalar function by scan and Brent.

    Parameters
    ----------
    f : callable
        Vectorised function of ``z``; its roots are simple.
    n_roots : int
        Number of roots wanted.
    z_step : float
        Scan step; must be smaller than the gap between neighbouring roots (about pi here).
    z_max : float, optional
        End of the scan; default ``(n_roots + 2) * pi``.

    Returns
    -------
    ndarray, shape (n_roots,)
        Roots to ``~4 eps`` relative (``brentq`` with ``xtol=1e-15``).
    """
    if z_max is None:
        z_max = (n_roots + 2) * np.pi
    z = np.arange(z_step / 2, z_max + z_step, z_step)
    fz = f(z)
    idx = np.nonzero(np.sign(fz[:-1]) * np.sign(fz[1:]) < 0)[0]
    if idx.size < n_roots:
        raise RuntimeError(f"found {idx.size} roots below z={z_max:g}, wanted {n_roots}")
    roots = [
        brentq(lambda s: float(np.squeeze(f(s))), z[i], z[i + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps,
               maxiter=200)
        for i in idx[:n_roots]
    ]
    return np.array(roots)


def clamped_beta_L(n_modes: int, mu: float) -> np.ndarray:
    """First ``n_modes`` roots ``beta_n L`` of the clamped-free tip-mass frequency equation.

    Parameters
    ----------
    n_modes : int
        Number of roots, >= 1.
    mu : float
        Tip-mass ratio ``m / (rho L)``, >= 0.
    """
    n_modes = check_int("n_modes", n_modes, lo=1)
    mu = check_real("tip mass ratio", mu, lo=0.0)
    return find_roots(lambda z: clamped_frequency_function(z, mu), n_modes)


def _basis(beta: np.ndarray, x: np.ndarray, L: float, k: int) -> np.ndarray:
    """Basis functions' k-th x-derivatives divided by beta^k: shape (4, N, nx)."""
    bx = beta[:, None] * x[None, :]
    c, s = np.cos(bx), np.sin(bx)
    e0 = np.exp(-bx)
    eL = np.exp(-beta[:, None] * (L - x[None, :]))
    trig = [(c, s), (-s, c), (-c, -s), (s, -c)][k % 4]
    return np.stack([trig[0], trig[1], (-1.0) ** k * e0, eL])


def _boundary_matrix(z: float, mu: float) -> np.ndarray:
    """Rows: Y(0), Y'(0)/b, Y''(L)/b^2, Y'''(L)/b^3 + mu z Y(L), in the stable basis."""
    c, s, E = np.cos(z), np.sin(z), np.exp(-z)
    return np.array(
        [
            [1.0, 0.0, 1.0, E],
            [0.0, 1.0, -1.0, E],
            [-c, -s, E, 1.0],
            [s + mu * z * c, -c + mu * z * s, -E + mu * z * E, 1.0 + mu * z],
        ]
    )


@dataclass(frozen=True, eq=False)
class ModeSet:
    """The first N clamped-free tip-mass modes of a beam.

    Attributes
    ----------
    params : BeamParams
        The beam (rho, L, EI, m are used; I_h is not).
    beta : ndarray, shape (N,)
        Wavenumbers, rad/m.
    omega : ndarray, shape (N,)
        Natural frequencies ``beta^2 sqrt(EI/rho)``, rad/s.
    coef : ndarray, shape (N, 4)
        Coefficients of the stable basis, mass-normalised (units m^-1/2 kg^-1/2 ... such
        that ``phi`` has units kg^-1/2).
    """

    params: BeamParams
    beta: np.ndarray
    omega: np.ndarray
    coef: np.ndarray

    @property
    def n_modes(self) -> int:
        """Number of modes N."""
        return int(self.beta.size)

    def shapes(self, x: np.ndarray | float, derivative: int = 0) -> np.ndarray:
        """Mode shapes or their x-derivatives at points ``x``.

        Parameters
        ----------
        x : array_like
            Points in [0, L], m.
        derivative : int
            Order of the x-derivative, 0..4.

        Returns
        -------
        ndarray, shape (N, len(x))
            ``d^k phi_i / dx^k (x_j)`` in kg^-1/2 m^-k.
        """
        k = check_int("derivative", derivative, lo=0, hi=4)
        x = np.atleast_1d(np.asarray(x, dtype=float))
        L = self.params.L
        if np.any(x < -1e-12 * L) or np.any(x > L * (1 + 1e-12)):
            raise ValueError(f"x must lie in [0, L] = [0, {L:g}] m")
        basis = _basis(self.beta, x, L, k)
        return np.einsum("in,inx->nx", self.coef.T, basis) * (self.beta**k)[:, None]

    def all_shapes(self, x: np.ndarray | float) -> np.ndarray:
        """``phi`` and its first four derivatives: shape (5, N, len(x))."""
        return np.stack([self.shapes(x, k) for k in range(5)])


@lru_cache(maxsize=32)
def clamped_modes(params: BeamParams, n_modes: int) -> ModeSet:
    """Compute the first ``n_modes`` clamped-free tip-mass modes of ``params``.

    Parameters
    ----------
    params : BeamParams
        Beam parameters.
    n_modes : int
        Number of modes N >= 1 (tested to N = 100).

    Returns
    -------
    ModeSet
        Frequencies and mass-normalised shapes.
    """
    n_modes = check_int("n_modes", n_modes, lo=1)
    L, rho, m = params.L, params.rho, params.m
    mu = params.tip_mass_ratio
    z = clamped_beta_L(n_modes, mu)
    beta = z / L
    coef = np.empty((n_modes, 4))
    for i, zi in enumerate(z):
        _, _, vt = np.linalg.svd(_boundary_matrix(zi, mu))
        coef[i] = vt[-1]
    rule = gauss_rule(nodes_for_wavenumber(beta[-1], L), L)
    raw = ModeSet(params, beta, beta**2 * params.wave_speed, coef)
    phi = raw.shapes(rule.x)
    tip = raw.shapes(L)[:, 0]
    norm2 = rule.integrate(rho * phi**2) + m * tip**2
    scale = np.sign(tip) / np.sqrt(norm2)
    coef = coef * scale[:, None]
    for a in (beta, coef):
        a.setflags(write=False)
    omega = beta**2 * params.wave_speed
    omega.setflags(write=False)
    return ModeSet(params, beta, omega, coef)
