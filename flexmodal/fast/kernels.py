"""Numba kernels of the fast path: the plant as sparse operators and the closed-loop right-hand side.

The plant enters as three operators (see :mod:`flexmodal.fast.model`): the dynamics
``dy/dt = A y + B [f0, fL, f(x_nodes)]`` and the sensors ``m = C y`` with the rows
``[theta, w(nq), w_xxxx(nq), w(L), w_xx(0), w_xxx(L), theta_dot, w_t(nq), w_t(L)]`` (readings
of positions first, then of rates, so that each state column touches one contiguous block).  For the
Galerkin plant ``A`` and ``B`` are the dense modal matrices, for the FD plant the banded
stencils; each is stored as CSR, as a dense band for a column sweep, or as a filled band for one
BLAS gemv (:func:`csr_matvec`, :mod:`flexmodal.fast.blas`).  The Galerkin plant's field rows of
``C`` (w, w_xxxx, w_t at the nodes) are one matrix of mode shapes, one BLAS product for the three
(:func:`sensors`).  The laws
are the generated kernels of ``flexmodal.fast._generated_paper``; the closed loop around them mirrors
:meth:`flexmodal.closedloop.ClosedLoop.evaluate` step for step (exact theta_ddot by the
affine split, or the causal estimate).

Every kernel is ``numba.njit(cache=True)``: compiled once, then loaded from numba's on-disk
cache (``__pycache__``) by later processes.  Compile time is spent per compiled function and
per specialisation, and every compiled caller generates machine code again for what it links
in (numba links the callee's LLVM module into the caller's and optimises and emits it again), so
the choices are measured ones (``flexmodal bench --case compile-first``, numba's compile events):

* the generated laws and small straight-line helpers are inlined at numba's IR level
  (``inline="always"``, no function of their own);
* loops used at many sites (:func:`copy`, DOP853's stage sums) are one compiled function each:
  inlined, each site is typed and lowered again;
* nothing large is IR-inlined: numba copies the callee block by block, each copy with the callee's
  whole variable scope (cost ~ blocks x variables), so a stepper body or :func:`evaluate` inlined
  costs seconds; inlining :func:`margins` into the monitor cost ~2 s;
* the closed loop (:func:`evaluate`) has one specialisation (its flags are runtime values, not
  literals) and does the steppers' bookkeeping itself (a wrapper would link it once more);
* no numpy function that compiles an implementation of its own where a loop or a constant does
  (``argmin``, ``finfo``, ``ndarray.copy``, an int64 ``zeros``), and array copies are loops (a
  slice assignment compiles numba's shape-mismatch error formatting);
* functions only compiled code calls have no CPython wrapper (``no_cpython_wrapper=True``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..threads import helper_threads, in_two
from . import _cache
from . import _generated_paper as gen
from .blas import gemm_acc, gemv_rows
from .borrow import borrowed
from .model import (
    DIST_CALLBACK,
    DIST_CONSTANT,
    DIST_PAPER,
    IV_DIST,
    IV_EST,
    IV_FIELD,
    IV_FLOATS,
    IV_NQ,
    IV_NS,
    IV_OP,
    IV_OPS,
    IV_THDD,
    OP_BLOCK,
    OP_SWEEP,
    PAR,
)
from .vmath import vlog, vsin

__all__ = ["zero", "copy", "runtime_int", "csr_matvec", "sensors", "work_arrays", "work_parts",
           "evaluate", "closed_loop_rhs", "margins", "all_finite", "sample_signals", "SAMPLES_PER_THREAD",
           "set_callback", "WORK_SIZE_FIXED", "SV_V3"]

_cache.ensure_fresh()
_jit = numba.njit(cache=True, error_model="numpy")
_internal = numba.njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
#: Small helpers: inlined into their callers at numba's IR level (no compiled function of their own).
_inline = numba.njit(cache=True, error_model="numpy", inline="always")

u0_law = _inline(gen.u0)
uL_law = _inline(gen.uL)
phi0_dot = _inline(gen.phi0_dot)
phiL_dot = _inline(gen.phiL_dot)
phi_dot = _inline(gen.phi_dot)
d0_hat = _inline(gen.d0_hat)
dL_hat = _inline(gen.dL_hat)
d_hat = _inline(gen.d_hat)
theta_dd_hat = _inline(gen.theta_dd_hat)
paper_d0 = _inline(gen.paper_d0)
paper_dL = _inline(gen.paper_dL)
u_log_arg = _inline(gen.u_log_arg)
u_from_log = _inline(gen.u_from_log)
V_log_arg = _inline(gen.V_channel_log_arg)
V_from_log = _inline(gen.V_channel_from_log)
paper_d_sin_arg = _inline(gen.paper_d_sin_arg)
paper_d_from_sin = _inline(gen.paper_d_from_sin)

(EI, IH, MASS, RHO, LEN, THD, B1, B2, MU1, MU2, MU3, MU4, MU5, MU6, K1, K2, K3, FFL, FFS, TOL,
 D0, DL, DD) = range(len(PAR))


_CALLBACK: list = [None]
#: Size of the work array beyond 8 nq + 3 n_f + ns entries (``_work``): 6 sensor rows, 2 point
#: forces, 7 scalars.
WORK_SIZE_FIXED = 6 + 2 + 7


def set_callback(disturbances) -> None:
    """Disturbances evaluated in Python (object mode) for kind :data:`DIST_CALLBACK` (None clears)."""
    _CALLBACK[0] = disturbances


def _call_disturbances(t: float, x: np.ndarray, out: np.ndarray) -> tuple[float, float]:
    d0, dL, d = _CALLBACK[0].at(t, x)
    out[:] = d
    return d0, dL


@_inline
def zero(out, n):
    """``out[:n] = 0``."""
    for i in range(n):
        out[i] = 0.0


@_internal
def copy(src, dst):
    """``dst[:] = src`` (same sizes) as a loop."""
    for i in range(src.size):
        dst[i] = src[i]


@_inline
def runtime_int(iv, k):
    """``k`` typed as a plain int64 (``iv[0] * 0 + k``): a literal integer argument makes numba compile
    the callee once per value (``csr_matvec`` once per operator, the monitor chain once per method)."""
    return iv[0] * 0 + k


@_internal
def csr_matvec(iv, fv, op, x, out):
    """``out[:rows] += M x[:cols]`` for operator ``op`` (0 A, 1 B, 2 C) of the packed model, by its
    storage (:data:`flexmodal.fast.model.OP_CSR` ...): CSR rows; a column sweep over the dense band's
    transpose (column j non-zero in rows ``R[j, 0] <= i < R[j, 1]``, stored from the band's first row
    ``r0``, ``nb`` values a column), both summing each row in column order; or the band as a block,
    one BLAS gemv (:func:`flexmodal.fast.blas.gemv_rows`).  ``x`` and ``out`` may be longer than the
    operator."""
    h = IV_OPS + IV_OP * op
    n, nc, po, io, ro, vo, to = iv[h], iv[h + 1], iv[h + 2], iv[h + 3], iv[h + 4], iv[h + 5], iv[h + 6]
    if iv[h + 7] == OP_BLOCK:
        gemv_rows(fv[to:], x, out[iv[h + 8]:], iv[h + 9], nc)
        return
    if iv[h + 7] == OP_SWEEP:
        r0, nb = iv[h + 8], iv[h + 9]
        for j in range(nc):
            xj = x[j]
            # unsigned indices: no negative-index wraparound in the loop, which LLVM then vectorises
            # (signed indices from R[j, 0] were 3x slower at N = 8), and no array views (each view
            # is a reference count taken and dropped atomically; the Galerkin dynamics and sensors
            # made 264 an evaluation): A 0.37 -> 0.25 us, the sensors' point rows 0.24 -> 0.16 us at
            # N = 32 (measured), the same sums in the same order
            a, b = np.uint64(iv[ro + 2 * j]), np.uint64(iv[ro + 2 * j + 1])
            c = np.uint64(to + j * nb - r0)
            for i in range(a, b):
                out[i] += fv[c + i] * xj
        return
    for i in range(n):
        s = 0.0
        for k in range(iv[po + i], iv[po + i + 1]):
            s += fv[vo + k] * x[iv[io + k]]
        out[i] += s


@_internal
def sensors(iv, fv, Y, meas, qm):
    """The sensor vector ``meas = C Y`` (rows of the module docstring): the general operator, then
    the shared field block if the model has one (:func:`flexmodal.fast.model.field_block`).

    The block's three fields at the nodes are one BLAS product with the mode shapes ``F_T``
    (n_f, nq): the rows (q, s q, q_dot) gathered into ``qm`` (3 n_f), times ``F_T``, w and w_xxxx
    (adjacent rows of ``meas``) in one gemm, w_t in a second.  Measured at N = 32: the sensors
    3.4 us (the whole operator) -> 1.8 us (the block in a loop, two modes per pass) -> 1.0 us.
    BLAS sums in its own order (not bit-identical to ``C @ Y``, ~1e-16 relative).
    """
    nq = iv[IV_NQ]
    zero(meas, meas.size)
    csr_matvec(iv, fv, runtime_int(iv, 2), Y, meas)
    nf = iv[IV_FIELD]
    if nf == 0:
        return
    to, so, po, ro = iv[IV_FIELD + 1], iv[IV_FIELD + 2], iv[IV_FIELD + 3], iv[IV_FIELD + 4]
    for j in range(nf):
        q = Y[iv[po + j]]
        qm[j] = q
        qm[nf + j] = fv[so + j] * q
        qm[2 * nf + j] = Y[iv[ro + j]]
    F = fv[to:]
    gemm_acc(qm, F, meas[1:], 2, nf, nq, 1.0)  # rows w, w_xxxx
    gemm_acc(qm[2 * nf:], F, meas[5 + 2 * nq:], 1, nf, nq, 1.0)  # row w_t


@_internal
def _disturbances(t, k, x, p, d, arg):
    """(d0, dL) at ``t``, d(x, t) into ``d``; ``arg`` (as ``d``) is scratch."""
    if k == DIST_PAPER:  # d(x, t) in stages around one vector sine (flexmodal.fast.vmath)
        for i in range(x.size):
            arg[i] = paper_d_sin_arg(x[i], t)
        vsin(arg, d)  # not in place: LLVM runs a loop over overlapping arrays unvectorised
        for i in range(x.size):
            d[i] = paper_d_from_sin(x[i], t, d[i])
        return paper_d0(t), paper_dL(t)
    if k == DIST_CONSTANT:
        for i in range(x.size):
            d[i] = p[DD]
        return p[D0], p[DL]
    with numba.objmode(d0="float64", dL="float64"):
        d0, dL = _call_disturbances(t, x, d)
    return d0, dL


def work_arrays(iv: np.ndarray) -> np.ndarray:
    """The work array of :func:`evaluate` (one array; :func:`work_parts` names its parts).

    Allocated in numpy and passed to the compiled steppers: compiled, the allocation was a function
    of its own (~600 lines of machine code) generated again in each stepper that called it."""
    return np.zeros(WORK_SIZE_FIXED + 8 * int(iv[IV_NQ]) + 3 * int(iv[IV_FIELD]) + int(iv[IV_NS]))


@_inline
def _work_sizes(nq, nf, ns):
    """Sizes of the work array's parts in order (see :func:`_work`); the 7 scalars end it."""
    return 6 + 3 * nq, 2 + nq, nq, nq, nq, nq, 3 * nf, ns


