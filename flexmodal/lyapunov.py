"""The Lyapunov function of Theorem 2, eqs. (27)-(30) and (15), evaluated numerically."""

from __future__ import annotations

import numpy as np

from .backends import NUMPY
from .controllers.paper_laws import lyapunov_channel

__all__ = ["channel_V", "lyapunov_parts", "decay_rate_bound", "BLOCK"]


#: Entries of a row block of :func:`channel_V` (32 768 doubles, 256 kB: a dozen temporaries of one
#: block stay in a core's 2 MB L2 cache).
BLOCK = 32768


def channel_V(e, e_dot, inertia: float, B) -> np.ndarray:
    """``1/2 J S^2 Lam + 1/2 e^2 Lam + 1/2 e^2`` (eqs. 28-30 integrand), with S = e + e_dot.

    A field (2-D ``e``, time on the first axis) larger than :data:`BLOCK` entries is evaluated in
    blocks of rows: the law's ~17 elementwise passes then run in cache instead of streaming a
    2 001 x 162 array (2.6 MB at N = 32) through memory each time (4.6 -> 3.5 ms at N = 32).
    Every entry is the same elementwise computation, so the values are bit-identical.  (Half the
    blocks in a second thread was slower: 2.82 -> 3.52 ms at N = 32, median of 15, interleaved.)
    """
    e = np.asarray(e, dtype=float)
    e_dot = np.asarray(e_dot, dtype=float)
    if e.ndim < 2 or e.shape != e_dot.shape or e.size <= BLOCK:
        return lyapunov_channel(NUMPY, e, e_dot, inertia, B)
    out = np.empty(e.shape)
    step = max(1, BLOCK // e.shape[-1])
    for i in range(0, e.shape[0], step):
        out[i:i + step] = lyapunov_channel(NUMPY, e[i:i + step], e_dot[i:i + step], inertia, B)
    return out


def lyapunov_parts(*, e1, e1_dot, e2, e2_dot, e3, e3_dot, weights, I_h, m, rho, B1, B2, B3,
                   d0_tilde, dL_tilde, d_tilde, V3=None) -> dict[str, np.ndarray]:
    """V1, V2, V3, V_ob and V = their sum.

    Field arrays (``e3``, ``e3_dot``, ``B3``, ``d_tilde``) have the field nodes on their last
    axis; ``weights`` are the nodes' quadrature weights (m).  Units: J-like (the paper's V
    mixes units; each part is reported as computed).  ``V3``: the field part already evaluated
    from the same definition (the compiled path's sampler: column
    :data:`flexmodal.fast.kernels.SV_V3`), else computed here from ``e3``, ``e3_dot``.
    """
    V1 = channel_V(e1, e1_dot, I_h, B1)
    V2 = channel_V(e2, e2_dot, m, B2)
    V3 = channel_V(e3, e3_dot, rho, B3) @ weights if V3 is None else np.asarray(V3, dtype=float)
    Vob = 0.5 * (np.asarray(d0_tilde) ** 2 + np.asarray(dL_tilde) ** 2 + (np.asarray(d_tilde) ** 2) @ weights)
    return {"V1": V1, "V2": V2, "V3": V3, "V_ob": Vob, "V": V1 + V2 + V3 + Vob}


def decay_rate_bound(gains, params) -> float:
    """The largest lambda allowed by eq. (38): min(2 mu1/I_h, 2 mu3/m, 2 mu5/rho, 2, 2 k_i - 2/gamma_i).

    ``2 mu3 / m`` is omitted when m = 0 (no tip channel).
    """
    g, p = gains, params
    cands = [2 * g.mu1 / p.I_h, 2 * g.mu5 / p.rho, 2.0,
             2 * g.k1 - 2 / g.gamma1, 2 * g.k2 - 2 / g.gamma2, 2 * g.k3 - 2 / g.gamma3]
    if p.m > 0:
        cands.append(2 * g.mu3 / p.m)
    return float(min(cands))
