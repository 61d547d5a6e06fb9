"""The vectorised log and sine of the fast path (:mod:`flexmodal.fast.vmath`) against libm.

The reference is glibc's ``math.log``/``math.sin`` (correctly rounded in almost all cases), the
functions the compiled laws called before; the bound is in ulp of the reference.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

numba = pytest.importorskip("numba")

from flexmodal.fast import vmath  # noqa: E402


@numba.njit
def _vlog(x):
    out = np.empty_like(x)
    vmath.vlog(x, out)
    return out


@numba.njit
def _vsin(x, in_place):
    if in_place:
        y = x.copy()
        vmath.vsin(y, y)
        return y
    out = np.empty_like(x)
    vmath.vsin(x, out)
    return out


def _ulp(got, ref):
    return np.abs(got - ref) / np.spacing(np.abs(ref))


def test_vector_log_is_within_one_ulp_of_libm():
    rng = np.random.default_rng(5)
    # the barrier logs' range (>= ln 2 arguments near 2 and growing towards a bound) and all of double
    x = np.concatenate([2 + rng.exponential(0.01, 200_000), 2 + 10 ** rng.uniform(-12, 12, 200_000),
                        rng.uniform(0.5, 2.0, 200_000), 10 ** rng.uniform(-307, 308, 400_000),
                        np.nextafter(np.sqrt(2.0) / 2, [0, 1]), np.nextafter(np.sqrt(2.0), [0, 3]),
                        [1.0, 2.0]])
    ref = np.array([math.log(v) for v in x])
    got = _vlog(x)
    nz = ref != 0
    assert _ulp(got[nz], ref[nz]).max() <= 1.0
    assert np.all(got[~nz] == 0.0) and got[-2] == 0.0  # log 1 exactly
    assert abs(got[-1] - math.log(2.0)) <= np.spacing(math.log(2.0))


def test_vector_log_leaves_the_special_arguments_to_libm():
    x = np.array([0.0, -0.0, -1.0, np.inf, -np.inf, np.nan, 5e-324, 1e-310, 3.0])
    got = _vlog(x)
    assert got[0] == -np.inf and got[1] == -np.inf and np.isnan(got[2]) and got[3] == np.inf
    assert np.isnan(got[4]) and np.isnan(got[5])
    assert got[6] == math.log(5e-324) and got[7] == math.log(1e-310)  # subnormals: libm itself
    assert abs(got[8] - math.log(3.0)) <= np.spacing(math.log(3.0))


@pytest.mark.parametrize("in_place", [False, True])
def test_vector_sine_is_within_two_ulp_of_libm(in_place):
    rng = np.random.default_rng(6)
    # the paper disturbance's arguments (0.5 pi t x, t <= 20 s, x <= 1 m), small ones, up to the limit
    x = np.concatenate([rng.uniform(0.0, 32.0, 300_000), rng.uniform(-1e5, 1e5, 300_000),
                        10 ** rng.uniform(-300, 0, 200_000) * rng.choice([-1, 1], 200_000),
                        np.arange(-64, 65) * (np.pi / 4), [0.0, -0.0]])
    ref = np.array([math.sin(v) for v in x])
    got = _vsin(x, in_place)
    # 2 ulp of the result; near a zero of sin (x close to k pi/2 multiples of pi) the result is
    # tiny and the three-part reduction keeps it to that too (slack: 2^-30 ulp of x)
    tol = 2.0 * np.spacing(np.abs(ref)) + 2.0 * np.spacing(np.abs(x)) * 2.0 ** -30
    assert np.all(np.abs(got - ref) <= tol)
    assert got[-1] == 0.0 and got[-2] == 0.0  # (the sign of a zero result is not kept)


def test_vector_sine_leaves_large_and_special_arguments_to_libm():
    x = np.array([1e5, -3e7, 1e300, np.inf, -np.inf, np.nan, 99999.0])
    got = _vsin(x, False)
    for g, v in zip(got[:3], x[:3], strict=True):
        assert g == math.sin(v)
    assert np.isnan(got[3]) and np.isnan(got[4]) and np.isnan(got[5])
    assert abs(got[6] - math.sin(99999.0)) <= 2 * np.spacing(1.0)