@_inline
def _work(w, iv):
    """Views of the work array: (sensors, forces, u, d_hat, d, scalars, scratch, modes, products).

    After an evaluation they hold its signals: the sensor rows, the total forces, u(x),
    d_hat(x), d(x) and the scalars (u0, uL, d0, dL, d0_hat, dL_hat, theta_ddot; the last entry of the
    array).  Scratch: the arguments of the paper's d(x, t)'s sines, then of u's barrier logarithms
    (nq), the field block's mode coordinates (3 n_f, :func:`sensors`) and the plant product of an
    evaluation without ``out`` (ns).
    """
    s0, s1, s2, s3, s4, s5, s6, s7 = _work_sizes(iv[IV_NQ], iv[IV_FIELD], iv[IV_NS])
    o1 = s0
    o2 = o1 + s1
    o3 = o2 + s2
    o4 = o3 + s3
    o5 = o4 + s4
    o6 = o5 + s5
    o7 = o6 + s6
    o8 = o7 + s7
    return w[:o1], w[o1:o2], w[o2:o3], w[o3:o4], w[o4:o5], w[o8:], w[o5:o6], w[o6:o7], w[o7:o8]


def work_parts(w: np.ndarray, iv: np.ndarray) -> tuple[np.ndarray, ...]:
    """``_work`` in Python: views (sensors, forces, u, d_hat, d, scalars) of a work array."""
    parts = np.split(w, np.cumsum(_work_sizes(int(iv[IV_NQ]), int(iv[IV_FIELD]), int(iv[IV_NS]))))
    return (*parts[:5], parts[8])


