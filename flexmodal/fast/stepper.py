"""Compiled time stepping of the closed loop: DOP853 (adaptive) and classical RK4 (fixed step).

The loop of :func:`flexmodal.integrate.integrate` runs here in nopython mode: step, dense
output, barrier monitor (crossing located on the step's interpolant by Brent's method,
``xtol = 1e-12``), sampling on the output grid, non-finite detection.  The steppers
reproduce ``scipy.integrate.DOP853`` (its coefficient tables are passed in from
``scipy.integrate._ivp.dop853_coefficients``; same initial-step selection, RMS error norm
with the 5th/3rd-order blend, step-size controller with safety 0.9 and factors 0.2..10,
minimum step ``10 ulp(t)``, and the 7th-order dense output with its three extra stages)
and :class:`flexmodal.integrate.RK4` (same arithmetic, cubic Hermite dense output), so the
numpy path and this one agree to rounding.

Status codes of ``info[1]``: :data:`OK`, :data:`BARRIER`, :data:`NON_FINITE` (an evaluation
gave a non-finite derivative; its time and state are returned), :data:`FAILED` (step size
underflow), :data:`NON_FINITE_AT_START` (the first evaluations, which the numpy path makes
before its loop), :data:`INTERRUPTED` (Ctrl-C: the samples so far, as the numpy path).
"""

from __future__ import annotations

import math
import threading

import numba
import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop

from ..threads import helper_threads
from .borrow import borrowed
from .kernels import _sample_signals, copy, evaluate, margins, runtime_int, sample_signals, work_arrays
from .model import DIST_CALLBACK, IV_DIST
from .progress import observed, publish

__all__ = ["dop853", "rk4", "DOP853_TABLES", "OK", "BARRIER", "NON_FINITE", "FAILED",
           "NON_FINITE_AT_START", "INTERRUPTED", "ST_SIZE", "STARTED", "DONE", "INTERRUPT_EVALS",
           "FOLLOW_MIN", "FOLLOW_POLL", "SampleFollower"]

#: Status code in ``info[1]`` (no unit): the integration reached its final time.
OK = 0
#: Status code in ``info[1]`` (no unit): a barrier constraint was reached; the samples stop there.
BARRIER = 1
#: Status code in ``info[1]`` (no unit): an evaluation gave a non-finite derivative; its time and
#: state are returned.
NON_FINITE = 2
#: Status code in ``info[1]`` (no unit): the step size underflowed (below ``10 ulp(t)``).
FAILED = 3
#: Status code in ``info[1]`` (no unit): the first evaluations (made before the loop, as the numpy
#: path makes them) were non-finite.
NON_FINITE_AT_START = 4
#: Status code in ``info[1]`` (no unit): Ctrl-C (KeyboardInterrupt) stopped the run; the samples so far
#: are kept (set by :func:`dop853` and :func:`rk4` between or after their compiled calls).
INTERRUPTED = 5
#: Length of the steppers' ``st`` array: [samples, status, barrier index, nfev, next sample index,
#: run state].
ST_SIZE = 6
#: Index of the run state in ``st`` (0 not started, 1 running, :data:`DONE`).
STARTED = 5
#: Run state (no unit): the run has ended (any status).
DONE = 2

_NS = _dop.N_STAGES
#: (A, B, C, E3, E5, D, A_extra, C_extra) of scipy's DOP853, as scipy's solver slices them.
DOP853_TABLES = (np.ascontiguousarray(_dop.A[:_NS, :_NS]), np.ascontiguousarray(_dop.B),
                 np.ascontiguousarray(_dop.C[:_NS]), np.ascontiguousarray(_dop.E3),
                 np.ascontiguousarray(_dop.E5), np.ascontiguousarray(_dop.D),
                 np.ascontiguousarray(_dop.A[_NS + 1:]), np.ascontiguousarray(_dop.C[_NS + 1:]))

#: Machine epsilon of float64, a constant of the compiled code (``np.finfo`` inside a kernel compiles
#: an implementation of its own).
_EPS = float(np.finfo(np.float64).eps)

