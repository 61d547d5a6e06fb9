"""One source of truth: the numeric laws the simulator runs equal the SymPy laws the checker checks.

Random admissible states (|e| < B) are fed to both; agreement to 1e-12 relative (the numeric laws are
the same arithmetic in a different order: rounding, ~10 eps, is all that may differ).
"""

import numpy as np
import pytest
import sympy as sp
from flexmodal.derivation import laws as S  # noqa: N812

from flexmodal.gains import Gains
from flexmodal.laws import BarrierController, DisturbanceObserver
from flexmodal.laws.controller import theta_ddot_estimate
from flexmodal.lyapunov import channel_V
from flexmodal.measurements import Measurements
from flexmodal.params import BeamParams

sym = sp.symbols("theta theta_dot w_xx0 d0_hat theta_d I_h EI mu1 mu2 B1 w_L w_t_L w_xxxL theta_dd dL_hat m "
                 "L mu3 mu4 B2 x w w_t w_xxxx d_hat rho mu5 mu6 B3 phi0 phiL phi k1 k2 k3 u0 uL u", real=True)
(theta, theta_dot, w_xx0, d0_hat, theta_d, I_h, EI, mu1, mu2, B1, w_L, w_t_L, w_xxxL, theta_dd, dL_hat, m,
 L, mu3, mu4, B2, x, w, w_t, w_xxxx, d_hat, rho, mu5, mu6, B3, phi0, phiL, phi, k1, k2, k3, u0, uL, u) = sym

F = {
    "u0": sp.lambdify(sym, S.u0_expr(theta, theta_dot, w_xx0, d0_hat, theta_d, I_h, EI, mu1, mu2, B1)),
    "uL": sp.lambdify(sym, S.uL_expr(w_L, w_t_L, w_xxxL, theta_dd, dL_hat, m, L, EI, mu3, mu4, B2)),
    "u": sp.lambdify(sym, S.u_expr(x, w, w_t, w_xxxx, theta_dd, d_hat, rho, EI, mu5, mu6, B3)),
    "phi0_dot": sp.lambdify(sym, S.phi0_dot_expr(w_xx0, u0, d0_hat, EI, k1)),
    "phiL_dot": sp.lambdify(sym, S.phiL_dot_expr(w_xxxL, uL, dL_hat, EI, k2)),
    "phi_dot": sp.lambdify(sym, S.phi_dot_expr(w_xxxx, u, d_hat, EI, k3)),
    "d0_hat": sp.lambdify(sym, S.d0_hat_expr(phi0, theta_dot, I_h, k1)),
    "dL_hat": sp.lambdify(sym, S.dL_hat_expr(phiL, theta_dot, w_t_L, L, m, k2)),
    "d_hat": sp.lambdify(sym, S.d_hat_expr(phi, x, theta_dot, w_t, rho, k3)),
    "th_hat": sp.lambdify(sym, S.theta_dd_hat_expr(w_xx0, u0, d0_hat, EI, I_h)),
    "V1": sp.lambdify(sym, S.V1_expr(theta, theta_dot, theta_d, I_h, B1)),
    "V2": sp.lambdify(sym, S.V2_expr(w_L, w_t_L, m, B2)),
    "V3": sp.lambdify(sym, S.V3_integrand_expr(w, w_t, rho, B3)),
}


def _close(a, b):
    a, b = float(a), float(b)
    assert abs(a - b) <= 1e-12 * max(1.0, abs(a), abs(b)), (a, b)


