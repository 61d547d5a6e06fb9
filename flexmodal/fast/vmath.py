"""``log`` and ``sin`` over arrays in loops that LLVM vectorises: the per-node transcendentals of the laws.

The per-node laws of the compiled closed loop call one logarithm (the barrier term of u(x)) and
the paper's distributed disturbance one sine per node and evaluation.  ``math.log`` and
``math.sin`` compile to calls into libm, one element at a time, and a loop holding such a call is
not vectorised: at N = 32 (162 nodes) the logarithms' loop took 0.63 us, :func:`vlog` 0.32 us,
and u's loop as a whole 1.45 -> 1.02 us; the sines 1.0 -> 0.3 us (throwaway timings, min of 7).  The
functions here compute the same values in branch-free arithmetic over an array (range reduction by bit
operations or Cody-Waite, then polynomials), which numba/LLVM turns into SIMD loops; elements
outside the range they are built for go to libm in a second, rarely taken pass.

Accuracy: within 1 ulp of glibc's ``log`` and within 2 ulp of its ``sin`` (held by
``tests/test_fast_vmath.py`` on a million arguments each; numpy's own ``log``/``sin``, which the
numpy path uses, differ from glibc's by up to an ulp as well).  The coefficients are derived
here, not copied: Taylor coefficients of ``atanh`` (log) and of ``sin``/``cos``, and the
splits of ln 2 and pi/2 computed with mpmath once (values below).

* ``log x``: ``x = 2^e m`` with ``m`` in [sqrt(2)/2, sqrt(2)) from the bit pattern, then
  ``log m = 2 atanh(s)``, ``s = (m - 1)/(m + 1)``, as ``f - f^2/2 + s (f^2/2 + R(s^2))`` with
  ``f = m - 1`` and the series ``R(z) = sum_k 2 z^k / (2k + 1)`` to k = 11 (|s| <= 0.172, the
  truncation is below 1e-19 relative), evaluated by Estrin's scheme (a short dependency chain);
  ``e ln 2`` in two parts (``e * LN2_HI`` exact).  Non-positive, subnormal, infinite and NaN
  arguments: libm.
* ``sin x``: ``k = round(2 x / pi)``, ``r = x - k pi/2`` with pi/2 in three parts of 33, 33 and 53
  bits (``k * PIO2_1`` and ``k * PIO2_2`` exact for ``|k| < 2^20``), then the Taylor polynomial of
  ``sin r`` (to r^15) or ``cos r`` (to r^16) on ``|r| <= pi/4`` by the quadrant ``k mod 4``
  (truncation below 7e-17 relative).  ``|x| >= 1e5`` (and inf, NaN): libm.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

__all__ = ["vlog", "vsin", "LOG_COEFFS", "SIN_COEFFS", "COS_COEFFS", "SIN_LIMIT"]

_internal = numba.njit(cache=True, error_model="numpy", no_cpython_wrapper=True)

#: ln 2 rounded to 32 significant bits (so ``e * LN2_HI`` is exact for any binary exponent e) and
#: the rest (mpmath at 300 bits).
LN2_HI = 0.6931471806019545
LN2_LO = -4.2009150726810846e-11
#: pi/2 in three parts: 33 significant bits, the next 33, the next 53 (mpmath at 300 bits).
PIO2_1 = 1.5707963267341256
PIO2_2 = 6.077100506303966e-11
PIO2_3 = 2.0222662487959506e-21
TWO_OVER_PI = 0.6366197723675814
#: Largest |x| the vector sine reduces itself (|k| < 2^17: the products k * PIO2_1, k * PIO2_2 exact).
SIN_LIMIT = 1e5
_MANT = 0x000FFFFFFFFFFFFF
#: Mantissa bits of sqrt(2): a larger mantissa is halved (exponent + 1), so m stays in [sqrt2/2, sqrt2).
_SQRT2_MANT = int(np.array([math.sqrt(2.0)]).view(np.int64)[0] & _MANT)
_SMALLEST_NORMAL = 2.2250738585072014e-308
#: R(z) = sum_{k=1..11} 2/(2k + 1) z^k: the coefficients of z^1 .. z^11.
LOG_COEFFS = tuple(2.0 / (2 * k + 1) for k in range(1, 12))
#: sin r = r + r^3 (S1 + S2 z + ... + S7 z^6), z = r^2: (-1)^k / (2k + 1)! for k = 1..7.
SIN_COEFFS = tuple((-1.0) ** k / math.factorial(2 * k + 1) for k in range(1, 8))
#: cos r = 1 - z/2 + z^2 (C2 + C3 z + ... + C8 z^6): (-1)^k / (2k)! for k = 2..8.
COS_COEFFS = tuple((-1.0) ** k / math.factorial(2 * k) for k in range(2, 9))
_L1, _L2, _L3, _L4, _L5, _L6, _L7, _L8, _L9, _L10, _L11 = LOG_COEFFS
_S1, _S2, _S3, _S4, _S5, _S6, _S7 = SIN_COEFFS
_C2, _C3, _C4, _C5, _C6, _C7, _C8 = COS_COEFFS


@intrinsic
def _bits(typingctx, x):
    """The bit pattern of a float64 as an int64 (an LLVM bitcast: no array view to compile)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def _from_bits(typingctx, b):
    """The float64 with the bit pattern of an int64."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@_internal
def vlog(x, out):
    """``out[i] = log(x[i])`` for 1-D float arrays ``x``, ``out`` (not the same memory).

    One loop over the bit patterns (``_bits``; array views of them compiled ~0.3 s longer)."""
    n = x.size
    bad = 0
    for i in range(n):
        v = x[i]
        b = _bits(v)
        mant = b & _MANT
        high = mant > _SQRT2_MANT
        m = _from_bits(mant | ((1022 if high else 1023) << 52))
        e = float(((b >> 52) & 0x7FF) - 1023 + (1 if high else 0))
        bad += 0 if (v >= _SMALLEST_NORMAL and v < math.inf) else 1
        f = m - 1.0
        s = f / (2.0 + f)
        z = s * s
        z2 = z * z
        z4 = z2 * z2
        z8 = z4 * z4
        q0 = (_L1 + _L2 * z) + (_L3 + _L4 * z) * z2
        q1 = (_L5 + _L6 * z) + (_L7 + _L8 * z) * z2
        q2 = (_L9 + _L10 * z) + _L11 * z2
        R = z * ((q0 + q1 * z4) + q2 * z8)
        hfsq = 0.5 * f * f
        out[i] = e * LN2_HI - ((hfsq - (s * (hfsq + R) + e * LN2_LO)) - f)
    if bad:
        for i in range(n):
            v = x[i]
            if not (v >= _SMALLEST_NORMAL and v < math.inf):
                out[i] = math.log(v)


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
