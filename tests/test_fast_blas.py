"""The BLAS products called from compiled code (flexmodal.fast.blas) against numpy's matmul."""

from __future__ import annotations

import numpy as np
import pytest

numba = pytest.importorskip("numba")

from flexmodal.fast import blas  # noqa: E402


@numba.njit
def _gemv(a, off, x, y, yoff, rows, cols):
    blas.gemv_rows(a[off:], x, y[yoff:], rows, cols)


@numba.njit
def _gemm(a, b, c, coff, m, k, n, beta):
    return blas.gemm_acc(a, b, c[coff:], m, k, n, beta)


@pytest.mark.parametrize("rows, cols", [(1, 1), (9, 58), (33, 164), (65, 164), (200, 300)])
def test_gemv_rows_adds_the_product_into_the_rows(rows, cols):
    """``y[r0:r0+rows] += A x`` from offsets inside larger arrays; blocks above OpenBLAS's
    single-thread size (65 x 164, 200 x 300) run in row chunks, each row's dot product unchanged."""
    rng = np.random.default_rng(rows * 1000 + cols)
    a = rng.standard_normal(rows * cols + 7)
    x = rng.standard_normal(cols + 3)  # longer than the operator: only x[:cols] is read
    y = rng.standard_normal(rows + 10)
    ref = y.copy()
    ref[4:4 + rows] += a[5:5 + rows * cols].reshape(rows, cols) @ x[:cols]
    _gemv(a, 5, x, y, 4, rows, cols)
    # sums of cols products in BLAS's order against numpy's: rounding of O(sum |terms|)
    scale = np.abs(a[5:5 + rows * cols].reshape(rows, cols)) @ np.abs(x[:cols]) + np.abs(ref[4:4 + rows])
    np.testing.assert_allclose(y[4:4 + rows], ref[4:4 + rows], rtol=0, atol=4 * cols * 2.2e-16 * scale.max())
    np.testing.assert_array_equal(y[:4], ref[:4])  # nothing outside the rows written
    np.testing.assert_array_equal(y[4 + rows:], ref[4 + rows:])


@pytest.mark.parametrize("m, k, n, beta", [(2, 8, 56, 1.0), (1, 32, 162, 0.0), (3, 17, 5, 0.5)])
def test_gemm_acc_is_the_row_major_product(m, k, n, beta):
    rng = np.random.default_rng(m + 10 * k + 100 * n)
    a, b = rng.standard_normal(m * k), rng.standard_normal(k * n)
    c = rng.standard_normal(m * n + 3)
    ref = c.copy()
    ref[3:] = (a.reshape(m, k) @ b.reshape(k, n) + beta * c[3:].reshape(m, n)).ravel()
    assert _gemm(a, b, c, 3, m, k, n, beta) == 0
    scale = (np.abs(a.reshape(m, k)) @ np.abs(b.reshape(k, n))).max() + np.abs(ref).max()
    np.testing.assert_allclose(c[3:], ref[3:], rtol=0, atol=4 * k * 2.2e-16 * scale)
    np.testing.assert_array_equal(c[:3], ref[:3])