_jit = numba.njit(cache=True, error_model="numpy")
_internal = numba.njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
#: Small helpers: inlined into their callers at numba's IR level (see :mod:`flexmodal.fast.kernels`).
_inline = numba.njit(cache=True, error_model="numpy", inline="always")


@_inline
def _rms(v):
    s = 0.0
    for i in range(v.size):
        s += v[i] * v[i]
    return math.sqrt(s) / math.sqrt(v.size)


@_internal
def _combine(K, c, s, out):
    """``out[j] = sum_{r < s} K[r, j] c[r]``, summed in r order for each j (as a scalar loop over r
    would), with the state index innermost so that the loop vectorises."""
    n = out.size
    for j in range(n):
        out[j] = 0.0
    for r in range(s):
        cr = c[r]
        row = K[r]
        for j in range(n):
            out[j] += row[j] * cr


@_inline
def _dense_dop(F, y_old, t_old, h, t, out):
    """DOP853's dense output at t (scipy's nested evaluation, highest coefficient first)."""
    x = (t - t_old) / h
    P = F.shape[0]
    for j in range(out.size):
        out[j] = 0.0
    for i in range(P):
        row = F[P - 1 - i]
        c = x if i % 2 == 0 else 1.0 - x
        for j in range(out.size):
            out[j] = (out[j] + row[j]) * c
    for j in range(out.size):
        out[j] += y_old[j]


@_inline
def _dense_hermite(y0, y1, f0, f1, t0, h, t, out):
    """Cubic Hermite interpolant of :class:`flexmodal.integrate.RK4`."""
    s = (t - t0) / h
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    for j in range(out.size):
        out[j] = h00 * y0[j] + h10 * h * f0[j] + h01 * y1[j] + h11 * h * f1[j]


@_internal
def _dense(kind, D, y_old, t0, h, t, out):
    """Dense output: kind 0 DOP853 (D = F, y_old), kind 1 Hermite (D rows y0, y1, f0, f1)."""
    if kind == 0:
        _dense_dop(D, y_old, t0, h, t, out)
    else:
        _dense_hermite(D[0], D[1], D[2], D[3], t0, h, t, out)


@_inline
def _argmin(g):
    """``np.argmin(g)`` as a loop (the first smallest entry, or the first NaN): numpy's ``argmin``
    would compile an implementation of its own."""
    i = 0
    for j in range(1, g.size):
        if not math.isnan(g[i]) and (g[j] < g[i] or math.isnan(g[j])):
            i = j
    return i


@_inline
def _monitor_at(kind, t, D, y_old, t0, h, iv, fv, w, g, tmp, i):
    _dense(kind, D, y_old, t0, h, t, tmp)
    margins(tmp, iv, fv, w, g)
    return g[i]


@_inline
def _brent(kind, a, b, D, y_old, t0, h, iv, fv, w, g, tmp, i, xtol, rtol, maxiter):
    """Root of margin i on [a, b] by Brent's method (bracket assumed); -1.0 if no sign change."""
    xpre, xcur = a, b
    fpre = _monitor_at(kind, xpre, D, y_old, t0, h, iv, fv, w, g, tmp, i)
    fcur = _monitor_at(kind, xcur, D, y_old, t0, h, iv, fv, w, g, tmp, i)
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    if (fpre < 0.0) == (fcur < 0.0):
        return -1.0
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    for _ in range(maxiter):
        if fpre != 0.0 and fcur != 0.0 and ((fpre < 0.0) != (fcur < 0.0)):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre, scur = sbis, sbis
        else:
            spre, scur = sbis, sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = _monitor_at(kind, xcur, D, y_old, t0, h, iv, fv, w, g, tmp, i)
    return xcur


