"""The helper thread of a run (flexmodal.threads): its setting, in_two, and the Lyapunov channels
computed in two threads equal to one thread's, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from flexmodal.lyapunov import BLOCK, channel_V
from flexmodal.threads import helper_threads, in_two


@pytest.fixture
def restore_threads():
    before = helper_threads()
    yield
    helper_threads(before)


def test_setting_is_one_or_two(restore_threads):
    assert helper_threads(1) == 1 and helper_threads() == 1
    assert helper_threads(2) == 2
    for bad in (0, 3, 2.0, True, "2"):
        with pytest.raises(ValueError, match="helper threads must be 1 or 2"):
            helper_threads(bad)


def test_in_two_runs_both_and_raises_the_helpers_error():
    done = []
    in_two(lambda: done.append("first"), lambda: done.append("second"))
    assert sorted(done) == ["first", "second"]
    with pytest.raises(KeyError, match="helper"):
        in_two(lambda: None, lambda: {}["helper"])
    with pytest.raises(ZeroDivisionError):  # the first's own error, after the helper has finished
        in_two(lambda: 1 / 0, lambda: done.append("third"))
    assert done[-1] == "third"


def test_lyapunov_channel_in_two_threads_is_one_threads(restore_threads):
    """The field channel V3 over a 2 001 x 162 field (the N = 32 run's size: 10 blocks of rows)."""
    rng = np.random.default_rng(4)
    B = np.linspace(0.01, 0.02, 162)
    e = rng.uniform(-0.9, 0.9, (2001, 162)) * B
    e_dot = rng.standard_normal((2001, 162)) * 1e-2
    assert e.size > 4 * BLOCK
    got = []
    for k in (1, 2):
        helper_threads(k)
        got.append(channel_V(e, e_dot, 0.5, B))
    np.testing.assert_array_equal(got[0], got[1])
    # one row against the closed form 1/2 J S^2 Lam + 1/2 e^2 Lam + 1/2 e^2 (eqs. 28-30)
    r, S = e[7], e[7] + e_dot[7]
    lam = np.log(2 * B**2 / (B**2 - r**2))
    np.testing.assert_allclose(got[0][7], 0.5 * S**2 * lam / 2 + r**2 * lam / 2 + r**2 / 2, rtol=1e-12)
