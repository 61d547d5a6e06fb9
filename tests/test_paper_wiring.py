"""Wiring of the paper controller plug-in (flexmodal/controllers/paper.py): which gain, bound and reading
reaches which law.

The laws themselves (flexmodal/controllers/paper_laws.py) are tested elsewhere; here each gain, bound and
reading of :class:`PaperController` is perturbed alone and the outputs that change are compared with what
eqs. (14) and (24)-(26) say: the set of outputs that move, and the size of the move from the closed forms
written out below (d u0 / d mu1 = -(e1 + e1'), d u0 / d mu2 = -(e1 + e1') Lam(e1, B1), ...).  A swapped
argument in the plug-in (mu1 <-> mu2, k1 <-> k2, B2 <-> B1, w_L <-> w_t_L, ...) fails one of them.
"""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from flexmodal.bounds import Bounds
from flexmodal.controllers.paper import PaperController
from flexmodal.measurements import Measurements
from flexmodal.scenario import paper_scenario

X = np.array([0.15, 0.4, 0.7, 0.95])  # field nodes, m
# Readings and observer states away from every special value (no zero, distinct magnitudes).
S0 = Measurements(theta=0.62, theta_dot=-0.3, x=X, w=np.array([1e-3, -2e-3, 4e-3, 6e-3]),
                  w_t=np.array([0.01, -0.02, 0.015, 0.03]), w_xxxx=np.array([0.5, -0.2, 0.1, 0.3]),
                  w_L=0.007, w_t_L=-0.04, w_xx_0=0.12, w_xxx_L=-0.8, L=1.0)
Z0 = (0.11, -0.05, np.array([0.02, -0.01, 0.03, 0.04]))
A = 0.37  # theta'' fed to uL and u, rad/s^2

OUTPUTS = ("d0_hat", "dL_hat", "d_hat", "u0", "uL", "u", "phi0_dot", "phiL_dot", "phi_dot", "thdd_est")


def _outputs(sc, s=S0, z=Z0) -> dict[str, np.ndarray]:
    c = PaperController(sc, X, np.full(X.size, 0.25))
    est = c.observe(s, z)
    u0, uL, u = c.hub_torque(s, est), c.tip_force(s, est, A), c.field_force(s, est, A)
    rates = c.rates(s, est, u0, uL, u)
    vals = (est.d0, est.dL, est.d, u0, uL, u, *rates, c.theta_ddot_estimate(s, est, u0))
    return {k: np.asarray(v, dtype=float) for k, v in zip(OUTPUTS, vals, strict=True)}


def _changed(a: dict, b: dict) -> set[str]:
    # a gain moved by 30 % moves what it reaches by far more than 1e-12 relative (rounding only)
    return {k for k in OUTPUTS if not np.allclose(a[k], b[k], rtol=1e-12, atol=0.0)}


def _lam(e, B):
    """The integral barrier's Lam = ln(2 B^2 / (B^2 - e^2)) (paper eq. 27 family), written out here."""
    return np.log(2 * B**2 / (B**2 - e**2))


SC = paper_scenario()
BASE = _outputs(SC)
P, G, B = SC.beam, SC.gains, SC.bounds
E1, E1D = S0.theta - SC.theta_d, S0.theta_dot
E2, E2D = S0.w_L, S0.w_t_L
E3, E3D = S0.w, S0.w_t
B3 = B.B3_at(X)

# gain -> (outputs it reaches, d u / d gain from the closed form, which input that is)
HUB, TIP, FIELD = {"u0", "phi0_dot", "thdd_est"}, {"uL", "phiL_dot"}, {"u", "phi_dot"}
GAIN_REACH = {
    # u0 holds -d0_hat, so the causal estimate (EI w_xx(0) + u0 + d0_hat) / I_h does not see k1
    "k1": ({"d0_hat", "u0", "phi0_dot"}, None),
    "k2": ({"dL_hat"} | TIP, None),
    "k3": ({"d_hat"} | FIELD, None),
    "mu1": (HUB, ("u0", -(E1 + E1D))),
    "mu2": (HUB, ("u0", -(E1 + E1D) * _lam(E1, B.B1))),
    "mu3": (TIP, ("uL", -(E2 + E2D))),
    "mu4": (TIP, ("uL", -(E2 + E2D) * _lam(E2, B.B2))),
    "mu5": (FIELD, ("u", -(E3 + E3D))),
    "mu6": (FIELD, ("u", -(E3 + E3D) * _lam(E3, B3))),
    "gamma1": (set(), None),  # the proof's weights: no law reads them
    "gamma2": (set(), None),
    "gamma3": (set(), None),
}


def test_every_gain_is_covered():
    assert set(GAIN_REACH) == {f.name for f in fields(type(G))}


