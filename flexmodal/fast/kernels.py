"""Numba kernels of the fast path: the plant as sparse operators and the closed-loop right-hand side.

The plant enters as three operators (see :mod:`flexmodal.fast.model`): the dynamics
``dy/dt = A y + B [f0, fL, f(x_nodes)]`` and the sensors ``m = C y`` with the rows
``[theta, w(nq), w_xxxx(nq), w(L), w_xx(0), w_xxx(L), theta_dot, w_t(nq), w_t(L)]`` (readings
of positions first, then of rates, so that each state column touches one contiguous block).  For the
Galerkin plant ``A`` and ``B`` are the dense modal matrices, for the FD plant the banded
stencils; one CSR loop serves both.  The laws are the generated kernels of
``flexmodal.fast._generated_paper``; the closed loop around them mirrors
:meth:`flexmodal.closedloop.ClosedLoop.evaluate` step for step (exact theta_ddot by the
affine split, or the causal estimate).

Every kernel is ``numba.njit(cache=True)``: compiled once, then loaded from numba's on-disk
cache (``__pycache__``) by later processes.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from . import _cache
from . import _generated_paper as gen
from .model import DIST_CONSTANT, DIST_PAPER, PAR

__all__ = ["csr_matvec", "row_value", "work_arrays", "closed_loop_rhs", "margins", "all_finite",
           "sample_signals", "set_callback"]

_cache.ensure_fresh()
_jit = numba.njit(cache=True, error_model="numpy")

u0_law = _jit(gen.u0)
uL_law = _jit(gen.uL)
u_law = _jit(gen.u)
phi0_dot = _jit(gen.phi0_dot)
phiL_dot = _jit(gen.phiL_dot)
phi_dot = _jit(gen.phi_dot)
d0_hat = _jit(gen.d0_hat)
dL_hat = _jit(gen.dL_hat)
d_hat = _jit(gen.d_hat)
theta_dd_hat = _jit(gen.theta_dd_hat)
paper_d0 = _jit(gen.paper_d0)
paper_dL = _jit(gen.paper_dL)
paper_d = _jit(gen.paper_d)

(EI, IH, MASS, RHO, LEN, THD, B1, B2, MU1, MU2, MU3, MU4, MU5, MU6, K1, K2, K3, FFL, FFS, TOL,
 D0, DL, DD) = range(len(PAR))


_CALLBACK: list = [None]


def set_callback(disturbances) -> None:
    """Disturbances evaluated in Python (object mode) for kind :data:`DIST_CALLBACK` (None clears)."""
    _CALLBACK[0] = disturbances


def _call_disturbances(t: float, x: np.ndarray, out: np.ndarray) -> tuple[float, float]:
    d0, dL, d = _CALLBACK[0].at(t, x)
    out[:] = d
    return d0, dL


@_jit
def csr_matvec(ptr, ind, val, MT, R, x, out, add):
    """``out[:rows] = M x[:cols]`` (``+=`` with ``add``): CSR rows, or a column sweep over the dense
    transpose ``MT`` (column j non-zero in rows ``R[j, 0] <= i < R[j, 1]``) if it is not empty; both
    sum each row in column order.  ``x`` and ``out`` may be longer than the operator (no slices:
    contiguous arrays keep the loops vectorisable)."""
    n = ptr.size - 1
    if MT.shape[0] > 0:
        if not add:
            for i in range(n):
                out[i] = 0.0
        for j in range(MT.shape[0]):
            xj = x[j]
            a, b = R[j, 0], R[j, 1]
            # views from 0 with a branch-free body: the loop LLVM vectorises (3x faster than indexing
            # from R[j, 0] directly, measured at N = 8)
            row = MT[j, a:b]
            o = out[a:b]
            for i in range(b - a):
                o[i] += row[i] * xj
        return
    for i in range(n):
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            s += val[k] * x[ind[k]]
        if add:
            out[i] += s
        else:
            out[i] = s


@_jit
def _disturbances(t, k, x, p, d):
    if k == DIST_PAPER:
        for i in range(x.size):
            d[i] = paper_d(x[i], t)
        return paper_d0(t), paper_dL(t)
    if k == DIST_CONSTANT:
        for i in range(x.size):
            d[i] = p[DD]
        return p[D0], p[DL]
    with numba.objmode(d0="float64", dL="float64"):
        d0, dL = _call_disturbances(t, x, d)
    return d0, dL


@_jit
def work_arrays(M):
    """Work arrays of :func:`closed_loop_rhs`: (sensors, forces, u, d_hat, d, scalars).

    After a call they hold that evaluation's signals: the sensor rows, the total forces, u(x),
    d_hat(x), d(x) and the scalars (u0, uL, d0, dL, d0_hat, dL_hat, theta_ddot).
    """
    return (np.zeros(6 + 3 * M.nq), np.zeros(2 + M.nq), np.zeros(M.nq), np.zeros(M.nq), np.zeros(M.nq),
            np.zeros(7))


@_jit
def row_value(ptr, ind, val, MT, R, i, x, init, add):
    """Row ``i`` of :func:`csr_matvec` (``out[i]`` equal to ``init`` before the call): the same
    products summed in the same order, so the value is bit-identical to the full product's."""
    if MT.shape[0] > 0:
        acc = init if add else 0.0
        for j in range(MT.shape[0]):
            if R[j, 0] <= i < R[j, 1]:
                acc += MT[j, i] * x[j]
        return acc
    s = 0.0
    for k in range(ptr[i], ptr[i + 1]):
        s += val[k] * x[ind[k]]
    return init + s if add else s