@_internal
def evaluate(t, Y, iv, fv, w, out, st, fail_y, ff):
    """The closed loop at (t, Y) of the packed model (``iv``, ``fv``): the laws' signals into the
    work array ``w`` (the joint acceleration used by the laws, rad/s^2, last) and, if ``out`` is not
    empty, dY/dt into ``out``.

    With an empty ``out`` the plant product is formed in scratch only if the laws need the exact
    theta'' (its joint-acceleration row), by the same calls as the full evaluation: bit-identical.

    The steppers' bookkeeping is done here too (a separate compiled function around this one would
    generate its machine code once more): the evaluation is counted in ``st[3]``; if ``out`` is not
    finite, ``t`` goes to ``ff[1]``, ``Y`` to ``fail_y`` and the result is False (else True).
    """
    ns, nq = iv[IV_NS], iv[IV_NQ]
    full = out.size > 0  # a runtime flag: one compiled specialisation serves both uses
    o = IV_FLOATS
    xs, B3s = fv[iv[o]:iv[o] + nq], fv[iv[o + 1]:iv[o + 1] + nq]
    ffs, ff_resp, p = fv[iv[o + 2]:iv[o + 2] + nq], fv[iv[o + 3]:iv[o + 3] + ns], fv[iv[o + 4]:]
    estimate = iv[IV_EST] != 0
    meas, f, uf, dh, dd, sv, scratch, qm, prod = _work(w, iv)
    sensors(iv, fv, Y, meas, qm)
    iw, iw4, iwt = 1, 1 + nq, 5 + 2 * nq
    theta, theta_dot = meas[0], meas[4 + 2 * nq]
    wL, wtL, wxx0, wxxxL = meas[1 + 2 * nq], meas[5 + 3 * nq], meas[2 + 2 * nq], meas[3 + 2 * nq]
    EIv, Ih, m, rho, L = p[EI], p[IH], p[MASS], p[RHO], p[LEN]
    # observer estimates (eq. 14)
    e0 = d0_hat(Y[ns], theta_dot, Ih, p[K1])
    eL = dL_hat(Y[ns + 1], theta_dot, wtL, L, m, p[K2])
    for i in range(nq):
        dh[i] = d_hat(Y[ns + 2 + i], xs[i], theta_dot, meas[iwt + i], rho, p[K3])
    d0, dL = _disturbances(t, iv[IV_DIST], xs, p, dd, scratch)
    u0 = u0_law(theta, theta_dot, wxx0, e0, p[THD], Ih, EIv, p[MU1], p[MU2], p[B1])
    if estimate:
        a = theta_dd_hat(wxx0, u0, e0, EIv, Ih)
    else:
        a = 0.0
    uL = uL_law(wL, wtL, wxxxL, a, eL, m, L, EIv, p[MU3], p[MU4], p[B2])
    f[0] = u0 + d0
    f[1] = uL + dL
    # u(x) in stages around one vector logarithm (flexmodal.fast.vmath): the barrier terms' arguments,
    # their logarithms into uf, then the law from them and the total force
    la = scratch
    for i in range(nq):
        la[i] = u_log_arg(xs[i], meas[iw + i], meas[iwt + i], meas[iw4 + i], a, dh[i], rho, EIv, p[MU5],
                          p[MU6], B3s[i])
    vlog(la, uf)
    for i in range(nq):
        ui = u_from_log(xs[i], meas[iw + i], meas[iwt + i], meas[iw4 + i], a, dh[i], rho, EIv, p[MU5],
                        p[MU6], B3s[i], uf[i])
        uf[i] = ui
        f[2 + i] = ui + dd[i]
    if full or not estimate:  # the plant product (without out: for theta'' alone, into scratch)
        if not full:
            out_p = prod
        else:
            out_p = out
        zero(out_p, ns)
        csr_matvec(iv, fv, runtime_int(iv, 0), Y, out_p)
        csr_matvec(iv, fv, runtime_int(iv, 1), f, out_p)
    if not estimate:
        if full:
            acc = out[iv[IV_THDD]]
        else:
            acc = prod[iv[IV_THDD]]
        a = acc / (1.0 - p[FFS])
        if full:
            for j in range(ns):
                out[j] = out[j] + a * ff_resp[j]
        uL = uL + a * p[FFL]
        for i in range(nq):
            uf[i] = uf[i] + a * ffs[i]
    sv[0], sv[1], sv[2], sv[3], sv[4], sv[5], sv[6] = u0, uL, d0, dL, e0, eL, a
    if full:
        out[ns] = phi0_dot(wxx0, u0, e0, EIv, p[K1])
        out[ns + 1] = phiL_dot(wxxxL, uL, eL, EIv, p[K2])
        for i in range(nq):
            out[ns + 2 + i] = phi_dot(meas[iw4 + i], uf[i], dh[i], EIv, p[K3])
    st[3] += 1
    if not all_finite(out):
        ff[1] = t
        copy(Y, fail_y)
        return False
    return True


