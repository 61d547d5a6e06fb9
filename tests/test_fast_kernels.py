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


def test_compiled_rk4_makes_the_evaluations_it_counts():
    """Compiled RK4 evaluates the closed loop 1 + 4 per step times (k1 at t = 0, then k2, k3, k4 and
    f(t + h, y1) per step, as ``integrate.RK4``), plus one per output sample for the signals: counted
    here by a Python disturbance, which the compiled loop calls back once per evaluation."""
    from flexmodal.disturbances import Disturbances
    from flexmodal.fast.api import simulate_fast
    from flexmodal.scenario import SolverSettings, paper_scenario

    times = []

    def d0(t):
        times.append(t)
        return 0.2

    dist = Disturbances(d0, lambda t: 0.0, lambda x, t: np.zeros_like(x), {"d0": "0.2, counted"})
    sc = paper_scenario(plant="fd", dx=0.1, t_final=0.01, disturbances=dist,
                        solver=SolverSettings(method="rk4", dt=1e-4, dt_out=1e-3))
    r = simulate_fast(sc)
    assert r.meta["backend"] == "fast" and r.meta["fast"]["disturbances"] == "python callback"
    steps = 100  # 0.01 s / 1e-4 s
    assert r.meta["nfev"] == 4 * steps
    # counts of calls: exact integers
    assert len(times) == 1 + 4 * steps + r.t.size
