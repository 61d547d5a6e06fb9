"""The integral-barrier channel shared by the three control laws (eqs. 24-26).

For an output error ``e`` with bound ``B`` (``|e| < B``), rate ``e_dot``, channel inertia
``J`` (I_h, m or rho), gains ``mu_a, mu_b`` and disturbance estimate ``d_hat``:

    S   = e + e_dot                                   (eqs. 21-23)
    Lam = ln(2 B^2 / (B^2 - e^2))        >= ln 2        (barrier term)
    c   = -d_hat - J e_dot - e - mu_a S - mu_b S Lam
          - (e + S/2 e^2/(B^2 - e^2) + J S e e_dot/(B^2 - e^2)) / Lam

With the plant's reaction term and the theta_ddot feed-forward added (see
:mod:`flexmodal.laws.controller`), the closed-loop channel is ``J S_dot = d_tilde + c + d_hat``.
The grouping of the last term follows (24)-(25); the printed (26) lost its parentheses
(``docs/errata.md``).

The clamped root
----------------
``B3(0) = 0`` and ``w(0) = 0``: the barrier terms are 0/0 there.  Along the clamped beam
``w ~ x^2`` while ``B3 ~ 0.02 x``, so ``e/B -> 0`` and the limits are ``Lam = ln 2`` and
``e^2/(B^2-e^2) = e e_dot/(B^2-e^2) = 0``; :func:`barrier_log` and :func:`channel` use these
limits where ``B == 0`` and ``e == 0``.  The modal plant never evaluates x = 0 (its field
nodes are interior Gauss nodes); the FD plant's root node is fixed by the boundary condition.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["barrier_log", "barrier_ratio", "channel"]

_LN2 = float(np.log(2.0))


def barrier_ratio(e: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``1 / (B^2 - e^2)`` with the limit 0 used where ``B == 0`` and ``e == 0`` (units 1/e^2).

    Where ``|e| >= B > 0`` the barrier is crossed and the result is ``inf``/negative: callers
    stop the simulation before that (barrier events).
    """
    e = np.asarray(e, dtype=float)
    B = np.asarray(B, dtype=float)
    den = B * B - e * e
    with np.errstate(divide="ignore", invalid="ignore"):
        r = 1.0 / den
    return np.where((B == 0.0) & (e == 0.0), 0.0, r)


def barrier_log(e: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``ln(2 B^2 / (B^2 - e^2))`` (dimensionless, >= ln 2), with ``ln 2`` at ``B = e = 0``."""
    e = np.asarray(e, dtype=float)
    B = np.asarray(B, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.log(2.0) - np.log1p(-(e * e) / (B * B))
    return np.where((B == 0.0) & (e == 0.0), _LN2, lam)


def _terms(e, B):
    """(Lam, 1/(B^2 - e^2)) with the root limits; a math fast path for scalars (hub, tip)."""
    if type(e) is float and type(B) is float:
        if B == 0.0 and e == 0.0:
            return _LN2, 0.0
        den = B * B - e * e
        if den <= 0.0:
            return math.inf, math.inf
        return _LN2 - math.log1p(-(e * e) / (B * B)), 1.0 / den
    B = np.asarray(B, dtype=float)
    if B.size and B.min() > 0.0:  # no clamped-root node: one pass, no masking
        e2 = e * e
        B2 = B * B
        with np.errstate(divide="ignore", invalid="ignore"):
            return _LN2 - np.log1p(-e2 / B2), 1.0 / (B2 - e2)
    return barrier_log(e, B), barrier_ratio(e, B)


def channel(
    e: np.ndarray,
    e_dot: np.ndarray,
    d_hat: np.ndarray,
    inertia: float,
    mu_a: float,
    mu_b: float,
    B: np.ndarray,
) -> np.ndarray:
    """The common part of the control laws (24)-(26), pointwise and vectorised.

    Parameters
    ----------
    e, e_dot : array_like
        Output error and its rate (rad, rad/s for the hub; m, m/s for tip and field).
    d_hat : array_like
        Disturbance estimate (N m, N or N/m).
    inertia : float
        Channel inertia I_h (kg m^2), m (kg) or rho (kg/m).
    mu_a, mu_b : float
        Gains (mu1, mu2), (mu3, mu4) or (mu5, mu6).
    B : array_like
        Bound on ``|e|`` (same unit as ``e``), > 0 except at the clamped root.

    Returns
    -------
    ndarray
        The channel force (N m, N or N/m).
    """
    S = e + e_dot
    lam, r = _terms(e, B)
    return (-d_hat - inertia * e_dot - e - mu_a * S - mu_b * S * lam
            - (e + 0.5 * S * e * e * r + inertia * S * e * e_dot * r) / lam)
