"""Time stepping with barrier monitoring, sampling and partial results.

One loop drives either a ``scipy.integrate`` ``OdeSolver`` (adaptive, dense output) or the
fixed-step classical Runge-Kutta stepper :class:`RK4` (the FD paper setting).  After every
step the monitor function is evaluated; when it drops below zero the crossing is located on
the step's interpolant and the run stops there, keeping every sample computed so far.  A
divergence guard (:class:`flexmodal.divergence.DeflectionGuard`: the beam deflection reaching
its limit) is checked and located the same way and stops the run with status ``"diverged"``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.integrate
from scipy.optimize import brentq

__all__ = ["FixedStep", "RK4", "integrate", "IntegrationOutcome"]


class _Hermite:
    """Cubic Hermite interpolant on one step (dense output of :class:`RK4`)."""

    def __init__(self, t0, t1, y0, y1, f0, f1):
        self.t0, self.h = t0, t1 - t0
        self.y0, self.y1, self.f0, self.f1 = y0, y1, f0, f1

    def __call__(self, t):
        s = (t - self.t0) / self.h
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = s**3 - 2 * s**2 + s
        h01 = -2 * s**3 + 3 * s**2
        h11 = s**3 - s**2
        return h00 * self.y0 + h10 * self.h * self.f0 + h01 * self.y1 + h11 * self.h * self.f1


class FixedStep:
    """Base of the fixed-step solvers (:class:`RK4`, :class:`flexmodal.exponential.ETDRK4`): the
    OdeSolver-like state, the step grid ``t0 + n dt`` (the last step shortened to land on
    ``t_bound``) and the cubic Hermite dense output on the last step.

    Subclasses implement :meth:`step` with the helpers ``_next_step`` and ``_accept``.
    """

    #: Evaluations counted for the one at ``t0`` (RK4 counts it with its first step's four).
    INITIAL_NFEV = 0

    def __init__(self, fun, t0: float, y0: np.ndarray, t_bound: float, dt: float):
        self.fun, self.t, self.y, self.t_bound, self.dt = fun, t0, np.array(y0, float), t_bound, dt
        self.t_old = None
        self.status = "running"
        self.nfev = self.INITIAL_NFEV
        self._f = fun(t0, self.y)
        self._n = 0
        self._t0 = t0
        self._prev = None

    def _next_step(self) -> float:
        """The length of the next step, s (``dt``, or less for the last)."""
        return min(self._t0 + (self._n + 1) * self.dt, self.t_bound) - self.t

    def _accept(self, h: float, y1: np.ndarray, f1: np.ndarray) -> None:
        """Take the step of length ``h`` to ``y1`` (with ``f1 = fun(t + h, y1)``)."""
        t, y = self.t, self.y
        self.nfev += 4
        self._prev = (t, t + h, y, y1, self._f, f1)
        self.t_old, self.t, self.y, self._f = t, t + h, y1, f1
        self._n += 1
        if self.t >= self.t_bound:
            self.status = "finished"

    def step(self) -> None:
        """Advance one step."""
        raise NotImplementedError

    def dense_output(self) -> _Hermite:
        """Interpolant on the last step (cubic Hermite, order 3; exact at its ends)."""
        return _Hermite(*self._prev)


class RK4(FixedStep):
    """Classical 4th-order Runge-Kutta with a fixed step, OdeSolver-like interface.

    Parameters
    ----------
    fun : callable
        ``fun(t, y)``.
    t0, y0 : float, ndarray
        Initial time (s) and state.
    t_bound : float
        Final time (s); the last step is shortened to land on it.
    dt : float
        Step, s.
    """

    def step(self) -> None:
        """Advance one step."""
        f, h = self.fun, self._next_step()
        t, y = self.t, self.y
        k1 = self._f
        k2 = f(t + h / 2, y + h / 2 * k1)
        k3 = f(t + h / 2, y + h / 2 * k2)
        k4 = f(t + h, y + h * k3)
        y1 = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        self._accept(h, y1, f(t + h, y1))


@dataclass
class IntegrationOutcome:
    """Samples and how the run ended.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times reached, s.
    Y : ndarray, shape (n, n_states)
        States at the samples.
    status : str
        ``"ok"``, ``"barrier_violated"``, ``"non_finite"``, ``"diverged"`` (the guard's limit
        reached) or ``"interrupted"`` (SIGINT / KeyboardInterrupt during the step loop; the samples
        reached so far are kept).
    event : dict or None
        For a barrier stop: time and the index of the monitor component that crossed; for a
        divergence: the guard's event (signal, x, w, limit, t).
    message : str
    nfev : int
    """

    t: np.ndarray
    Y: np.ndarray
    status: str
    event: dict | None
    message: str
    nfev: int


def integrate(
    fun: Callable[[float, np.ndarray], np.ndarray],
    t_final: float,
    y0: np.ndarray,
    t_eval: np.ndarray,
    *,
    method: str = "LSODA",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    dt: float | None = None,
    monitor: Callable[[np.ndarray], np.ndarray] | None = None,
    progress: Callable[[float], None] | None = None,
    nonfinite: type[Exception] = FloatingPointError,
    jac=None,
    guard=None,
) -> IntegrationOutcome:
    """Integrate ``y' = fun(t, y)`` from 0 to ``t_final``, sampling at ``t_eval``.

    ``jac`` (adaptive implicit methods) is passed to the ``OdeSolver``; for ``method="etd4"``
    (:class:`flexmodal.exponential.ETDRK4`, fixed step ``dt``, default 0.5 ms) it is the matrix of the
    linear part (default: the Jacobian of ``fun`` at ``y0``).
    ``monitor(y)`` returns a vector that must stay positive; the first component to reach
    zero stops the run at the located crossing time.  ``nonfinite`` exceptions raised by
    ``fun`` stop the run and are reported, keeping the samples so far.  ``guard`` (optional,
    :class:`flexmodal.divergence.DeflectionGuard`: ``margins(y)``, ``event(y, t)``,
    ``message(y, t)``) stops the run with status ``"diverged"`` where one of its margins reaches
    zero (located like a barrier crossing; the earlier of the two stops wins).
    """
    if method == "rk4":
        solver = RK4(fun, 0.0, y0, t_final, dt)
    elif method == "etd4":  # exponential RK4: jac is the linear part (a matrix) it integrates exactly
        from .exponential import ETDRK4

        if jac is None:  # e.g. the sampled loop's plant between samples: its Jacobian at y0
            from .jacobian import jacobian

            jac = jacobian(fun, 0.0, np.asarray(y0, dtype=float))
        solver = ETDRK4(fun, 0.0, y0, t_final, min(dt or 5e-4, t_final), jac)
    else:
        cls = getattr(scipy.integrate, method)
        kw = {} if jac is None else {"jac": jac}
        solver = cls(fun, 0.0, y0, t_final, rtol=rtol, atol=atol, **kw)
    ts, Ys = [0.0], [np.array(y0, float)]
    k = 1 if t_eval.size and t_eval[0] <= 0.0 else 0
    status, event, message = "ok", None, "completed"
    try:
        while solver.status == "running":
            solver.step()
            if solver.status == "failed":
                status, message = "non_finite", f"integrator failed at t = {solver.t:.6g} s"
                break
            t1 = solver.t
            sol = solver.dense_output()
            t_stop = None
            if monitor is not None:
                t_stop = _crossing(monitor, solver.y, sol, solver.t_old, t1)
                if t_stop is not None:
                    event = {"index": int(np.argmin(monitor(solver.y))), "t": float(t_stop)}
            t_div = None if guard is None else _crossing(guard.margins, solver.y, sol, solver.t_old, t1)
            if t_div is not None and (t_stop is None or t_div < t_stop):
                t_stop = t_div
                event = guard.event(sol(t_div), t_div)
            t_end = t1 if t_stop is None else t_stop
            while k < t_eval.size and t_eval[k] <= t_end + 1e-12:
                ts.append(float(t_eval[k]))
                Ys.append(sol(t_eval[k]))
                k += 1
            if t_stop is not None:
                if ts[-1] < t_stop:
                    ts.append(float(t_stop))
                    Ys.append(sol(t_stop))
                if t_stop == t_div:
                    status, message = "diverged", guard.message(sol(t_stop), t_stop)
                else:
                    status = "barrier_violated"
                    message = f"barrier reached at t = {t_stop:.6g} s"
                break
            if progress is not None:
                progress(t1)
    except nonfinite as exc:
        status, message = "non_finite", str(exc)
    except KeyboardInterrupt:  # Ctrl-C: stop like a barrier stop, keeping the samples so far
        status, message = "interrupted", f"interrupted at t = {ts[-1]:.6g} s"
    t_arr = np.array(ts)
    Y_arr = np.array(Ys)
    # drop the duplicated t=0 if t_eval started at 0
    if t_arr.size > 1 and t_arr[1] == t_arr[0]:
        t_arr, Y_arr = t_arr[1:], Y_arr[1:]
    return IntegrationOutcome(t_arr, Y_arr, status, event, message, int(solver.nfev))


def _crossing(margins, y1, sol, t0: float, t1: float) -> float | None:
    """Where the first of ``margins`` to be non-positive at the step's end ``y1`` reaches zero on
    the step's interpolant ``sol`` over [t0, t1] (Brent's method; t1 if not bracketed), or None."""
    g = margins(y1)
    if not np.any(g <= 0):
        return None
    i = int(np.argmin(g))
    try:
        return brentq(lambda s: margins(sol(s))[i], t0, t1, xtol=1e-12)
    except ValueError:
        return t1