@_inline
def _start(y0, y, t_eval, out_t, out_Y, st):
    """A stepper's start: ``y = y0``, the first sample (t = 0), status OK, no evaluations counted;
    returns the index of the next output time."""
    copy(y0, y)
    st[1] = OK
    st[3] = 0
    out_t[0] = 0.0
    copy(y0, out_Y[0])
    publish(st, 0, 1)  # after the row: a thread reading the count reads the rows below it
    return 1 if t_eval.size > 0 and t_eval[0] <= 0.0 else 0


@_internal
def _after_step(kind, t_old, t1, D, y_old, h, y1, iv, fv, w, g, tmp, t_eval, k, out_t, out_Y, st, ff):
    """Monitor, locate a crossing, sample; returns the next t_eval index (st[0] samples, st[1] status)."""
    margins(y1, iv, fv, w, g)
    t_stop = -1.0
    hit = False
    for j in range(3):
        if g[j] <= 0.0:
            hit = True
    if hit:
        i = _argmin(g)
        t_stop = _brent(kind, t_old, t1, D, y_old, t_old, h, iv, fv, w, g, tmp, i, 1e-12,
                        4.0 * _EPS, 100)
        if t_stop < 0.0:
            t_stop = t1
        st[2] = i
        ff[0] = t_stop
    t_end = t1 if not hit else t_stop
    n = st[0]
    while k < t_eval.size and t_eval[k] <= t_end + 1e-12:
        out_t[n] = t_eval[k]
        _dense(kind, D, y_old, t_old, h, t_eval[k], out_Y[n])
        n += 1
        k += 1
    if hit:
        if out_t[n - 1] < t_stop:
            out_t[n] = t_stop
            _dense(kind, D, y_old, t_old, h, t_stop, out_Y[n])
            n += 1
        st[1] = BARRIER
    publish(st, 0, n)  # after the rows (progress.py)
    return k


def dop853(iv, fv, y0, t_final, t_eval, rtol, atol, A, B, C, E3, E5, D, AX, CX, out_t, out_Y, st, ff, fail_y,
           s_meas, s_sv, s_u, s_dh, s_d, after=None, tail=None, progress=None) -> bool:
    """``_dop853`` (the integration) and the laws' signals at its samples into ``s_*`` (rows as
    ``out_Y``; see :func:`flexmodal.fast.kernels.sample_signals`).  ``st`` (int64, :data:`ST_SIZE`).

    Two compiled functions called from Python, not one compiled entry point: numba's IR inlining of
    the stepper body into an entry point cost ~1.5 s of compile time, and the sampler compiled once
    serves both methods (inlined into each stepper instead, the first process compiled ~0.5-1 s
    longer).

    With a second thread (:func:`flexmodal.threads.helper_threads`) and at least
    :data:`FOLLOW_MIN` samples, a :class:`SampleFollower` evaluates the samples the integration
    has written so far while it goes on (one call that releases the GIL: the calling thread needs
    the GIL again only at the end): the samples' laws, ~15 % of a paper run at N = 32, then cost
    only the last few.  The values are the same either way (the same steps; each sample is
    evaluated alone).

    On that path ``after(a, b)`` (if given) runs in the follower thread once its rows a..b-1 have
    their signals.  ``tail`` (if given) is an object with ``start(n) -> int`` and ``run(a, n)``:
    when the integration has ended with ``n`` samples, the follower evaluates the rows below
    ``start(n)`` (the rows it has begun, at least), the calling thread the rows from ``a`` on, then
    calls ``run(a, n)`` there (all ``n`` rows have their signals; the follower may still be in
    ``after``; an error of the follower is raised after that).  Returns True if the run was
    followed, else False (then neither was called).

    The integration runs in calls of :data:`INTERRUPT_EVALS` evaluations (one call for a paper run);
    between them ``progress(t)`` (if given) is called with the last sample's time, s, and a Ctrl-C
    (KeyboardInterrupt) ends the run as :data:`INTERRUPTED` with its samples so far.
    """
    n = y0.size
    y, f, fs, K, F = np.empty(n), np.empty(n), np.zeros(2), np.empty((16, n)), np.empty((7, n))
    w = work_arrays(iv)
    st[STARTED] = 0
    st[0] = 0
    follow = helper_threads() >= 2 and iv[IV_DIST] != DIST_CALLBACK and t_eval.size >= FOLLOW_MIN

    def integrate() -> None:  # in calls of INTERRUPT_EVALS evaluations: Ctrl-C is seen between them
        try:
            while st[STARTED] != DONE:
                _dop853(iv, fv, y0, t_final, t_eval, rtol, atol, A, B, C, E3, E5, D, AX, CX, out_t, out_Y, st,
                        ff, fail_y, w, y, f, fs, K, F, int(st[3]) + INTERRUPT_EVALS)
                if progress is not None and st[STARTED] != DONE:
                    progress(float(out_t[int(st[0]) - 1]))  # the last sample's time
        except KeyboardInterrupt:
            _interrupted(st)

    if not follow:
        integrate()
        _samples(iv, fv, out_t, out_Y, st, s_meas, s_sv, s_u, s_dh, s_d)
        return False
    outs = (s_meas, s_sv, s_u, s_dh, s_d)
    with SampleFollower(iv, fv, out_t, out_Y, st, outs, after) as follower:
        integrate()
        total = int(st[0]) if st[1] != NON_FINITE_AT_START else 0
        a = follower.stop_at(tail.start(total) if tail is not None else total)
        if a < total:  # the rows left to this thread
            _sample_signals(out_t[a:total], out_Y[a:total], iv, fv, w, np.zeros(4, dtype=np.int64),
                            *(o[a:total] for o in outs))
        if tail is not None and total > 0:  # (rows a..total-1 here, the follower's from the start)
            tail.run(a, total)
    return True