@_inline
def closed_loop_rhs(t, Y, iv, fv, w, out):
    """dY/dt of the closed loop into ``out``; ``w`` from :func:`work_arrays`.

    Returns the joint acceleration used by the laws (rad/s^2).
    """
    evaluate(t, Y, iv, fv, w, out, np.zeros(4, dtype=np.int64), np.empty(Y.size), np.empty(2))
    return w[w.size - 1]


@_inline
def all_finite(v):
    """True if every entry of ``v`` is finite."""
    for i in range(v.size):
        if not math.isfinite(v[i]):
            return False
    return True


@_internal
def margins(Y, iv, fv, w, g):
    """Relative barrier margins minus the barrier tolerance into ``g`` (3,), as ``ClosedLoop.margins``."""
    nq = iv[IV_NQ]
    p = fv[iv[IV_FLOATS + 4]:]
    B3s = fv[iv[IV_FLOATS + 1]:iv[IV_FLOATS + 1] + nq]
    W = _work(w, iv)
    meas = W[0]
    sensors(iv, fv, Y, meas, W[7])
    g[0] = (p[B1] - abs(meas[0] - p[THD])) / p[B1] - p[TOL]
    g[1] = (p[B2] - abs(meas[1 + 2 * nq])) / p[B2] - p[TOL]
    m3 = 1.0
    for i in range(nq):
        b = B3s[i]
        v = (b - abs(meas[1 + i])) / (b if b > 0.0 else 1.0)
        if i == 0 or v < m3:
            m3 = v
    g[2] = m3 - p[TOL]