@pytest.mark.parametrize("seed", range(25))
def test_numeric_laws_equal_sympy_laws(seed):
    rng = np.random.default_rng(seed)
    p = BeamParams(rho=rng.uniform(0.05, 2), L=rng.uniform(0.3, 3), EI=rng.uniform(0.5, 10),
                   I_h=rng.uniform(0.1, 2), m=rng.uniform(0, 2))
    g = Gains(*rng.uniform(0.5, 20, size=12))
    Bv = rng.uniform(0.01, 0.5, size=3)
    th_d = rng.uniform(-1, 1)
    e = rng.uniform(-0.99, 0.99, size=3) * Bv  # admissible: |e| < B
    xv = rng.uniform(0, p.L)
    meas = Measurements(theta=th_d + e[0], theta_dot=rng.normal(), x=np.array([xv]), w=np.array([e[2]]),
                        w_t=np.array([rng.normal()]), w_xxxx=np.array([rng.normal() * 10]), w_L=e[1],
                        w_t_L=rng.normal(), w_xx_0=rng.normal(), w_xxx_L=rng.normal(), L=p.L)
    ph = rng.normal(size=3)
    obs = DisturbanceObserver(p, g)
    est = obs.estimates(meas, ph[0], ph[1], np.array([ph[2]]))
    ctrl = BarrierController(p, g, th_d, Bv[0], Bv[1])
    a = rng.normal()
    u0n = ctrl.hub_torque(meas, est.d0)
    uLn = ctrl.tip_force(meas, est.dL, a)
    un = ctrl.distributed_force(meas, est.d, a, np.array([Bv[2]]))[0]
    rates = obs.rates(meas, u0n, uLn, np.array([un]), est)
    vals = dict(theta=meas.theta, theta_dot=meas.theta_dot, w_xx0=meas.w_xx_0, d0_hat=est.d0, theta_d=th_d,
                I_h=p.I_h, EI=p.EI, mu1=g.mu1, mu2=g.mu2, B1=Bv[0], w_L=meas.w_L, w_t_L=meas.w_t_L,
                w_xxxL=meas.w_xxx_L, theta_dd=a, dL_hat=est.dL, m=p.m, L=p.L, mu3=g.mu3, mu4=g.mu4, B2=Bv[1],
                x=xv, w=meas.w[0], w_t=meas.w_t[0], w_xxxx=meas.w_xxxx[0], d_hat=est.d[0], rho=p.rho,
                mu5=g.mu5, mu6=g.mu6, B3=Bv[2], phi0=ph[0], phiL=ph[1], phi=ph[2], k1=g.k1, k2=g.k2, k3=g.k3,
                u0=u0n, uL=uLn, u=un)
    args = [vals[str(s)] for s in sym]
    _close(F["d0_hat"](*args), est.d0)
    _close(F["dL_hat"](*args), est.dL)
    _close(F["d_hat"](*args), est.d[0])
    _close(F["u0"](*args), u0n)
    _close(F["uL"](*args), uLn)
    _close(F["u"](*args), un)
    _close(F["phi0_dot"](*args), rates[0])
    _close(F["phiL_dot"](*args), rates[1])
    _close(F["phi_dot"](*args), rates[2][0])
    _close(F["th_hat"](*args), theta_ddot_estimate(p, meas.w_xx_0, u0n, est.d0))
    _close(F["V1"](*args), channel_V(e[0], meas.theta_dot, p.I_h, Bv[0]))
    _close(F["V2"](*args), channel_V(e[1], meas.w_t_L, p.m, Bv[1]))
    _close(F["V3"](*args), channel_V(e[2], meas.w_t[0], p.rho, Bv[2]))


def test_a_broken_numeric_law_would_be_caught():
    """The comparison is sensitive: dropping the mu2 term changes u0 far beyond 1e-12."""
    args = dict(theta=0.2, theta_dot=0.1, w_xx0=0.01, d0_hat=0.1, theta_d=0.5, I_h=0.5, EI=2, mu1=5, mu2=5,
                B1=0.301)
    full = S.u0_expr(*[sp.Float(v) for v in args.values()])
    broken = S.u0_expr(*[sp.Float(v) for v in {**args, "mu2": 0}.values()])
    assert abs(float(full) - float(broken)) > 1e-3


def test_the_checker_gets_its_laws_from_the_plug_in():
    """derivation.laws and derivation.lyapunov use the plug-in's single definitions: the SymPy forms are
    the same expressions (structurally), and the simulator's numbers come from the same functions."""
    from flexmodal.derivation.lyapunov import controller_laws
    from flexmodal.derivation.plant import P

    from flexmodal.controllers import PaperController

    sym = controller_laws("paper")
    assert sym == PaperController.symbolic()
    assert sym["u0"] == S.u0_expr(P.theta_d + P.e1, P.e1_dot, P.w_xx0, P.d0_hat, P.theta_d, P.I_h, P.EI,
                                  P.mu1, P.mu2, P.B1)
    assert sym["uL"] == S.uL_expr(P.e2, P.e2_dot, P.w_xxxL, P.theta_dd, P.dL_hat, P.m, P.L, P.EI, P.mu3,
                                  P.mu4, P.B2)
    assert sym["phi_dot"] == S.phi_dot_expr(P.w_xxxx, P.u, P.d_hat, P.EI, P.k3)
    # du/dtheta'' of the law is state independent (the closed loop's exact theta'' solve relies on it)
    assert sp.diff(sym["u"], P.theta_dd) == P.rho * P.x and sp.diff(sym["uL"], P.theta_dd) == P.m * P.L


def test_channel_v_in_row_blocks_is_the_law_bit_for_bit():
    """A field larger than lyapunov.BLOCK is evaluated in row blocks (cache); same floats as whole."""
    import numpy as np

    from flexmodal import lyapunov
    from flexmodal.backends import NUMPY
    from flexmodal.controllers.paper_laws import lyapunov_channel

    rng = np.random.default_rng(7)
    nt, nq = 2001, 162  # N = 32's node count: 324 162 entries, ten blocks of 202 rows
    B3 = np.linspace(0.0, 0.02, nq)  # a zero bound at the clamped root, as B3(0) may be
    e = B3 * rng.uniform(-0.95, 0.95, size=(nt, nq))  # inside the bounds (e = 0 where B3 = 0)
    e_dot = rng.normal(scale=1e-2, size=(nt, nq))
    whole = lyapunov_channel(NUMPY, e, e_dot, 0.3, B3)
    assert e.size > lyapunov.BLOCK and np.all(np.isfinite(whole))
    assert np.array_equal(lyapunov.channel_V(e, e_dot, 0.3, B3), whole)  # elementwise: bit-identical
    assert np.array_equal(lyapunov.channel_V(e[:5], e_dot[:5], 0.3, B3), whole[:5])  # one block
