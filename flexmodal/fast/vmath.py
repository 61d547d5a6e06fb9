"""``sin`` over an array in a loop that LLVM vectorises: the per-node sine of the paper's disturbance.

The paper's distributed disturbance d(x, t) = 0.02 sin(pi t x / 2) takes one sine per node and
evaluation.  ``math.sin`` compiles to a call into libm, one element at a time, and a loop holding
such a call is not vectorised: at N = 32 (162 nodes) the sines were ~1.0 us of a 6.6 us evaluation,
:func:`vsin` takes ~0.3 us.  It computes the same values in branch-free arithmetic over the array,
which numba/LLVM turns into a SIMD loop; arguments outside the range it is built for go to libm in
a second, rarely taken pass.

``k = round(2 x / pi)``, ``r = x - k pi/2`` with pi/2 in three parts of 33, 33 and 53 bits
(``k * PIO2_1`` and ``k * PIO2_2`` exact for ``|k| < 2^20``), then the Taylor polynomial of ``sin r``
(to r^15) or ``cos r`` (to r^16) on ``|r| <= pi/4`` by the quadrant ``k mod 4`` (truncation below
7e-17 relative), each by Estrin's scheme (a short dependency chain).  ``|x| >= 1e5``, inf and NaN:
libm.  The coefficients are derived here (the Taylor coefficients; the split of pi/2 computed
with mpmath at 300 bits once), not copied.

Accuracy: within 2 ulp of glibc's ``sin`` (``tests/test_fast_vmath.py``, a million arguments;
numpy's own ``sin``, which the numpy path uses, differs from glibc's by up to an ulp as well).  The
sign of a zero result is not kept.

(A vector logarithm for u(x)'s barrier term, within 1 ulp, was 0.3 us faster an evaluation at N = 32
but its code, linked into every compiled entry point, cost ~0.5 s of the first process's compile
time, which has a 10 s budget; not kept.)
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["vsin", "SIN_COEFFS", "COS_COEFFS", "SIN_LIMIT"]

_internal = numba.njit(cache=True, error_model="numpy", no_cpython_wrapper=True)

#: pi/2 in three parts: 33 significant bits, the next 33, the next 53 (mpmath at 300 bits).
PIO2_1 = 1.5707963267341256
PIO2_2 = 6.077100506303966e-11
PIO2_3 = 2.0222662487959506e-21
TWO_OVER_PI = 0.6366197723675814
#: Largest |x| the vector sine reduces itself (|k| < 2^17: the products k * PIO2_1, k * PIO2_2 exact).
SIN_LIMIT = 1e5
#: sin r = r + r^3 (S1 + S2 z + ... + S7 z^6), z = r^2: (-1)^k / (2k + 1)! for k = 1..7.
SIN_COEFFS = tuple((-1.0) ** k / math.factorial(2 * k + 1) for k in range(1, 8))
#: cos r = 1 - z/2 + z^2 (C2 + C3 z + ... + C8 z^6): (-1)^k / (2k)! for k = 2..8.
COS_COEFFS = tuple((-1.0) ** k / math.factorial(2 * k) for k in range(2, 9))
_S1, _S2, _S3, _S4, _S5, _S6, _S7 = SIN_COEFFS
_C2, _C3, _C4, _C5, _C6, _C7, _C8 = COS_COEFFS


@_internal
def vsin(x, out):
    """``out[i] = sin(x[i])`` for 1-D float arrays.

    ``out`` may be ``x`` (each element is read before it is written; an argument left to libm is
    kept in ``out`` until the second pass), but then LLVM's overlap check sends the loop to its
    scalar version, slower than libm: pass another array for speed."""
    n = x.size
    bad = 0
    for i in range(n):
        v = x[i]
        ok = abs(v) < SIN_LIMIT
        bad += 0 if ok else 1
        w = v if ok else 0.0
        k = np.floor(w * TWO_OVER_PI + 0.5)
        r = ((w - k * PIO2_1) - k * PIO2_2) - k * PIO2_3
        z = r * r
        z2 = z * z
        z4 = z2 * z2
        ps = ((_S1 + _S2 * z) + (_S3 + _S4 * z) * z2) + ((_S5 + _S6 * z) + _S7 * z2) * z4
        sn = r + (r * z) * ps
        pc = ((_C2 + _C3 * z) + (_C4 + _C5 * z) * z2) + ((_C6 + _C7 * z) + _C8 * z2) * z4
        cs = (1.0 - 0.5 * z) + z2 * pc
        q = int(k) & 3
        val = cs if (q & 1) == 1 else sn
        val = -val if q >= 2 else val
        out[i] = val if ok else v
    if bad:
        for i in range(n):
            v = out[i]  # |sin| <= 1: only the arguments left to libm are this large (or NaN)
            if not (abs(v) < SIN_LIMIT):
                out[i] = math.sin(v)