def sample_signals(t: np.ndarray, Y: np.ndarray, iv: np.ndarray, fv: np.ndarray, meas: np.ndarray,
                   sv: np.ndarray, u: np.ndarray, dh: np.ndarray, d: np.ndarray) -> None:
    """The laws' signals at samples (rows of ``Y``) into the output arrays, as :func:`closed_loop_rhs`
    computes them (bit-identical) without forming the state derivative.

    ``t`` (n_t,) s and ``Y`` (n_t, states) C-contiguous; ``meas`` (n_t, 6 + 3 nq) sensor rows (layout
    of the module docstring), ``sv`` (n_t, 8) the 7 scalars of :func:`work_parts` and, in column
    :data:`SV_V3`, the field part V3 of the Lyapunov function (eqs. 28-30; ``V_channel`` of
    the generated laws, from :func:`flexmodal.controllers.paper_laws.lyapunov_channel`, integrated
    by the nodes' quadrature weights), ``u``, ``dh``, ``d``
    (n_t, nq).  The steppers call it after their run.  The work array and the (unused) evaluation
    counter are allocated here, in numpy: an int64 ``np.zeros`` inside a kernel compiles an
    implementation of its own.

    The samples are independent: with :func:`flexmodal.threads.helper_threads` > 1 and at least
    :data:`SAMPLES_PER_THREAD` samples a thread, the later half runs in a second thread (the
    compiled sampler releases the GIL), each half with its own work array, so the values are the
    same.
    """
    n = t.size
    if helper_threads() < 2 or n < 2 * SAMPLES_PER_THREAD or iv[IV_DIST] == DIST_CALLBACK:
        # (a Python callback holds the GIL anyway)
        _sample_signals(t, Y, iv, fv, work_arrays(iv), np.zeros(4, dtype=np.int64), meas, sv, u, dh, d)
        return
    h = n // 2

    def part(a: int, b: int) -> None:
        _sample_signals(t[a:b], Y[a:b], iv, fv, work_arrays(iv), np.zeros(4, dtype=np.int64), meas[a:b],
                        sv[a:b], u[a:b], dh[a:b], d[a:b])

    in_two(lambda: part(0, h), lambda: part(h, n))


