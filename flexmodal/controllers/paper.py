"""The paper's controller as one plug-in: disturbance observer (eq. 14) + barrier controller
(eqs. 24-26, corrected), laws from :mod:`flexmodal.controllers.paper_laws`.

States: the observer's ``phi0``, ``phiL`` and ``phi(x)`` at the field nodes.  Constraints: the
barriers ``|theta - theta_d| < B1``, ``|w(L)| < B2`` and ``|w(x)| < B3(x)`` at the nodes.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .. import lyapunov  # the module (flexmodal.lyapunov imports the laws from this package)
from ..backends import NUMPY
from ..gains import Gains
from ..measurements import PAPER_SIGNALS, Measurements
from ..sampling import Constant
from ..signals import signals
from . import paper_laws as law
from .base import BarrierViolationError, Constraint, Controller
from .registry import register

__all__ = ["PaperController", "Estimates"]


class Estimates(NamedTuple):
    """Disturbance estimates: hub d0_hat (N m), tip dL_hat (N), field d_hat at the nodes (N/m)."""

    d0: float
    dL: float
    d: np.ndarray


#: Ids of the claims of ``flexmodal verify`` about this controller (from its ``claim_modules``; a test
#: holds this list against what they produce).
PAPER_CLAIMS = ("eq11", "eq12", "eq13", "eq10_printed", "eq14", "eq14_printed_d0", "eq14_printed_field",
                "eq16", "eq16_without_A3", "eq37", "eq17", "observer_iss", "observer_paper_disturbance",
                "eq32", "eq33", "eq34", "eq34_pointwise", "vdot_closed_form", "eq36_mu2", "eq36_mu4",
                "eq36_mu6", "eq36", "eq36_without_A3", "eq26_printed_dtilde", "eq26_printed_group",
                "eq26_printed_literal", "eq23_printed", "eq36_mu2_below", "thdd_causal", "eq38",
                "closed_loop_tip", "closed_loop_bc", "integral_barrier_pointwise", "theorem2_initial",
                "root_limit", "sensors")


@register
class PaperController(Controller):
    """Disturbance observer (eq. 14) + integral-barrier controller (eqs. 24-26), the paper's."""

    name = "paper"
    Gains = Gains
    measures = PAPER_SIGNALS
    inputs = ("u0", "uL", "u")
    states = (("phi0", "scalar"), ("phiL", "scalar"), ("phi", "nodes"))
    uses_theta_ddot = True
    constraint_signals = signals("theta", "w@tip", "w@nodes")
    claims = PAPER_CLAIMS
    claim_modules = (("observer", "flexmodal.derivation.observer:observer_claims"),
                     ("stability", "flexmodal.derivation.stability:stability_claims"),
                     ("gaps", "flexmodal.derivation.gaps:gap_claims"))
    paper_figures = True
    signal_units = {"d0_hat": "N m", "dL_hat": "N", "d_hat": "N/m", "d0_tilde": "N m", "dL_tilde": "N",
                    "d_tilde": "N/m", "V1": "1", "V2": "1", "V3": "1", "V_ob": "1", "V": "1",
                    "margin_B1": "rad", "margin_B2": "m", "margin_B3": "m", "margin_B3_out": "m",
                    "margin_B3_nodes": "m"}

    def __init__(self, scenario, x_nodes, node_weights) -> None:
        super().__init__(scenario, x_nodes, node_weights)
        b = scenario.bounds
        self.theta_d = scenario.theta_d
        self.B1, self.B2 = b.B1, b.B2
        self.B3_nodes = b.B3_at(self.x)
        self._B3_den = np.where(self.B3_nodes > 0, self.B3_nodes, 1.0)

    def readings(self, v: tuple) -> Measurements:
        """The readings as :class:`flexmodal.measurements.Measurements` (with x and L)."""
        return Measurements(v[0], v[1], self.x, v[2], v[3], v[4], v[5], v[6], v[7], v[8], self.params.L)

    def reader_spec(self) -> tuple:
        """Measurements built straight from the state: (theta, theta_dot, x, w, ..., w_xxx_L, L)."""
        return Measurements, (0, 1, Constant(self.x), 2, 3, 4, 5, 6, 7, 8, Constant(self.params.L))

    # ---- observer -------------------------------------------------------------------------
    def initial_state(self, s: Measurements) -> tuple:
        """Observer states that start the estimates at the scenario's d0_hat, dL_hat, d_hat."""
        p, g, ini = self.params, self.gains, self.scenario.initial
        d_hat = np.broadcast_to(np.asarray(ini.d_hat, dtype=float), self.x.shape)
        return (ini.d0_hat - g.k1 * p.I_h * s.theta_dot,
                ini.dL_hat - g.k2 * p.m * s.r_t_L,
                d_hat - g.k3 * p.rho * s.r_t)

    def observe(self, s: Measurements, z: tuple) -> Estimates:
        """The estimates of eq. (14)."""
        p, g = self.params, self.gains
        return Estimates(law.observer_estimate(z[0], g.k1, p.I_h, s.theta_dot),
                         law.observer_estimate(z[1], g.k2, p.m, s.r_t_L),
                         law.observer_estimate(z[2], g.k3, p.rho, s.r_t))

    def rates(self, s: Measurements, est: Estimates, u0, uL, u) -> tuple:
        """phi0', phiL', phi' of eq. (14)."""
        p, g = self.params, self.gains
        return (law.observer_rate(g.k1, p.EI * s.w_xx_0, u0, est.d0),
                law.observer_rate(g.k2, p.EI * s.w_xxx_L, uL, est.dL),
                law.observer_rate(g.k3, -p.EI * s.w_xxxx, u, est.d))

    # ---- laws -----------------------------------------------------------------------------
    def hub_torque(self, s: Measurements, est: Estimates):
        """u0, eq. (24), N m."""
        p, g = self.params, self.gains
        return law.hub_torque(NUMPY, s.theta, s.theta_dot, s.w_xx_0, est.d0, self.theta_d, p.I_h, p.EI,
                              g.mu1, g.mu2, self.B1)

    def tip_force(self, s: Measurements, est: Estimates, theta_ddot):
        """uL, eq. (25), N."""
        p, g = self.params, self.gains
        return law.tip_force(NUMPY, s.w_L, s.w_t_L, s.w_xxx_L, theta_ddot, est.dL, p.m, p.L, p.EI, g.mu3,
                             g.mu4, self.B2)

    def field_force(self, s: Measurements, est: Estimates, theta_ddot):
        """u(x) at the nodes, eq. (26) corrected, N/m."""
        p, g = self.params, self.gains
        return law.field_force(NUMPY, s.x, s.w, s.w_t, s.w_xxxx, theta_ddot, est.d, p.rho, p.EI, g.mu5,
                               g.mu6, self.B3_nodes)

    def theta_ddot_estimate(self, s: Measurements, est: Estimates, u0):
        """(EI w_xx(0) + u0 + d0_hat) / I_h, eq. (1) with the estimate, rad/s^2."""
        p = self.params
        return law.theta_ddot_estimate(p.EI, s.w_xx_0, u0, est.d0, p.I_h)

    # ---- constraints ----------------------------------------------------------------------
    def constraints(self) -> tuple[Constraint, ...]:
        """B1, B2 and B3 (the worst node)."""
        return (Constraint("B1", "margin_B1", self.B1), Constraint("B2", "margin_B2", self.B2),
                Constraint("B3", "margin_B3", None, "margin_B3_nodes"))

    def margins(self, c: tuple) -> np.ndarray:
        """(B - |e|)/B for e1, e2 and the worst field node."""
        theta, w_L, w = c
        m3 = (self.B3_nodes - np.abs(w)) / self._B3_den
        return np.array([(self.B1 - abs(theta - self.theta_d)) / self.B1, (self.B2 - abs(w_L)) / self.B2,
                         float(m3.min()) if m3.size else 1.0])

    def check_initial(self, c: tuple) -> None:
        """|e(0)| < B everywhere, else :class:`BarrierViolationError` naming the bound."""
        theta, w_L, w = c
        e1 = theta - self.theta_d
        if abs(e1) >= self.B1:
            raise BarrierViolationError(
                f"initial |theta - theta_d| = {abs(e1):g} rad is not below B1 = {self.B1:g}")
        if abs(w_L) >= self.B2:
            raise BarrierViolationError(f"initial |w(L)| = {abs(w_L):g} m is not below B2 = {self.B2:g}")
        bad = np.abs(w) >= np.where(self.B3_nodes > 0, self.B3_nodes, np.inf)
        if np.any(bad):
            i = int(np.argmax(bad))
            raise BarrierViolationError(
                f"initial |w(x)| = {abs(w[i]):g} m at x = {self.x[i]:.4g} m is not "
                f"below B3(x) = {self.B3_nodes[i]:g}")

    # ---- results --------------------------------------------------------------------------
    def result_signals(self, sig, s: Measurements, z, est: Estimates) -> dict[str, np.ndarray]:
        """Estimates and their errors, the Lyapunov function (27)-(30), (15), and the barrier margins.

        ``sig["V3"]``, if there, is the field part already evaluated at these samples
        (:attr:`flexmodal.closedloop.Evaluation.precomputed`: the compiled path's)."""
        sc = self.scenario
        nt = sig["t"].size
        out = {k: np.ascontiguousarray(np.broadcast_to(v, (nt, 1))[:, 0], dtype=float)
               for k, v in (("d0_hat", est.d0), ("dL_hat", est.dL))}
        out["d_hat"] = np.ascontiguousarray(est.d)
        out["d0_tilde"] = sig["d0"] - out["d0_hat"]
        out["dL_tilde"] = sig["dL"] - out["dL_hat"]
        out["d_tilde"] = sig["d"] - out["d_hat"]
        out.update(lyapunov.lyapunov_parts(
            e1=sig["theta"] - sc.theta_d, e1_dot=sig["theta_dot"], e2=sig["w_tip"], e2_dot=sig["w_t_tip"],
            e3=s.w, e3_dot=s.w_t, weights=self.weights, I_h=sc.beam.I_h, m=sc.beam.m, rho=sc.beam.rho,
            B1=sc.bounds.B1, B2=sc.bounds.B2, B3=self.B3_nodes, d0_tilde=out["d0_tilde"],
            dL_tilde=out["dL_tilde"], d_tilde=out["d_tilde"], V3=sig.get("V3")))
        B3_out = sc.bounds.B3_at(sig["x_out"])
        # B - |w|, written into the |w| arrays (one temporary fewer each; the same numbers)
        m3 = np.abs(s.w)
        out["margin_B3_nodes"] = np.subtract(self.B3_nodes[None, :], m3, out=m3)
        m3 = np.abs(sig["w"])
        out["margin_B3_out"] = np.subtract(B3_out[None, :], m3, out=m3)
        out["margin_B1"] = sc.bounds.B1 - np.abs(sig["theta"] - sc.theta_d)
        out["margin_B2"] = sc.bounds.B2 - np.abs(sig["w_tip"])
        out["margin_B3"] = np.minimum(out["margin_B3_nodes"].min(axis=1),
                                      out["margin_B3_out"][:, 1:].min(axis=1))
        return out

    # ---- symbolic form ----------------------------------------------------------------------
    @classmethod
    def symbolic(cls, xp=None, P=None) -> dict:
        """u0, uL, u (at one point x) and the observer of eq. (14) as SymPy expressions.

        ``xp`` defaults to :func:`flexmodal.backends.sympy_backend`, ``P`` to
        :data:`derivation.plant.P`: the hub error is ``e1`` (theta = theta_d + e1), the tip error
        ``e2`` = w(L), the field error ``e3`` = w(x); ``theta_dd`` is the law's theta''.
        """
        if xp is None:
            from ..backends import sympy_backend

            xp = sympy_backend()
        if P is None:
            from flexmodal.derivation.plant import P
        return {
            "u0": law.hub_torque(xp, P.theta_d + P.e1, P.e1_dot, P.w_xx0, P.d0_hat, P.theta_d, P.I_h, P.EI,
                                 P.mu1, P.mu2, P.B1),
            "uL": law.tip_force(xp, P.e2, P.e2_dot, P.w_xxxL, P.theta_dd, P.dL_hat, P.m, P.L, P.EI, P.mu3,
                                P.mu4, P.B2),
            "u": law.field_force(xp, P.x, P.e3, P.e3_dot, P.w_xxxx, P.theta_dd, P.d_hat, P.rho, P.EI,
                                 P.mu5, P.mu6, P.B3),
            "d0_hat": law.observer_estimate(P.phi0, P.k1, P.I_h, P.theta_dot),
            "dL_hat": law.observer_estimate(P.phiL, P.k2, P.m, P.L * P.theta_dot + P.w_t_L),
            "d_hat": law.observer_estimate(P.phi, P.k3, P.rho, P.x * P.theta_dot + P.w_t),
            "phi0_dot": law.observer_rate(P.k1, P.EI * P.w_xx0, P.u0, P.d0_hat),
            "phiL_dot": law.observer_rate(P.k2, P.EI * P.w_xxxL, P.uL, P.dL_hat),
            "phi_dot": law.observer_rate(P.k3, -P.EI * P.w_xxxx, P.u, P.d_hat),
        }
