"""Small compiled helpers of the fast path held to the numpy functions they replace."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from flexmodal.fast.stepper import _argmin  # noqa: E402


def test_argmin_loop_is_numpy_argmin_including_ties_nan_and_inf():
    """The barrier monitor's index of the smallest margin (a loop, so that numpy's ``argmin`` is not
    compiled) is ``np.argmin``'s: the first of equal minima, the first NaN if any."""
    rng = np.random.default_rng(3)
    values = np.array([-1.0, 0.0, 0.0, 1.0, np.nan, -np.inf, np.inf])
    cases = [rng.choice(values, size=3) for _ in range(500)]
    cases += [np.array(v) for v in ([0.5, -0.2, -0.2], [np.nan, -1.0, np.nan], [1.0, 1.0, 1.0])]
    for g in cases:
        # integer indices: exact equality is the only meaningful comparison
        assert _argmin(g) == np.argmin(g), g