#: Evaluations of one compiled DOP853 call (:func:`dop853`): a Ctrl-C is seen when a call returns,
#: ~0.2-1 s apart (~1-4 us an evaluation at N = 8-32); a paper run (3 000-7 000) is one call.
INTERRUPT_EVALS = 250_000


def _interrupted(st) -> None:
    """Ctrl-C during the integration: the run ends as :data:`INTERRUPTED` with its samples so far (a
    barrier stop or a failure already found keeps its status)."""
    if st[1] == OK:
        st[1] = INTERRUPTED
    st[STARTED] = DONE


#: Samples a run needs for a :class:`SampleFollower` (fewer: the samples are evaluated at the end).
FOLLOW_MIN = 256
#: Seconds the follower waits for new samples when it has caught up (the stepper writes ~50 a
#: millisecond at N = 32; a wait ends early when the run ends).
FOLLOW_POLL = 5e-4


class SampleFollower:
    """A thread evaluating the laws at the samples a running compiled integration has written.

    It reads the sample count ``st[0]`` (:func:`flexmodal.fast.progress.observed`: the stepper
    writes each row, then the count) and evaluates the new rows (``outs``: the arrays of
    :func:`flexmodal.fast.kernels.sample_signals`) with its own work array, then calls
    ``after(a, b)`` for rows a..b-1 (if given); when it has caught up it waits
    :data:`FOLLOW_POLL` s.  :meth:`stop_at` (once the integration has returned) bounds the rows it
    takes; it then evaluates those left below the bound and stops.  Leaving the ``with`` block
    stops it, waits for it and re-raises its error.
    """

    def __init__(self, iv, fv, out_t, out_Y, st, outs, after=None) -> None:
        self._args = (iv, fv, out_t, out_Y, st, outs)
        self._after = after
        self._errors: list[BaseException] = []
        self._done = 0  # rows below have their signals
        self._busy = False  # evaluating a batch
        self._limit = -1  # once the integration has returned: the rows it takes (below), else -1
        self._state = threading.Condition()
        self._thread = threading.Thread(target=self._run, name="flexmodal-samples", daemon=True)

    def __enter__(self) -> SampleFollower:
        self._thread.start()
        return self

    def stop_at(self, limit: int) -> int:
        """The integration has returned: take no row from ``limit`` on.  Returns the first row the
        follower does not evaluate (``limit``, or past it if its batch then running went further)."""
        with self._state:
            self._limit = int(limit)
            self._state.notify_all()
            while self._busy:
                self._state.wait()
            return max(self._limit, self._done)

    def _run(self) -> None:
        iv, fv, out_t, out_Y, st, outs = self._args
        w, count = work_arrays(iv), np.zeros(4, dtype=np.int64)
        try:
            while True:
                with self._state:
                    a, limit = self._done, self._limit
                    b = int(observed(st, 0)) if limit < 0 else limit
                    if b <= a:
                        if limit >= 0:
                            return
                        self._state.wait(FOLLOW_POLL)  # woken early by stop_at
                        continue
                    self._busy = True
                _sample_signals(out_t[a:b], out_Y[a:b], iv, fv, w, count, *(o[a:b] for o in outs))
                with self._state:
                    self._done, self._busy = b, False
                    self._state.notify_all()
                if self._after is not None:
                    self._after(a, b)
        except BaseException as exc:  # re-raised in the caller's thread
            with self._state:
                self._busy = False
                self._errors.append(exc)
                self._state.notify_all()

    def __exit__(self, *exc_info) -> None:
        with self._state:
            if self._limit < 0:
                self._limit = 0
            self._state.notify_all()
        self._thread.join()
        if self._errors and exc_info[0] is None:
            raise self._errors[0]


