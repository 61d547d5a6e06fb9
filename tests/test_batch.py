"""Batched evaluation (used to collect results) equals the per-sample right-hand side evaluation."""

import numpy as np
import pytest

from flexmodal.closedloop import ClosedLoop
from flexmodal.plant import galerkin_plant
from flexmodal.scenario import paper_scenario
from verification.fd_plant import fd_plant


@pytest.mark.parametrize("plant_kind", ["modal", "fd"])
@pytest.mark.parametrize("mode", ["true", "estimate"])
def test_evaluate_many_equals_evaluate(plant_kind, mode):
    sc = paper_scenario(theta_ddot=mode)
    plant = galerkin_plant(sc.beam, 6) if plant_kind == "modal" else fd_plant(sc.beam)
    loop = ClosedLoop(plant, sc)
    rng = np.random.default_rng(3)
    Y0 = loop.initial_state()
    Ys = np.array([Y0 + 1e-4 * rng.normal(size=Y0.size) * (np.arange(Y0.size) >= 1) for _ in range(7)])
    ts = np.linspace(0.0, 3.0, 7)
    meas, est, ctrl, dist, a = loop.evaluate_many(ts, Ys)
    for i in range(7):
        m1, e1, c1, d1, a1, _ = loop.evaluate(float(ts[i]), Ys[i])
        np.testing.assert_allclose(a[i, 0], a1, rtol=1e-10, atol=1e-12)
        for batch, single in ((ctrl.u0, c1.u0), (ctrl.uL, c1.uL), (est.d0, e1.d0), (dist[0], d1[0])):
            np.testing.assert_allclose(np.ravel(batch)[i], single, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(ctrl.u[i], c1.u, rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(meas.w[i], m1.w, rtol=1e-12, atol=1e-15)
