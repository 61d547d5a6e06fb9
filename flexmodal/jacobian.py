"""The closed loop's Jacobian dY'/dY, for implicit and exponential integrators.

Both plants are linear and the boundary laws read a few linear signals of the state, so the closed
loop is ``Y' = A Y + B f(C Y, z) + b(t)``.  For the linear laws (boundary PD and its variants) it is
affine and the Jacobian is one constant matrix; for the barrier laws and the paper's it depends on
the state only through the laws' few readings.  :func:`jacobian` differentiates any right-hand side
by central differences; :class:`LoopJacobian` evaluates it once at the initial state, decides
whether the loop is affine (the Jacobian at a second, displaced state is the same to rounding) and
then serves the constant matrix, or re-evaluates it where a solver asks.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["jacobian", "LoopJacobian"]


def jacobian(fun: Callable[[float, np.ndarray], np.ndarray], t: float, Y: np.ndarray,
             rel_step: float = 1e-6) -> np.ndarray:
    """``d fun(t, Y) / d Y`` by central differences, one column per state.

    Parameters
    ----------
    fun : callable
        ``fun(t, Y)`` -> state derivative.
    t : float
        Time, s.
    Y : ndarray, shape (n,)
        State at which to differentiate.
    rel_step : float
        Step of component i: ``rel_step * max(1, |Y_i|)`` (state units).  For an affine ``fun`` the
        result is exact up to rounding (``eps |fun| / step``); otherwise its error is O(step^2).

    Returns
    -------
    ndarray, shape (n, n)
    """
    Y = np.asarray(Y, dtype=float)
    n = Y.size
    J = np.empty((n, n))
    for i in range(n):
        h = rel_step * max(1.0, abs(Y[i]))
        Yp, Ym = Y.copy(), Y.copy()
        Yp[i] += h
        Ym[i] -= h
        J[:, i] = (fun(t, Yp) - fun(t, Ym)) / (2 * h)
    return J


class LoopJacobian:
    """The Jacobian of a closed loop's right-hand side, constant where the loop is affine.

    Parameters
    ----------
    fun : callable
        The closed loop's ``rhs(t, Y)`` (:meth:`flexmodal.closedloop.ClosedLoop.rhs`).
    Y0 : ndarray
        Initial state (where ``matrix`` is evaluated).
    t0 : float
        Initial time, s.
    affine_tol : float
        The loop counts as affine when the Jacobian at ``Y0`` and at a displaced state differ by less
        than ``affine_tol`` times the largest entry.  Default 1e-7: central-difference rounding on an
        affine right-hand side is ~eps |Y'| / step ~ 1e-10 relative with the 1e-6 steps; a barrier
        law's curvature changes entries by far more than 1e-7 over the displacement.

    Attributes
    ----------
    matrix : ndarray, shape (n, n)
        The Jacobian at ``Y0`` (the linear part the exponential integrator treats exactly), 1/s.
    affine : bool
        Whether the right-hand side is affine in Y (then ``matrix`` is its Jacobian everywhere).
    """

    def __init__(self, fun: Callable[[float, np.ndarray], np.ndarray], Y0: np.ndarray, t0: float = 0.0,
                 affine_tol: float = 1e-7) -> None:
        self.fun = fun
        Y0 = np.asarray(Y0, dtype=float)
        self.matrix = jacobian(fun, t0, Y0)
        # a displaced state: every component moved by 1 % of the state's scale (deterministic)
        scale = max(float(np.abs(Y0).max()), 1e-3)
        Y1 = Y0 + 1e-2 * scale * np.cos(np.arange(Y0.size) + 0.5)
        try:
            J1 = jacobian(fun, t0, Y1)
            diff = float(np.abs(J1 - self.matrix).max())
            big = float(np.abs(self.matrix).max())
            self.affine = bool(np.all(np.isfinite(J1)) and diff <= affine_tol * big)
        except (FloatingPointError, ValueError):  # the displaced state left a barrier's domain
            self.affine = False

    def __call__(self, t: float, Y: np.ndarray) -> np.ndarray:
        """The Jacobian at (t, Y): ``matrix`` if the loop is affine, else central differences."""
        return self.matrix if self.affine else jacobian(self.fun, t, Y)

    def for_solver(self):
        """What to pass as ``jac`` to a scipy ``OdeSolver``: the constant matrix (affine loop: the
        solver then never re-evaluates it) or this callable."""
        return self.matrix if self.affine else self
