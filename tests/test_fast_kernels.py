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


def _paper_model(**kw):
    from flexmodal.closedloop import ClosedLoop
    from flexmodal.fast.model import build_model
    from flexmodal.scenario import paper_scenario
    from flexmodal.simulate import build_plant

    sc = paper_scenario(**kw)
    loop = ClosedLoop(build_plant(sc), sc)
    return loop, build_model(loop)


@pytest.mark.parametrize("n_modes", [3, 8, 17])
def test_compiled_sensors_are_the_plants_readings(n_modes):
    """The Galerkin plant's field rows run as one shared block (w, w_t = Phi q, Phi q_dot, w_xxxx =
    Phi (beta^4 q)); the sensor vector is the plant's own readings through its numpy sampler (the
    reference: another code path, BLAS products of the plant's mode-shape matrices)."""
    from flexmodal.fast import kernels
    from flexmodal.fast.model import _measure_row

    loop, M = _paper_model(n_modes=n_modes)
    assert M.F_s.size == n_modes  # every mode in the block
    sampler = loop.plant.sampler(loop.controller.measures)
    rng = np.random.default_rng(11)
    meas = np.empty(6 + 3 * M.nq)
    qm = np.empty(3 * n_modes)
    run = __import__("numba").njit(lambda iv, fv, y, m, q: kernels.sensors(iv, fv, y, m, q))
    for _ in range(10):
        y = rng.standard_normal(M.ns) * 1e-3
        ref = _measure_row(loop.controller.readings(sampler(y)))
        run(M.iv, M.fv, y, meas, qm)
        # sums of n_modes products in another order (BLAS's blocking; beta^4 applied to q, not to
        # Phi): rounding of O(max|term|) sums; 1e-13 relative is ~500 ulp over at most 17 terms
        for rows in (slice(1, 1 + M.nq), slice(1 + M.nq, 1 + 2 * M.nq), slice(5 + 2 * M.nq, 5 + 3 * M.nq)):
            np.testing.assert_allclose(meas[rows], ref[rows], rtol=0, atol=1e-13 * np.abs(ref[rows]).max())
        np.testing.assert_allclose(meas, ref, rtol=0, atol=1e-13 * np.abs(ref).max())


def test_field_block_only_where_the_rows_share_one_matrix():
    """No block for the FD plant (its w rows are the state itself, w_xxxx a stencil); and a sensor
    operator whose w_t or w_xxxx rows are not Phi's keeps them in the general operator."""
    from flexmodal.fast.model import field_block, plant_operators

    loop, M = _paper_model(plant="fd", dx=0.1)
    assert M.F_s.size == 0
    loop, M = _paper_model(n_modes=6)
    C = plant_operators(loop.plant, loop.controller)[2]
    nq = M.nq
    assert field_block(C, nq) is not None
    wt = C.copy()
    wt[5 + 2 * nq, M.F_rate[2]] *= 1 + 1e-15  # w_t one rounding away from w
    assert field_block(wt, nq) is None
    w4 = C.copy()
    w4[1 + nq + 3, M.F_pos[1]] *= 1 + 1e-13  # w_xxxx not a per-mode multiple of w (beyond FIELD_RTOL)
    assert field_block(w4, nq) is None
    extra = C.copy()
    extra[1 + nq + 3, M.F_rate[0]] = 1.0  # w_xxxx reading a rate
    assert field_block(extra, nq) is None