def _samples(iv, fv, out_t, out_Y, st, s_meas, s_sv, s_u, s_dh, s_d) -> None:
    if st[1] != NON_FINITE_AT_START:
        n = int(st[0])
        sample_signals(out_t[:n], out_Y[:n], iv, fv, s_meas, s_sv, s_u, s_dh, s_d)


@numba.njit(cache=True, error_model="numpy", nogil=True)
def _dop853(iv, fv, y0, t_final, t_eval, rtol, atol, A, B, C, E3, E5, D, AX, CX, out_t, out_Y, st, ff,
            fail_y, w, y, f, fs, K, F, n_stop):
    """Integrate the closed loop of the packed model (``iv``, ``fv``: :func:`flexmodal.fast.model.pack`)
    with DOP853 from 0 to ``t_final``, sampling at ``t_eval``; resumable.

    ``out_t``/``out_Y`` receive the samples (the first is t = 0); ``st`` (int64, :data:`ST_SIZE`)
    returns [samples, status, barrier index, nfev, next t_eval index, run state]; ``ff`` (float, 2)
    [barrier time, failure time]; ``fail_y`` the state of a non-finite evaluation; ``w`` the work
    array (:func:`flexmodal.fast.kernels.work_arrays`).  The stepper's state lives in ``y``, ``f``
    (the state and its derivative) and ``fs`` (t, |h|): after the first step that brings the
    evaluation count ``st[3]`` to ``n_stop`` or more it returns, and a call with the same arrays
    continues.  Run state
    ``st[STARTED]``: 0 start afresh, 1 running (continue), :data:`DONE` ended.  ``K`` (16, n) and
    ``F`` (7, n) are scratch (the stages, the dense output's coefficients).

    The arguments the loop takes views of are used :data:`~flexmodal.fast.borrow.borrowed` (the
    views take no reference count; the caller holds the arrays for the call).
    """
    fv, w, K, F, out_Y = borrowed(fv), borrowed(w), borrowed(K), borrowed(F), borrowed(out_Y)
    A, D, AX = borrowed(A), borrowed(D), borrowed(AX)
    n = y0.size
    g = np.empty(3)
    tmp = np.empty(n)
    ns_ = A.shape[0]
    ynew = np.empty(n)
    ytmp = np.empty(n)
    scale = np.empty(n)
    e5 = np.empty(n)
    e3 = np.empty(n)
    acc = np.empty(n)
    y_old = np.empty(n)
    rtol = max(rtol, 100 * _EPS)
    exponent = -1.0 / 8.0
    t = fs[0]
    h_abs = fs[1]
    k = st[4]
    if st[STARTED] == 0:
        k = _start(y0, y, t_eval, out_t, out_Y, st)
        t = 0.0
        # first evaluation and the initial step (scipy's select_initial_step, order 7)
        if not evaluate(t, y, iv, fv, w, f, st, fail_y, ff):
            st[1] = NON_FINITE_AT_START
            st[STARTED] = DONE
            return
        for j in range(n):
            scale[j] = atol + abs(y[j]) * rtol
        for j in range(n):
            tmp[j] = y[j] / scale[j]
        d0 = _rms(tmp)
        for j in range(n):
            tmp[j] = f[j] / scale[j]
        d1 = _rms(tmp)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, t_final)
        for j in range(n):
            ytmp[j] = y[j] + h0 * f[j]
        if not evaluate(t + h0, ytmp, iv, fv, w, ynew, st, fail_y, ff):
            st[1] = NON_FINITE_AT_START
            st[STARTED] = DONE
            return
        for j in range(n):
            tmp[j] = (ynew[j] - f[j]) / scale[j]
        d2 = _rms(tmp) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        h_abs = min(100 * h0, h1, t_final)
        st[STARTED] = 1
    running = True
    while running:
        if t == t_final:
            break
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        while not accepted:
            if h_abs < min_step:
                st[1] = FAILED
                ff[1] = t
                st[STARTED] = DONE
                return
            t_new = t + h_abs
            if t_new - t_final > 0:
                t_new = t_final
            h = t_new - t
            h_abs = abs(h)
            copy(f, K[0])
            for s in range(1, ns_):
                _combine(K, A[s], s, acc)
                for j in range(n):
                    ytmp[j] = y[j] + acc[j] * h
                if not evaluate(t + C[s] * h, ytmp, iv, fv, w, K[s], st, fail_y, ff):
                    st[1] = NON_FINITE
                    st[STARTED] = DONE
                    return
            _combine(K, B, ns_, acc)
            for j in range(n):
                ynew[j] = y[j] + h * acc[j]
            if not evaluate(t + h, ynew, iv, fv, w, K[ns_], st, fail_y, ff):
                st[1] = NON_FINITE
                st[STARTED] = DONE
                return
            _combine(K, E5, ns_ + 1, e5)
            _combine(K, E3, ns_ + 1, e3)
            for j in range(n):
                scale[j] = atol + max(abs(y[j]), abs(ynew[j])) * rtol
                e5[j] = e5[j] / scale[j]
                e3[j] = e3[j] / scale[j]
            n5 = 0.0
            n3 = 0.0
            for j in range(n):
                n5 += e5[j] * e5[j]
                n3 += e3[j] * e3[j]
            n5 = math.sqrt(n5) ** 2
            n3 = math.sqrt(n3) ** 2
            if n5 == 0.0 and n3 == 0.0:
                err = 0.0
            else:
                err = abs(h) * n5 / math.sqrt((n5 + 0.01 * n3) * n)
            if err < 1.0:
                if err == 0.0:
                    factor = 10.0
                else:
                    factor = min(10.0, 0.9 * err ** exponent)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                h_abs *= max(0.2, 0.9 * err ** exponent)
                rejected = True
        t_old = t
        copy(y, y_old)
        t = t_new
        copy(ynew, y)
        copy(K[ns_], f)
        if t - t_final >= 0:
            running = False
        # dense output: three extra stages
        for s in range(ns_ + 1, 16):
            _combine(K, AX[s - ns_ - 1], s, acc)
            for j in range(n):
                ytmp[j] = y_old[j] + acc[j] * h
            if not evaluate(t_old + CX[s - ns_ - 1] * h, ytmp, iv, fv, w, K[s], st, fail_y, ff):
                st[1] = NON_FINITE
                st[STARTED] = DONE
                return
        for j in range(n):
            dy = y[j] - y_old[j]
            F[0, j] = dy
            F[1, j] = h * K[0, j] - dy
            F[2, j] = 2 * dy - h * (f[j] + K[0, j])
        for q in range(D.shape[0]):
            _combine(K, D[q], K.shape[0], acc)  # (a literal 16 compiled _combine once more)
            for j in range(n):
                F[3 + q, j] = h * acc[j]
        kind = runtime_int(iv, 0)  # DOP853's dense output (one compiled monitor chain for both methods)
        k = _after_step(kind, t_old, t, F, y_old, h, y, iv, fv, w, g, tmp, t_eval, k, out_t, out_Y, st, ff)
        if st[1] == BARRIER:
            st[STARTED] = DONE
            return
        if running and st[3] >= n_stop:  # its evaluations spent: keep the state, continue on the next call
            fs[0] = t
            fs[1] = h_abs
            st[4] = k
            return
    st[STARTED] = DONE