@pytest.mark.parametrize("name", sorted(GAIN_REACH))
def test_each_gain_reaches_exactly_its_law(name):
    reach, slope = GAIN_REACH[name]
    h = 0.3 * getattr(G, name)
    new = _outputs(replace(SC, gains=replace(G, **{name: getattr(G, name) + h})))
    assert _changed(BASE, new) == reach
    if slope is not None:  # u is affine in each mu: the finite difference is the slope (rounding only)
        key, expected = slope
        np.testing.assert_allclose((new[key] - BASE[key]) / h, expected, rtol=1e-9)


@pytest.mark.parametrize(("k", "J", "v", "hat"), [
    ("k1", P.I_h, E1D, "d0_hat"),
    ("k2", P.m, S0.L * S0.theta_dot + S0.w_t_L, "dL_hat"),
    ("k3", P.rho, X * S0.theta_dot + S0.w_t, "d_hat"),
])
def test_observer_gain_multiplies_its_inertia_and_velocity(k, J, v, hat):
    # eq. (14): d_hat = phi + k J v, so d d_hat / d k = J v (exactly affine)
    h = 0.3 * getattr(G, k)
    new = _outputs(replace(SC, gains=replace(G, **{k: getattr(G, k) + h})))
    np.testing.assert_allclose((new[hat] - BASE[hat]) / h, J * v, rtol=1e-9)


def test_observer_states_and_rates_follow_eq14():
    z = Z0
    d0 = z[0] + G.k1 * P.I_h * S0.theta_dot
    dL = z[1] + G.k2 * P.m * (S0.L * S0.theta_dot + S0.w_t_L)
    d = z[2] + G.k3 * P.rho * (X * S0.theta_dot + S0.w_t)
    # estimates and rates are sums of a few products: equal to rounding (rtol 1e-12)
    for key, ref in (("d0_hat", d0), ("dL_hat", dL), ("d_hat", d)):
        np.testing.assert_allclose(BASE[key], ref, rtol=1e-12)
    for key, k, reaction, u, dh in (("phi0_dot", G.k1, P.EI * S0.w_xx_0, BASE["u0"], d0),
                                    ("phiL_dot", G.k2, P.EI * S0.w_xxx_L, BASE["uL"], dL),
                                    ("phi_dot", G.k3, -P.EI * S0.w_xxxx, BASE["u"], d)):
        np.testing.assert_allclose(BASE[key], -k * (reaction + u) - k * dh, rtol=1e-12)
    np.testing.assert_allclose(BASE["thdd_est"], (P.EI * S0.w_xx_0 + BASE["u0"] + d0) / P.I_h, rtol=1e-12)


@pytest.mark.parametrize(("bound", "reach"), [("B1", HUB), ("B2", TIP), ("B3", FIELD)])
def test_each_bound_reaches_exactly_its_law(bound, reach):
    if bound == "B3":
        bounds = Bounds(B.B1, B.B2, lambda x: 1.5 * B.B3(x), "1.5*B3")
    else:
        bounds = replace(B, **{bound: 1.5 * getattr(B, bound)})
    new = _outputs(replace(SC, bounds=bounds))
    assert _changed(BASE, new) == reach


def test_theta_d_reaches_the_hub_law_only():
    new = _outputs(replace(SC, theta_d=SC.theta_d + 0.01))
    assert _changed(BASE, new) == HUB


@pytest.mark.parametrize(("reading", "key", "slope"), [
    ("w_xx_0", "u0", -P.EI),      # eq. (24): -EI w_xx(0) cancels the root moment
    ("w_xxx_L", "uL", -P.EI),     # eq. (25): -EI w_xxx(L) cancels the tip shear
    ("w_xxxx", "u", P.EI),        # eq. (26): +EI w_xxxx cancels the bending force
])
def test_stiffness_cancellation_reads_the_right_signal(reading, key, slope):
    h = 0.05
    value = getattr(S0, reading)
    new = _outputs(SC, s=S0._replace(**{reading: value + h}))
    assert {k for k in ("u0", "uL", "u") if not np.allclose(new[k], BASE[k], rtol=1e-12, atol=0)} == {key}
    # affine in the reading: the finite difference is the coefficient (rounding only, rtol 1e-9)
    np.testing.assert_allclose((new[key] - BASE[key]) / h, slope, rtol=1e-9)


def test_theta_ddot_feeds_tip_and_field_with_m_L_and_rho_x():
    c = PaperController(SC, X, np.full(X.size, 0.25))
    est = c.observe(S0, Z0)
    # uL, u are affine in theta'' with slopes m L and rho x (eqs. 25, 26); u0 does not take it
    np.testing.assert_allclose(c.tip_force(S0, est, 1.0) - c.tip_force(S0, est, 0.0), P.m * P.L, rtol=1e-9)
    np.testing.assert_allclose(c.field_force(S0, est, 1.0) - c.field_force(S0, est, 0.0), P.rho * X,
                               rtol=1e-9)