#: Column of the sampler's scalars (``sv``) holding V3, the field part of the Lyapunov function: the
#: 7 before it are the evaluation's (u0, uL, d0, dL, d0_hat, dL_hat, theta'').
SV_V3 = 7

#: Samples a thread of :func:`sample_signals` takes at least (fewer: one thread).  Starting and
#: joining a thread costs ~0.1 ms, the time of ~20 samples at N = 8.
SAMPLES_PER_THREAD = 200


@numba.njit(cache=True, error_model="numpy", nogil=True)
def _sample_signals(t, Y, iv, fv, w, count, meas, sv, u, dh, d):
    """:func:`sample_signals` with its work array ``w`` and counter ``count`` (int64, 4) given (the
    arguments it takes views of :data:`~flexmodal.fast.borrow.borrowed`: the caller holds them)."""
    Y, fv, w = borrowed(Y), borrowed(fv), borrowed(w)
    meas, sv, u, dh, d = borrowed(meas), borrowed(sv), borrowed(u), borrowed(dh), borrowed(d)
    W = _work(w, iv)
    out = np.empty(0)
    fail_t = np.empty(2)  # unused: with an empty ``out`` an evaluation cannot fail
    nq = iv[IV_NQ]
    B3s, p = fv[iv[IV_FLOATS + 1]:iv[IV_FLOATS + 1] + nq], fv[iv[IV_FLOATS + 4]:]
    wts = fv[iv[IV_FLOATS + 5]:iv[IV_FLOATS + 5] + nq]
    la, lg = np.empty(nq), np.empty(nq)
    iw, iwt, rho = 1, 5 + 2 * nq, p[RHO]
    for k in range(t.size):
        evaluate(t[k], Y[k], iv, fv, w, out, count, out, fail_t)  # the laws only: no plant product
        copy(W[0], meas[k])
        copy(W[2], u[k])
        copy(W[3], dh[k])
        copy(W[4], d[k])
        copy(W[5], sv[k])
        # V3 (eqs. 28-30): the field channel's V_channel by the nodes' quadrature, in two stages
        # around one vector logarithm (as u(x) in evaluate)
        for j in range(nq):
            la[j] = V_log_arg(meas[k, iw + j], meas[k, iwt + j], rho, B3s[j])
        vlog(la, lg)
        acc = 0.0
        for j in range(nq):
            acc += wts[j] * V_from_log(meas[k, iw + j], meas[k, iwt + j], rho, B3s[j], lg[j])
        sv[k, SV_V3] = acc