def rk4(iv, fv, y0, t_final, dt, t_eval, out_t, out_Y, st, ff, fail_y, s_meas, s_sv, s_u, s_dh, s_d) -> None:
    """``_rk4`` (the integration), then the laws' signals at its samples (as :func:`dop853`).

    One compiled call: a Ctrl-C during it is seen when it returns, and the run (then complete)
    ends as :data:`INTERRUPTED` with its samples."""
    try:
        _rk4(iv, fv, y0, t_final, dt, t_eval, out_t, out_Y, st, ff, fail_y, work_arrays(iv))
    except KeyboardInterrupt:
        _interrupted(st)
    _samples(iv, fv, out_t, out_Y, st, s_meas, s_sv, s_u, s_dh, s_d)


@_jit
def _rk4(iv, fv, y0, t_final, dt, t_eval, out_t, out_Y, st, ff, fail_y, w):
    """Classical RK4 with fixed step ``dt`` (last step shortened), as :class:`flexmodal.integrate.RK4`.

    Arguments as :func:`dop853`; nfev counts 4 per step (the first evaluation is not counted).
    One evaluation site (rows of ``R``: k1, k2, k3, k4, f(t + h, y1)) keeps the compiled code small.
    """
    n = y0.size
    g = np.empty(3)
    tmp = np.empty(n)
    y = np.empty(n)
    R = np.empty((5, n))
    y1 = np.empty(n)
    ytmp = np.empty(n)
    H = np.empty((4, n))
    k = _start(y0, y, t_eval, out_t, out_Y, st)
    t = 0.0
    h = 0.0
    step = 0
    first = True  # the first pass evaluates k1 at t = 0 only (not counted, as FixedStep.__init__)
    while True:
        if not first:
            t_next = min(0.0 + (step + 1) * dt, t_final)
            h = t_next - t
        for s in range(0 if first else 1, 1 if first else 5):  # then k2, k3, k4, f(t + h, y1) per step
            if s == 0:
                tt = t
                copy(y, ytmp)
            elif s < 3:
                tt = t + h / 2
                for j in range(n):
                    ytmp[j] = y[j] + h / 2 * R[s - 1, j]
            elif s == 3:
                tt = t + h
                for j in range(n):
                    ytmp[j] = y[j] + h * R[2, j]
            else:
                tt = t + h
                for j in range(n):
                    y1[j] = y[j] + h / 6 * (R[0, j] + 2 * R[1, j] + 2 * R[2, j] + R[3, j])
                copy(y1, ytmp)
            if not evaluate(tt, ytmp, iv, fv, w, R[s], st, fail_y, ff):
                st[1] = NON_FINITE_AT_START if s == 0 else NON_FINITE
                st[3] = 4 * step
                return
        if first:
            first = False
            st[3] = 0
            continue
        t_old = t
        t = t + h
        step += 1
        st[3] = 4 * step
        copy(y, H[0])
        copy(y1, H[1])
        copy(R[0], H[2])
        copy(R[4], H[3])
        kind = runtime_int(iv, 1)  # Hermite dense output
        k = _after_step(kind, t_old, t, H, y, h, y1, iv, fv, w, g, tmp, t_eval, k, out_t, out_Y, st, ff)
        if st[1] == BARRIER:
            return
        copy(y1, y)
        copy(R[4], R[0])
        if t >= t_final:
            return
