"""The field part V3 of the Lyapunov function, computed by the compiled sampler
(flexmodal.fast.kernels: ``V_channel`` generated from paper_laws.lyapunov_channel) against the
numpy evaluation of the same definition (flexmodal.lyapunov), on both plants."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from flexmodal.closedloop import ClosedLoop  # noqa: E402
from flexmodal.fast import kernels  # noqa: E402
from flexmodal.fast.api import _sample_arrays  # noqa: E402
from flexmodal.fast.model import build_model  # noqa: E402
from flexmodal.lyapunov import channel_V  # noqa: E402
from flexmodal.scenario import SolverSettings, paper_scenario  # noqa: E402
from flexmodal.simulate import build_plant  # noqa: E402


@pytest.mark.parametrize("plant", ["modal", "fd"])
def test_sampler_V3_is_the_numpy_quadrature_to_rounding(plant):
    """States with fields up to ~0.9 B3 at the nodes: the sampler's V3 within 2e-15 of the numpy
    channel_V(w, w_t, rho, B3) @ weights at the same sensor rows (two logarithms of the barrier
    term Lam >= ln 2, each within an ulp or two of the value, and the nodes' positive terms summed
    in another order).  The sampler's other outputs do not depend on it."""
    kw = {"plant": "fd", "dx": 0.1} if plant == "fd" else {"n_modes": 6}
    sc = paper_scenario(**kw, solver=SolverSettings(method="DOP853"))
    loop = ClosedLoop(build_plant(sc), sc)
    M = build_model(loop)
    rng = np.random.default_rng(5)
    Y = np.tile(loop.initial_state(), (60, 1))
    Y[:, :loop.ns] += rng.standard_normal((60, loop.ns)) * 1e-4
    t = np.linspace(0.0, 3.0, 60)
    meas, sv, u, dh, d = _sample_arrays(M, t.size)
    kernels.sample_signals(t, Y, M.iv, M.fv, meas, sv, u, dh, d)
    nq = M.nq
    w, w_t = meas[:, 1:1 + nq], meas[:, 5 + 2 * nq:5 + 3 * nq]
    B3 = loop.controller.B3_nodes
    assert 0.05 < np.abs(w / B3).max() < 1.0  # the barrier term matters, inside the bound
    ref = channel_V(w, w_t, sc.beam.rho, B3) @ loop.weights
    np.testing.assert_allclose(sv[:, kernels.SV_V3], ref, rtol=2e-15)
    assert kernels.SV_V3 == sv.shape[1] - 1  # the evaluation's 7 scalars come first


def test_fast_result_V3_is_the_sampler_column():
    """A fast run's V3 signal is the sampler's (Evaluation.precomputed), and V its sum with the
    numpy parts; within 1e-12 of the numpy path's run (the paths' integrations agree to 1e-10)."""
    from flexmodal.simulate import simulate

    sc = paper_scenario(n_modes=6, t_final=2.0, solver=SolverSettings(method="DOP853"))
    fast, ref = simulate(sc, backend="fast"), simulate(sc)
    s = fast.signals
    np.testing.assert_array_equal(s["V"], s["V1"] + s["V2"] + s["V3"] + s["V_ob"])
    np.testing.assert_allclose(s["V3"], ref["V3"], rtol=1e-9, atol=1e-12 * np.abs(ref["V3"]).max())
