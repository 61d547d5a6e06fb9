"""Math backends for laws written once: the same function gives numbers or SymPy expressions.

A control law is a plain function whose first argument ``xp`` is a backend: a small namespace
with the few functions laws need (``log``, ``sqrt``, ``abs``, ``tanh``, ``pi``, ``where``) and the
barrier terms of the paper (``barrier_terms``, ``barrier_log``).  The simulator calls laws with
:data:`NUMPY`; the derivation toolkit calls the *same* functions with :func:`sympy_backend` and
gets the expressions it proves things about.  SymPy is imported only by :func:`sympy_backend`,
so a simulation never loads it.

Barrier terms
-------------
``barrier_terms(e, B) -> (Lam, r)`` with ``Lam = ln(2 B^2 / (B^2 - e^2))`` and ``r = 1/(B^2 - e^2)``.
Numerically ``Lam = ln 2 - log1p(-e^2/B^2)`` (accurate for small e/B), with the clamped-root limits
``Lam = ln 2``, ``r = 0`` where ``B = e = 0`` (``w ~ x^2`` while ``B3 ~ x``), and a ``math`` fast path
for Python floats (hub and tip channels).
"""

from __future__ import annotations

import math
from functools import cache
from types import SimpleNamespace

import numpy as np

__all__ = ["NUMPY", "sympy_backend", "barrier_log", "barrier_ratio", "barrier_terms"]

_LN2 = float(np.log(2.0))


def barrier_ratio(e, B) -> np.ndarray:
    """``1 / (B^2 - e^2)`` with the limit 0 where ``B == 0`` and ``e == 0`` (units 1/e^2).

    Where ``|e| >= B > 0`` the barrier is crossed and the result is ``inf``/negative: callers stop
    the simulation before that (barrier events).
    """
    e = np.asarray(e, dtype=float)
    B = np.asarray(B, dtype=float)
    den = B * B - e * e
    with np.errstate(divide="ignore", invalid="ignore"):
        r = 1.0 / den
    return np.where((B == 0.0) & (e == 0.0), 0.0, r)


def barrier_log(e, B) -> np.ndarray:
    """``ln(2 B^2 / (B^2 - e^2))`` (dimensionless, >= ln 2), with ``ln 2`` at ``B = e = 0``."""
    e = np.asarray(e, dtype=float)
    B = np.asarray(B, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.log(2.0) - np.log1p(-(e * e) / (B * B))
    if B.size and B.min() > 0.0:  # no clamped-root node: nothing to mask (as in barrier_terms)
        return lam
    return np.where((B == 0.0) & (e == 0.0), _LN2, lam)


def barrier_terms(e, B):
    """``(Lam, 1/(B^2 - e^2))`` with the root limits; a ``math`` fast path for scalars (hub, tip)."""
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


#: The numeric backend (numpy arrays and floats).
NUMPY = SimpleNamespace(name="numpy", pi=math.pi, log=np.log, sqrt=np.sqrt, abs=np.abs, tanh=np.tanh,
                        exp=np.exp, where=np.where, barrier_terms=barrier_terms, barrier_log=barrier_log)


@cache
def sympy_backend() -> SimpleNamespace:
    """The symbolic backend (imports SymPy): the same names, returning SymPy expressions."""
    import sympy as sp

    def _terms(e, B):
        return sp.log(2 * B**2 / (B**2 - e**2)), 1 / (B**2 - e**2)

    def _log(e, B):
        return sp.log(2 * B**2 / (B**2 - e**2))

    def _where(c, a, b):
        return sp.Piecewise((a, c), (b, True))

    return SimpleNamespace(name="sympy", pi=sp.pi, log=sp.log, sqrt=sp.sqrt, abs=sp.Abs, tanh=sp.tanh,
                           exp=sp.exp, where=_where, barrier_terms=_terms, barrier_log=_log, Symbol=sp.Symbol)
