"""The compiled path's result collected in fixed blocks of samples (flexmodal.fast.blocks) and
the sample follower's progress counter (flexmodal.fast.progress)."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from flexmodal.fast.blocks import BlockCollector

X_OUT = np.linspace(0.0, 1.0, 5)


def _rows(calls):
    """A ``rows(a, b)`` whose signals are a function of the row index alone (and a grid)."""
    def rows(a, b):
        calls.append((a, b))
        r = np.arange(a, b, dtype=float)
        return {"t": 0.01 * r, "x_out": X_OUT, "w": np.sin(r[:, None] + X_OUT[None, :])}
    return rows


def _expected(n):
    r = np.arange(n, dtype=float)
    return {"t": 0.01 * r, "x_out": X_OUT, "w": np.sin(r[:, None] + X_OUT[None, :])}


def test_blocks_are_fixed_rows_whatever_the_calls():
    """Whole blocks are collected once each, at multiples of the block size, however the sampled
    rows arrive; the tail is the rest; the signals are the rows' own, the grid kept once."""
    for arrivals in ([700], [1, 2, 300, 301, 699, 700], [255, 256, 257, 512, 700]):
        calls = []
        bc = BlockCollector(_rows(calls), n_rows=702, block=256)
        for b in arrivals:
            bc.sampled(b)
        assert calls == [(0, 256), (256, 512)] and bc.collected == 512
        assert bc.partial_start(700) == 512
        bc.tail(700)
        sig = bc.signals(700)
        assert calls == [(0, 256), (256, 512), (512, 700)]  # nothing collected twice
        for k, v in _expected(700).items():
            np.testing.assert_array_equal(sig[k], v, err_msg=k)
        assert sig["x_out"] is X_OUT


def test_signals_collect_what_is_left_and_cut_to_n():
    calls = []
    bc = BlockCollector(_rows(calls), n_rows=600, block=256)
    sig = bc.signals(520)  # nothing sampled before: the whole blocks, then the tail
    assert calls == [(0, 256), (256, 512), (512, 520)]
    assert sig["t"].shape == (520,) and sig["w"].shape == (520, 5)
    calls.clear()
    bc = BlockCollector(_rows(calls), n_rows=600, block=256)
    bc.sampled(512)
    assert bc.partial_start(512) == 512
    bc.tail(512)  # a multiple: no partial block
    assert calls == [(0, 256), (256, 512)]
    assert bc.signals(300)["t"].size == 300  # the first samples (a run the guard cut)


def test_no_sample_gives_empty_signals():
    calls = []
    sig = BlockCollector(_rows(calls), n_rows=3, block=4).signals(0)
    assert calls == [(0, 0)] and sig["t"].shape == (0,) and sig["x_out"] is X_OUT


def test_tail_beside_the_blocks_in_another_thread():
    """The calling thread collects the tail while the follower collects the whole blocks: either
    may allocate the arrays first; the result is the rows' own."""
    for _ in range(20):
        calls = []
        bc = BlockCollector(_rows(calls), n_rows=2001, block=64)
        th = threading.Thread(target=bc.sampled, args=(2001,))
        th.start()
        bc.tail(2001)
        th.join()
        sig = bc.signals(2001)
        assert sorted(calls) == [(a, min(a + 64, 2001)) for a in range(0, 2001, 64)]
        for k, v in _expected(2001).items():
            np.testing.assert_array_equal(sig[k], v, err_msg=k)


def test_block_must_be_positive():
    with pytest.raises(ValueError, match="block must be >= 1 row, got 0"):
        BlockCollector(_rows([]), n_rows=3, block=0)


def test_progress_counter_release_and_acquire():
    """``publish`` (compiled) and ``observed``: the value written is the value read, in another
    thread too, while a compiled loop writes rows and then the count."""
    numba = pytest.importorskip("numba")
    from flexmodal.fast.progress import observed, publish

    @numba.njit(nogil=True)
    def writer(rows, st):
        for k in range(rows.shape[0]):
            for j in range(rows.shape[1]):
                rows[k, j] = k + 1.0
            publish(st, 0, k + 1)

    st = np.zeros(2, dtype=np.int64)
    writer(np.empty((1, 1)), np.zeros(1, dtype=np.int64))  # compile first
    assert observed(st, 0) == 0
    rows = np.zeros((20000, 16))
    seen, bad = [], []

    def reader():
        while (n := observed(st, 0)) < rows.shape[0]:
            if n and rows[n - 1, 15] != n:  # every row below the count is written
                bad.append(n)
            seen.append(n)

    th = threading.Thread(target=reader)
    th.start()
    writer(rows, st)
    th.join()
    assert observed(st, 0) == rows.shape[0] and not bad
