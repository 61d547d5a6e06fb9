"""Result signals collected in fixed blocks of samples while the compiled integration goes on.

:func:`flexmodal.simulate.collect` on all 2 001 samples of a paper run at N = 32 takes ~17 ms
after the integration (~40 ms).  The DOP853 run (:func:`flexmodal.fast.stepper.dop853`) has a
second thread evaluate the samples as the integration writes them
(:class:`flexmodal.fast.stepper.SampleFollower`); a :class:`BlockCollector` there collects every
whole block of :data:`BLOCK` samples as soon as its rows are evaluated, so only the last,
partial block is left when the integration ends (the calling thread collects it, beside the
follower finishing the whole blocks).

The blocks start at fixed rows (0, BLOCK, 2 BLOCK, ...), whatever the threads' timing, so a run's
result is the same every time.  Each signal of a sample is computed from that sample's row alone,
but the BLAS row products in :func:`~flexmodal.simulate.collect` (fields, quadratures) round with
the block size: the signals of a blocked collection differ from one collection of all samples
by rounding (within 1e-14 of each signal's largest value at N = 6: ``tests/test_fast_path.py``,
``test_followed_integration_is_the_integration_alone``).
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np

from ..results import GRIDS

__all__ = ["BlockCollector", "BLOCK"]

#: Samples per block.  Each :func:`~flexmodal.simulate.collect` call costs ~0.3 ms besides its rows
#: (at N = 32); the last, partial block is collected when the integration has ended.
BLOCK = 256


def _rows_like(v, n: int) -> np.ndarray:
    """An empty array of ``n`` rows shaped and typed as the rows of ``v``."""
    return np.empty((n, *np.shape(v)[1:]), np.result_type(v))


class BlockCollector:
    """A run's result signals, collected block by block from ``rows(a, b)``.

    ``rows(a, b)`` returns the signals of rows a to b - 1 as :func:`~flexmodal.simulate.collect`
    does.

    Parameters
    ----------
    rows : callable
        ``rows(a, b) -> dict`` of signals; time series have ``b - a`` rows,
        :data:`~flexmodal.results.GRIDS` are the same for every block.
    n_rows : int
        Samples the run can have at most (the sample arrays' rows).
    block : int, optional
        Rows per block (default :data:`BLOCK`).

    One thread calls :meth:`sampled` (rows below ``b`` are sampled, in increasing ``b``): it
    collects the whole blocks below ``b``.  Once the run's ``n`` samples are known and sampled,
    another thread may collect the last, partial block with :meth:`tail` at the same time.
    :meth:`signals` (after both) collects whatever is left and returns the first ``n`` rows.
    """

    def __init__(self, rows: Callable[[int, int], dict[str, np.ndarray]], n_rows: int,
                 block: int | None = None) -> None:
        block = BLOCK if block is None else block
        if block < 1:
            raise ValueError(f"block must be >= 1 row, got {block}")
        self._rows, self._n_rows, self._block = rows, int(n_rows), int(block)
        self._done = 0  # whole blocks collected: rows below
        self._tail = -1  # the run's samples if its partial block is collected, else -1
        self._out: dict[str, np.ndarray] | None = None
        self._lock = threading.Lock()

    @property
    def collected(self) -> int:
        """Rows of whole blocks collected so far."""
        return self._done

    def sampled(self, b: int) -> None:
        """Rows below ``b`` are sampled: collect every whole block among them."""
        end = (int(b) // self._block) * self._block
        while self._done < end:
            self._collect(self._done, self._done + self._block)
            self._done += self._block

    def partial_start(self, n: int) -> int:
        """The first row of the last, partial block of ``n`` rows (``n`` if there is none)."""
        return (int(n) // self._block) * self._block

    def tail(self, n: int) -> None:
        """Collect the partial block of a run of ``n`` samples (rows from the last multiple of the
        block size), all of them sampled; nothing if ``n`` is a multiple."""
        n = int(n)
        a = self.partial_start(n)
        if n > a:
            self._collect(a, n)
        self._tail = n

    def signals(self, n: int) -> dict[str, np.ndarray]:
        """The signals of rows 0..n-1 (views of the collected arrays), collecting what is left."""
        n = int(n)
        self.sampled(n)
        if self._tail != n:
            self.tail(n)
        if self._out is None:  # no sample at all
            return self._rows(0, 0)
        return {k: v if k in GRIDS else v[:n] for k, v in self._out.items()}

    def _collect(self, a: int, b: int) -> None:
        part = self._rows(a, b)
        with self._lock:  # the first block's shapes allocate the arrays (either thread may be first)
            if self._out is None:
                self._out = {k: v if k in GRIDS else _rows_like(v, self._n_rows)
                             for k, v in part.items()}
        for k, v in part.items():
            if k not in GRIDS:
                self._out[k][a:b] = v
