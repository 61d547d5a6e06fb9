"""The data the compiled closed loop runs on, built from a numpy :class:`~flexmodal.closedloop.ClosedLoop`.

The plant is read through the public :class:`~flexmodal.plant_protocol.Plant` protocol: both
plants are linear in the state and affine in the forces, so probing ``rhs`` and a sampler of the
controller's declared ``measures`` with unit vectors yields their operators exactly (the
Galerkin plant's dense modal matrices, the FD plant's banded stencils), stored as CSR.
The probe is verified on a random state; a plant that is not linear is reported as
unsupported (the caller falls back to numpy).  Where the sensors' field rows are one matrix of
mode shapes (:func:`field_block`, the Galerkin plant) they are stored once, as that matrix.

The closed loop is read through its public interface: the controller's registry name (only
``"paper"`` has generated kernels), its declared states
(:attr:`~flexmodal.closedloop.ClosedLoop.state_index`), the theta'' feed-forward derived from
its law (:attr:`~flexmodal.closedloop.ClosedLoop.feedforward`,
:attr:`~flexmodal.closedloop.ClosedLoop.theta_ddot_mode`), its bounds and the node positions.
Nothing here needs numba.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from ..closedloop import ClosedLoop
from ..disturbances import paper_disturbances
from . import _generated_paper as gen

__all__ = ["CompiledModel", "Unsupported", "build_model", "pack", "PAR", "DIST_PAPER", "DIST_CONSTANT",
           "DIST_CALLBACK", "COMPILED_CONTROLLERS", "field_block", "FIELD_RTOL", "IV_OP", "OP_CSR",
           "OP_SWEEP", "OP_BLOCK", "BLOCK_FILL"]

#: Registry names of the controllers with generated kernels (:mod:`flexmodal.fast.codegen`).
COMPILED_CONTROLLERS = ("paper",)
#: The state layout the kernels assume for the paper controller (after the plant's states).
_PAPER_STATES = (("phi0", "scalar"), ("phiL", "scalar"), ("phi", "nodes"))

#: Layout of :attr:`CompiledModel.par` (the kernels index it by position).
PAR = ("EI", "I_h", "m", "rho", "L", "theta_d", "B1", "B2", "mu1", "mu2", "mu3", "mu4", "mu5", "mu6",
       "k1", "k2", "k3", "ffL", "ff_slope", "barrier_tol", "d0", "dL", "d")
#: :attr:`CompiledModel.dist_kind` (no unit): the paper's disturbances (section 5), evaluated by the
#: generated formulas inside the kernels.
DIST_PAPER = 0
#: :attr:`CompiledModel.dist_kind` (no unit): constant d0 (N m), dL (N) and d (N/m), held in the
#: model's parameters.
DIST_CONSTANT = 1
#: :attr:`CompiledModel.dist_kind` (no unit): any other disturbance, evaluated by a Python callback
#: (numba object mode), so slower than the other two kinds.
DIST_CALLBACK = 2


class Unsupported(Exception):  # noqa: N818 (a reason, not an error)
    """The scenario has no compiled kernels; the message says why (shown in the fallback notice)."""


class CompiledModel(NamedTuple):
    """Closed-loop data: the named parts, and the two arrays the kernels read (:func:`pack`).

    ``iv`` (int64) holds the sizes, flags, the offsets of every part and the integer parts (CSR
    pointers and indices, the dense columns' row ranges); ``fv`` (float) the float parts.
    ``F_T``, ``F_s``, ``F_pos``, ``F_rate`` are the shared field block of the sensors
    (:func:`field_block`; empty if the plant has none), and ``C_*`` the sensor rows outside it.  Two
    arrays instead of a tuple of twenty keep numba's compile time down (each compiled function
    handles its arguments' members).
    """

    ns: int
    nq: int
    i_thdd: int
    estimate: bool
    dist_kind: int
    A_ptr: np.ndarray
    A_ind: np.ndarray
    A_val: np.ndarray
    A_T: np.ndarray
    A_R: np.ndarray
    B_ptr: np.ndarray
    B_ind: np.ndarray
    B_val: np.ndarray
    B_T: np.ndarray
    B_R: np.ndarray
    C_ptr: np.ndarray
    C_ind: np.ndarray
    C_val: np.ndarray
    C_T: np.ndarray
    C_R: np.ndarray
    x: np.ndarray
    B3: np.ndarray
    ff: np.ndarray
    ff_resp: np.ndarray
    par: np.ndarray
    weights: np.ndarray
    F_T: np.ndarray
    F_s: np.ndarray
    F_pos: np.ndarray
    F_rate: np.ndarray
    iv: np.ndarray
    fv: np.ndarray

    @property
    def n_states(self) -> int:
        """Closed-loop state length: plant states + 2 + field nodes."""
        return self.ns + 2 + self.nq


def _measure_row(meas) -> np.ndarray:
    """The sensor vector, position readings first, then rate readings (see :mod:`.kernels`)."""
    return np.concatenate([[meas.theta], meas.w, meas.w_xxxx, [meas.w_L, meas.w_xx_0, meas.w_xxx_L],
                           [meas.theta_dot], meas.w_t, [meas.w_t_L]])


def _measure_rows(meas) -> np.ndarray:
    """:func:`_measure_row` of readings of many states (scalars (n, 1), fields (n, nq)): (n, rows)."""
    return np.hstack([meas.theta, meas.w, meas.w_xxxx, meas.w_L, meas.w_xx_0, meas.w_xxx_L,
                      meas.theta_dot, meas.w_t, meas.w_t_L])


#: Operators with at least this fraction of non-zeros are stored dense (transposed, for a SIMD
#: column sweep) instead of CSR: the Galerkin dynamics (25 % filled), sensor and input maps; the FD
#: stencils (at most 13 % filled) stay CSR.  A vectorised dense sweep costs about a sixth of a CSR
#: entry per entry (measured), so dense pays from ~0.15 up.
DENSE_FILL = 0.2


#: Operator storage (:attr:`CompiledModel.iv`, no unit): CSR rows (sparse operators).
OP_CSR = 0
#: Operator storage: the dense band transposed, swept column by column over each column's rows.
OP_SWEEP = 1
#: Operator storage: the dense band row-major, one BLAS gemv (:mod:`flexmodal.fast.blas`).
OP_BLOCK = 2
#: A dense operator whose band (the rows its columns reach) is at least this full is stored as a
#: block for BLAS (the Galerkin input map: full), else for the sweep, which skips each column's
#: zeros (the Galerkin dynamics: a quarter full; the six point readings of the sensors).  gemv does
#: a full band's entries ~2.8x faster than the sweep (0.46 against 1.28 us at N = 32, measured), so
#: it pays from about 0.4 filled.
BLOCK_FILL = 0.5


def _csr(M: np.ndarray, dense: bool | None = None) -> tuple[np.ndarray, ...]:
    """(indptr, indices, data, dense transpose or an empty (0, 0) array, per-column [first, end) rows
    of the non-zeros (the dense sweep skips the rest)) of an operator.

    ``dense`` None: dense if at least :data:`DENSE_FILL` of the entries are non-zero.  A dense
    operator's CSR parts are empty (``indptr`` all zero): the kernels sweep its transpose only."""
    nz = M != 0
    if dense is None:
        dense = np.count_nonzero(nz) >= DENSE_FILL * M.size
    any_nz = nz.any(axis=0)
    rows = np.zeros((M.shape[1], 2), dtype=np.int64)  # all-zero columns keep [0, 0)
    rows[any_nz, 0] = np.argmax(nz, axis=0)[any_nz]
    rows[any_nz, 1] = M.shape[0] - np.argmax(nz[::-1], axis=0)[any_nz]
    if dense:
        return (np.zeros(M.shape[0] + 1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0),
                np.ascontiguousarray(M.T, dtype=float), rows)
    c = sp.csr_array(M)
    c.sort_indices()
    return c.indptr.astype(np.int64), c.indices.astype(np.int64), c.data.astype(float), np.zeros((0, 0)), rows


#: Relative tolerance (no unit) of :func:`field_block`'s check that the w_xxxx rows are the w rows
#: scaled per column: both entries are the plant's roundings of the same mode shape (the Galerkin
#: plant's w_xxxx is beta^4 times its w), so they agree to a few ulp; 8 eps leaves room for that and
#: nothing else.
FIELD_RTOL = 8 * float(np.finfo(float).eps)


def _sensor_blocks(nq: int) -> tuple[slice, slice, slice]:
    """Rows of w, w_xxxx and w_t at the nodes in the sensor vector (:func:`_measure_row`)."""
    return slice(1, 1 + nq), slice(1 + nq, 1 + 2 * nq), slice(5 + 2 * nq, 5 + 3 * nq)


def field_block(C: np.ndarray, nq: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """The shared field block of a sensor operator, or None.

    A Galerkin plant reads its field at the nodes through one matrix: ``w = Phi q``,
    ``w_t = Phi q_dot`` and ``w_xxxx = Phi (s * q)`` (``s`` = beta^4 per mode).  Found in ``C``
    (rows as in :mod:`flexmodal.fast.kernels`) it lets the kernels read ``Phi`` once for the three
    fields, a third of the sensor operator's memory traffic (:func:`flexmodal.fast.kernels.sensors`).

    Returns
    -------
    (F_T, F_s, F_pos, F_rate) or None
        ``F_T`` (n_f, nq) is ``Phi`` transposed (mode j's values at the nodes in row j), ``F_s`` (n_f,)
        the w_xxxx scale per mode (1/m^4), ``F_pos``, ``F_rate`` (n_f,) the state columns of q and
        q_dot.  None unless: the w and w_t rows read disjoint column sets of one size, the w_t block
        equals the w block exactly, the w_xxxx rows read only the w columns and equal the w block
        scaled per column to :data:`FIELD_RTOL`, and the block is dense (``DENSE_FILL``; a
        finite-difference plant's identity-like rows stay in the general operator).
    """
    rw, r4, rt = _sensor_blocks(nq)
    W, W4, WT = C[rw], C[r4], C[rt]
    pos = np.flatnonzero(np.any(W != 0, axis=0))
    rate = np.flatnonzero(np.any(WT != 0, axis=0))
    if pos.size == 0 or pos.size != rate.size or np.intersect1d(pos, rate).size:
        return None
    Phi = W[:, pos]
    if (not np.array_equal(Phi, WT[:, rate]) or np.count_nonzero(Phi) < DENSE_FILL * Phi.size
            or np.any(np.delete(W4, pos, axis=1) != 0)):
        return None
    P4 = W4[:, pos]
    nz = Phi != 0
    if np.any(P4[~nz] != 0):
        return None
    k = np.argmax(np.abs(Phi), axis=0)  # each mode's largest value: its ratio is the scale (checked below)
    cols = np.arange(Phi.shape[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = P4[k, cols] / Phi[k, cols]
    if not np.all(np.isfinite(scale)) or np.any(np.abs(Phi * scale - P4) > FIELD_RTOL * np.abs(P4)):
        return None
    return np.ascontiguousarray(Phi.T), scale.astype(float), pos.astype(np.int64), rate.astype(np.int64)


def plant_operators(plant, controller) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Dense (A, B, C, i_thdd) of a linear plant, probed through its protocol and verified.

    ``dy/dt = A y + B [f0, fL, f]``, sensor vector ``C y`` (the paper ``controller``'s declared
    ``measures`` through ``plant.sampler``, rows as in :mod:`flexmodal.fast.kernels`),
    ``theta_ddot(ydot) = ydot[i_thdd]``.  Raises :class:`Unsupported` if the plant is not linear.
    """
    ns = int(plant.n_states)
    sampler = plant.sampler(controller.measures)

    def measure(y):
        return controller.readings(sampler(y))

    nq = np.asarray(plant.x_nodes).size
    zf = np.zeros(nq)
    eye = np.eye(ns)
    A = np.column_stack([plant.rhs(eye[j], 0.0, 0.0, zf) for j in range(ns)])
    Bcols = [plant.rhs(np.zeros(ns), 1.0, 0.0, zf), plant.rhs(np.zeros(ns), 0.0, 1.0, zf)]
    eye_q = np.eye(nq)
    Bcols += [plant.rhs(np.zeros(ns), 0.0, 0.0, eye_q[k]) for k in range(nq)]
    B = np.column_stack(Bcols)
    # the readings of every unit state in one batch (Sampler.many: products with unit vectors, exact)
    C = np.ascontiguousarray(_measure_rows(controller.readings(sampler.many(eye))).T)
    probe = [plant.theta_ddot(eye[j]) for j in range(ns)]
    hits = [j for j, v in enumerate(probe) if v == 1.0]
    if len(hits) != 1 or any(v != 0.0 for j, v in enumerate(probe) if j != hits[0]):
        raise Unsupported("the plant's theta_ddot is not one component of its state derivative")
    rng = np.random.default_rng(0)
    y = rng.standard_normal(ns) * 1e-3
    u = rng.standard_normal(2 + nq)
    ref = plant.rhs(y, u[0], u[1], u[2:])
    mine = A @ y + B @ u
    scale = np.abs(A) @ np.abs(y) + np.abs(B) @ np.abs(u) + 1e-300
    # rounding of a sum of |terms| <= ns + nq terms: 1e-12 of the term magnitudes is ample
    if not np.all(np.abs(ref - mine) <= 1e-12 * scale.max()):
        raise Unsupported("the plant is not linear in its state and forces")
    mref = _measure_row(measure(y))
    if not np.all(np.abs(mref - C @ y) <= 1e-12 * (np.abs(C) @ np.abs(y)).max()):
        raise Unsupported("the plant's measurements are not linear in its state")
    return A, B, C, hits[0]


def _disturbance_kind(dist, x: np.ndarray) -> tuple[int, tuple[float, float, float]]:
    """Paper disturbances and constants run compiled; anything else is called back in Python."""
    paper = paper_disturbances().sources
    ts = (0.0, 0.37, 1.3, 7.9, 19.1)
    if dict(dist.sources) == paper:
        xs = x[np.unique(np.linspace(0, x.size - 1, min(x.size, 9)).astype(int))]  # ends and 7 between
        d0 = np.array([gen.paper_d0(t) for t in ts])
        d = np.array([[gen.paper_d(xi, t) for xi in xs] for t in ts])
        ref = [dist.at(t, xs) for t in ts]
        # the generated formulas and the numpy ones round differently: 1e-15 of O(0.2) values
        if (np.allclose(d0, [r[0] for r in ref], rtol=0, atol=1e-14)
                and np.allclose(d, [r[2] for r in ref], rtol=0, atol=1e-14)
                and np.allclose(d0, [r[1] for r in ref], rtol=0, atol=1e-14)):
            return DIST_PAPER, (0.0, 0.0, 0.0)
    try:
        c = tuple(float(dist.sources[k]) for k in ("d0", "dL", "d"))
    except (KeyError, ValueError, TypeError):
        c = None
    if c is not None and all(np.isfinite(c)):
        ref = [dist.at(t, x) for t in ts]
        if all(r[0] == c[0] and r[1] == c[1] and np.all(r[2] == c[2]) for r in ref):
            return DIST_CONSTANT, c
    return DIST_CALLBACK, (0.0, 0.0, 0.0)


def build_model(loop: ClosedLoop) -> CompiledModel:
    """The :class:`CompiledModel` of a closed loop (raises :class:`Unsupported` with the reason)."""
    c = loop.controller
    if c.name not in COMPILED_CONTROLLERS:
        raise Unsupported(f"no compiled kernels for controller {c.name!r} (compiled: "
                          f"{', '.join(COMPILED_CONTROLLERS)})")
    ns, nq = int(loop.plant.n_states), int(np.asarray(loop.x).size)
    if (tuple(c.states) != _PAPER_STATES
            or loop.state_index != (ns, ns + 1, slice(ns + 2, ns + 2 + nq))
            or loop.n_states != ns + 2 + nq):
        raise Unsupported(f"controller {c.name!r}: states {c.states} are not laid out as the kernels' "
                          f"{_PAPER_STATES}")
    mode = loop.theta_ddot_mode
    if mode == "none":
        raise Unsupported(f"controller {c.name!r} does not use theta''; the kernels do")
    sc = loop.scenario
    A, B, C, i_thdd = plant_operators(loop.plant, c)
    field = field_block(C, nq)
    C_dense = None
    if field is None:
        field = (np.zeros((0, nq)), np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
    else:  # the field rows leave the general operator (the kernels add them from the block)
        C = C.copy()
        for rows in _sensor_blocks(nq):
            C[rows] = 0.0
        # the six point readings left: each column touches a few adjacent rows, which the dense
        # column sweep visits alone, where CSR would loop over all 6 + 3 nq rows
        C_dense = True
    x = np.array(loop.x, dtype=float)  # a writable copy: one numba type for every plant
    kind, (c0, cL, cd) = _disturbance_kind(sc.disturbances, x)
    g, beam = c.gains, c.params
    ff = loop.feedforward
    ffL, ff_u, ff_resp, ff_slope = ((0.0, np.zeros(nq), np.zeros(ns), 0.0) if ff is None else ff)
    par = np.array([beam.EI, beam.I_h, beam.m, beam.rho, beam.L, c.theta_d, c.B1, c.B2, g.mu1, g.mu2,
                    g.mu3, g.mu4, g.mu5, g.mu6, g.k1, g.k2, g.k3, float(ffL), float(ff_slope),
                    sc.solver.barrier_tol, c0, cL, cd], dtype=float)
    parts = (ns, nq, int(i_thdd), mode == "estimate", int(kind), *_csr(A), *_csr(B), *_csr(C, C_dense), x,
             np.array(c.B3_nodes, dtype=float), np.array(np.broadcast_to(ff_u, x.shape), dtype=float),
             np.array(ff_resp, dtype=float), par, np.array(loop.weights, dtype=float), *field)
    return CompiledModel(*parts, *pack(parts))


#: Layout of the head of :attr:`CompiledModel.iv`: sizes and flags, then :data:`IV_OP` entries per
#: operator (A, B, C: rows, columns, then the offsets of ptr, ind, R in ``iv`` and of val, dense band
#: in ``fv``, then the storage (:data:`OP_CSR`, :data:`OP_SWEEP`, :data:`OP_BLOCK`), the band's first
#: row and its width), then the offsets of x, B3, ff, ff_resp, par, weights in ``fv``, then the field block
#: (:func:`field_block`): its number of modes (0: none), the offsets of F_T and F_s in ``fv`` and of
#: F_pos and F_rate in ``iv``.
IV_NS, IV_NQ, IV_THDD, IV_EST, IV_DIST = range(5)
IV_OPS = 5
#: Entries of :attr:`CompiledModel.iv`'s head per operator.
IV_OP = 10
IV_FLOATS = IV_OPS + 3 * IV_OP
IV_FIELD = IV_FLOATS + 6
IV_HEAD = IV_FIELD + 5


def pack(parts) -> tuple[np.ndarray, np.ndarray]:
    """(iv, fv) of the parts of a :class:`CompiledModel` (in its field order, without iv and fv)."""
    head = np.zeros(IV_HEAD, dtype=np.int64)
    head[:5] = [int(v) for v in parts[:5]]
    ints, floats = [head], []
    ni, nf = IV_HEAD, 0

    def put_i(a):
        nonlocal ni
        ints.append(np.ascontiguousarray(a, dtype=np.int64).ravel())
        ni += ints[-1].size
        return ni - ints[-1].size

    def put_f(a):
        nonlocal nf
        floats.append(np.ascontiguousarray(a, dtype=float).ravel())
        nf += floats[-1].size
        return nf - floats[-1].size

    for k in range(3):
        ptr, ind, val, MT, R = parts[5 + 5 * k:10 + 5 * k]
        h = IV_OPS + IV_OP * k
        head[h:h + 2] = ptr.size - 1, R.shape[0]
        head[h + 2] = put_i(ptr)
        head[h + 3] = put_i(ind)
        head[h + 4] = put_i(R)
        head[h + 5] = put_f(val)
        # a dense operator as the band of rows its columns reach (B: the 33 acceleration rows of 66):
        # a filled band as a row-major block (BLAS), else transposed for the column sweep (each
        # column's values contiguous); half the memory of the full matrix either way
        used = R[:, 1] > R[:, 0]
        r0, r1 = (int(R[used, 0].min()), int(R[used, 1].max())) if MT.shape[0] > 0 and used.any() else (0, 0)
        kind = OP_CSR if MT.shape[0] == 0 else (
            OP_BLOCK if np.sum(R[:, 1] - R[:, 0]) >= BLOCK_FILL * (r1 - r0) * R.shape[0] else OP_SWEEP)
        head[h + 6] = put_f(MT[:, r0:r1].T if kind == OP_BLOCK else MT[:, r0:r1])
        head[h + 7] = kind
        head[h + 8], head[h + 9] = r0, r1 - r0
    for k, a in enumerate(parts[20:26]):
        head[IV_FLOATS + k] = put_f(a)
    F_T, F_s, F_pos, F_rate = parts[26:30]
    head[IV_FIELD] = F_s.size
    head[IV_FIELD + 1] = put_f(F_T)
    head[IV_FIELD + 2] = put_f(F_s)
    head[IV_FIELD + 3] = put_i(F_pos)
    head[IV_FIELD + 4] = put_i(F_rate)
    return np.concatenate(ints), np.concatenate(floats)
