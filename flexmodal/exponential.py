"""Exponential Runge-Kutta (Cox-Matthews ETDRK4) with the closed loop's Jacobian as linear part.

Boundary-controlled loops keep the beam's bending stiffness: their top modes oscillate at
10^3-10^5 rad/s and are almost undamped (largest real part -2.4e-4 1/s at N = 16 for boundary PD),
so implicit multistep methods either follow every period or lose A-stability (BDF of order > 2).
Writing ``Y' = A Y + R(t, Y)`` with ``A`` the Jacobian at the initial state
(:class:`flexmodal.jacobian.LoopJacobian`) and integrating the linear part exactly (matrix exponential
and phi-functions, computed once per step size) leaves only the remainder ``R`` (disturbances, the
barrier laws' nonlinearity, the observers' slow terms) to the Runge-Kutta stages.  For an affine loop
with constant forcing the step is exact; with the paper scenario's slow disturbances the error is
O(h^4) in their time derivatives.  Fixed step, no error estimate: the step is checked by halving it
(``docs/controllers.md``).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .integrate import FixedStep

__all__ = ["ETDRK4", "phi_functions"]


def phi_functions(A: np.ndarray, h: float, order: int = 3) -> list[np.ndarray]:
    """``[exp(hA), h phi1(hA), ..., h^order phi_order(hA)]`` from one matrix exponential.

    The first block row of ``expm(h M)``, ``M = [[A, I, 0..], [0, 0, I, ..], ..., [0 ...]]`` (order+1
    blocks), is ``[e^{hA}, h phi1(hA), h^2 phi2(hA), ...]`` with ``phi_k(z) = int_0^1 e^{(1-s)z}
    s^{k-1}/(k-1)! ds`` (no inverse of A: A may be singular).
    """
    n = A.shape[0]
    M = np.zeros(((order + 1) * n, (order + 1) * n))
    M[:n, :n] = A
    for k in range(order):
        M[k * n:(k + 1) * n, (k + 1) * n:(k + 2) * n] = np.eye(n)
    E = scipy.linalg.expm(h * M)
    return [E[:n, k * n:(k + 1) * n] for k in range(order + 1)]


class ETDRK4(FixedStep):
    """Cox-Matthews ETDRK4 with a fixed step, OdeSolver-like (like :class:`flexmodal.integrate.RK4`).

    Parameters
    ----------
    fun : callable
        ``fun(t, y)``, the full right-hand side.
    t0, y0 : float, ndarray
        Initial time (s) and state.
    t_bound : float
        Final time (s); the last step is shortened to land on it.
    dt : float
        Step, s.
    A : ndarray, shape (n, n)
        The linear part integrated exactly (the Jacobian at y0); the stages see ``fun(t, y) - A y``.
    """

    INITIAL_NFEV = 1

    def __init__(self, fun, t0: float, y0: np.ndarray, t_bound: float, dt: float, A: np.ndarray):
        super().__init__(fun, t0, y0, t_bound, dt)
        self.A = np.asarray(A, dtype=float)
        self._coef: dict[float, tuple] = {}

    def _coefficients(self, h: float) -> tuple:
        c = self._coef.get(h)
        if c is None:
            E, p1, p2, p3 = phi_functions(self.A, h)
            E2, q1 = phi_functions(self.A, h / 2, order=1)
            # h (phi1 - 3 phi2 + 4 phi3), h (phi2 - 2 phi3), h (4 phi3 - phi2) with h^k phi_k = p_k
            f1 = p1 - 3 * p2 / h + 4 * p3 / h**2
            f2 = p2 / h - 2 * p3 / h**2
            f3 = 4 * p3 / h**2 - p2 / h
            c = self._coef[h] = (E, E2, q1, f1, f2, f3)
        return c

    def step(self) -> None:
        """Advance one step."""
        t, y = self.t, self.y
        h = self._next_step()
        if abs(h - self.dt) <= 1e-9 * self.dt:  # the nominal step (t_next - t differs from it by rounding)
            h = self.dt
        E, E2, q1, f1, f2, f3 = self._coefficients(h)
        A, fun = self.A, self.fun
        Nu = self._f - A @ y
        Eu = E2 @ y
        a = Eu + q1 @ Nu
        Na = fun(t + h / 2, a) - A @ a
        b = Eu + q1 @ Na
        Nb = fun(t + h / 2, b) - A @ b
        c = E2 @ a + q1 @ (2 * Nb - Nu)
        Nc = fun(t + h, c) - A @ c
        y1 = E @ y + f1 @ Nu + 2 * f2 @ (Na + Nb) + f3 @ Nc
        self._accept(h, y1, fun(t + h, y1))
        if not np.all(np.isfinite(y1)):
            self.status = "failed"