@_jit
def _evaluate(t, Y, M, W, out, full):
    """The closed loop at (t, Y): the laws' signals into ``W`` and, with ``full``, dY/dt into ``out``.

    Without ``full`` only the joint-acceleration row of the plant's dynamics is formed (the exact
    theta'' the laws feed forward), bit-identical to the full evaluation's value.
    Returns the joint acceleration used by the laws (rad/s^2).
    """
    ns, nq = M.ns, M.nq
    p = M.par
    meas, f, uf, dh, dd, sv = W
    csr_matvec(M.C_ptr, M.C_ind, M.C_val, M.C_T, M.C_R, Y, meas, False)
    iw, iw4, iwt = 1, 1 + nq, 5 + 2 * nq
    theta, theta_dot = meas[0], meas[4 + 2 * nq]
    wL, wtL, wxx0, wxxxL = meas[1 + 2 * nq], meas[5 + 3 * nq], meas[2 + 2 * nq], meas[3 + 2 * nq]
    EIv, Ih, m, rho, L = p[EI], p[IH], p[MASS], p[RHO], p[LEN]
    # observer estimates (eq. 14)
    e0 = d0_hat(Y[ns], theta_dot, Ih, p[K1])
    eL = dL_hat(Y[ns + 1], theta_dot, wtL, L, m, p[K2])
    for i in range(nq):
        dh[i] = d_hat(Y[ns + 2 + i], M.x[i], theta_dot, meas[iwt + i], rho, p[K3])
    d0, dL = _disturbances(t, M.dist_kind, M.x, p, dd)
    u0 = u0_law(theta, theta_dot, wxx0, e0, p[THD], Ih, EIv, p[MU1], p[MU2], p[B1])
    if M.estimate:
        a = theta_dd_hat(wxx0, u0, e0, EIv, Ih)
    else:
        a = 0.0
    uL = uL_law(wL, wtL, wxxxL, a, eL, m, L, EIv, p[MU3], p[MU4], p[B2])
    for i in range(nq):
        uf[i] = u_law(M.x[i], meas[iw + i], meas[iwt + i], meas[iw4 + i], a, dh[i], rho, EIv, p[MU5],
                      p[MU6], M.B3[i])
    f[0] = u0 + d0
    f[1] = uL + dL
    for i in range(nq):
        f[2 + i] = uf[i] + dd[i]
    if full:
        csr_matvec(M.A_ptr, M.A_ind, M.A_val, M.A_T, M.A_R, Y, out, False)
        csr_matvec(M.B_ptr, M.B_ind, M.B_val, M.B_T, M.B_R, f, out, True)
    if not M.estimate:
        if full:
            acc = out[M.i_thdd]
        else:
            acc = row_value(M.B_ptr, M.B_ind, M.B_val, M.B_T, M.B_R, M.i_thdd, f,
                            row_value(M.A_ptr, M.A_ind, M.A_val, M.A_T, M.A_R, M.i_thdd, Y, 0.0, False), True)
        a = acc / (1.0 - p[FFS])
        if full:
            for j in range(ns):
                out[j] = out[j] + a * M.ff_resp[j]
        uL = uL + a * p[FFL]
        for i in range(nq):
            uf[i] = uf[i] + a * M.ff[i]
    sv[0], sv[1], sv[2], sv[3], sv[4], sv[5], sv[6] = u0, uL, d0, dL, e0, eL, a
    if full:
        out[ns] = phi0_dot(wxx0, u0, e0, EIv, p[K1])
        out[ns + 1] = phiL_dot(wxxxL, uL, eL, EIv, p[K2])
        for i in range(nq):
            out[ns + 2 + i] = phi_dot(meas[iw4 + i], uf[i], dh[i], EIv, p[K3])
    return a


@_jit
def closed_loop_rhs(t, Y, M, W, out):
    """dY/dt of the closed loop into ``out``; ``W`` from :func:`work_arrays`.

    Returns the joint acceleration used by the laws (rad/s^2).
    """
    return _evaluate(t, Y, M, W, out, True)


@_jit
def all_finite(v):
    """True if every entry of ``v`` is finite."""
    for i in range(v.size):
        if not math.isfinite(v[i]):
            return False
    return True


@_jit
def margins(Y, M, W, g):
    """Relative barrier margins minus the barrier tolerance into ``g`` (3,), as ``ClosedLoop.margins``."""
    nq = M.nq
    p = M.par
    meas = W[0]
    csr_matvec(M.C_ptr, M.C_ind, M.C_val, M.C_T, M.C_R, Y, meas, False)
    g[0] = (p[B1] - abs(meas[0] - p[THD])) / p[B1] - p[TOL]
    g[1] = (p[B2] - abs(meas[1 + 2 * nq])) / p[B2] - p[TOL]
    m3 = 1.0
    for i in range(nq):
        b = M.B3[i]
        v = (b - abs(meas[1 + i])) / (b if b > 0.0 else 1.0)
        if i == 0 or v < m3:
            m3 = v
    g[2] = m3 - p[TOL]


@_jit
def sample_signals(t, Y, M, meas, sv, u, dh, d):
    """The laws' signals at samples (rows of ``Y``) into the output arrays, as :func:`closed_loop_rhs`
    computes them (bit-identical) without forming the state derivative.

    ``meas`` (n_t, 6 + 3 nq) sensor rows (layout of the module docstring), ``sv`` (n_t, 7) scalars
    as in :func:`work_arrays`, ``u``, ``dh``, ``d`` (n_t, nq).
    """
    W = work_arrays(M)
    out = np.empty(0)
    for k in range(t.size):
        _evaluate(t[k], Y[k], M, W, out, False)  # the laws only: no full plant product
        meas[k] = W[0]
        u[k] = W[2]
        dh[k] = W[3]
        d[k] = W[4]
        sv[k] = W[5]
