import control
import numpy as np

from flexmodal import PAPER_BEAM
from flexmodal.analysis import modal_input_gains
from flexmodal.export import plant_ss
from flexmodal.plant import galerkin_plant


def test_named_signals():
    sys = plant_ss(PAPER_BEAM, 4)
    assert isinstance(sys, control.StateSpace)
    assert sys.input_labels == ["u0", "uL", "d0", "dL"]
    assert {"theta", "w_tip", "tip_position", "w_xx0"} <= set(sys.output_labels)
    assert sys.state_labels[:2] == ["theta", "q1"] and sys.nstates == 10


def test_poles_rigid_double_zero_and_free_hub_frequencies():
    N = 8
    sys = plant_ss(PAPER_BEAM, N)
    poles = sys.poles()
    om = galerkin_plant(PAPER_BEAM, N).free_hub_omegas()
    small = np.sort(np.abs(poles))[:2]
    # the double pole at 0 of a Jordan block is perturbed to ~sqrt(eps * |A|) ~ 1e-5
    assert small.max() < 1e-4
    im = np.sort(poles.imag[poles.imag > 1e-3])
    np.testing.assert_allclose(im, om, rtol=1e-9)
    assert np.abs(poles.real).max() < 1e-6 * np.abs(poles).max()


def test_outputs_static_gain_tip_position():
    sys = plant_ss(PAPER_BEAM, 6)
    x = np.zeros(sys.nstates)
    x[0] = 0.1  # rigid rotation: tip position L theta, no deflection
    y = np.asarray(sys.C) @ x
    assert y[sys.output_labels.index("tip_position")] == 0.1
    assert y[sys.output_labels.index("w_tip")] == 0.0


def test_controllable_from_u0_alone_and_from_both():
    pl = galerkin_plant(PAPER_BEAM, 12)
    for inputs in (["u0"], ["u0", "uL"], ["uL"]):
        g = modal_input_gains(pl, inputs)
        assert g.shape == (13,) and g.min() > 1e-4
