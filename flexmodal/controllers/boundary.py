"""The boundary controllers of issue #11 as plug-ins (laws from :mod:`flexmodal.laws.boundary`).

``boundary_pd``
    u0 = -kp e - kd theta', uL = -k r_t(L)  (e = theta - theta_d, r_t(L) = L theta' + w_t(L)).
``boundary_pd_shear``
    u0 as above, uL = -k z - EI w_xxx(L) + m gamma EI w_xxxt(L), z = r_t(L) - gamma EI w_xxx(L).
``boundary_pd_damped``
    ``boundary_pd`` plus u(x) = -c r_t(x).
``boundary_barrier``
    barrier terms for e in B1 and w(L) in B2, boundary disturbance observer for d0 and dL (two
    scalar states), the bounds watched as barrier events.
``paper_no_u``
    the paper's observer and laws (:class:`flexmodal.controllers.paper.PaperController`) with the
    distributed input u(x) removed; B1 and B2 are watched, B3 only reported (nothing enforces it).

The laws are called with the numpy backend here and with the SymPy backend in
``symbolic()`` (the same functions the checker :mod:`flexmodal.derivation.boundary` proves).  The desired
angle is the scenario's ``theta_d`` (the gains' ``theta_d`` field is replaced by it); the barrier
bounds are the gains' ``B1``, ``B2`` (defaults: the paper's bounds).

Without stiffness cancellation these closed loops keep the beam's bending modes (their frequencies
grow like N^2) and the top ones are almost undamped, so each declares ``solver_method = "etd4"``
(exponential RK4 on the closed loop's Jacobian, :mod:`flexmodal.exponential`), used by the CLI and
``flexmodal compare`` when no ``--method`` is given.  Measured on the 20 s paper scenario, boundary
PD at N = 32: BDF 1477 s wall, etd4 16 s, peak uL equal to 2e-9 (``docs/controllers.md``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from ..backends import NUMPY
from ..laws import boundary as law
from ..signals import signals
from .base import BarrierViolationError, Constraint, Controller
from .paper import PaperController
from .registry import register

__all__ = ["BoundaryController", "BoundaryPD", "BoundaryPDShear", "BoundaryPDDamped", "BoundaryBarrier",
           "PaperNoU", "BoundaryEstimates", "BOUNDARY_CONTROLLERS"]


class BoundaryEstimates(NamedTuple):
    """Boundary disturbance estimates: hub d0_hat (N m), tip dL_hat (N)."""

    d0: float
    dL: float


def _sym_gains(xp, cls: type):
    """The gains of ``cls`` as positive SymPy symbols (theta_d real), a namespace."""
    from dataclasses import fields
    from types import SimpleNamespace

    return SimpleNamespace(**{f.name: xp.Symbol(f.name, real=True) if f.name == "theta_d"
                              else xp.Symbol(f.name, positive=True) for f in fields(cls)})


def _sym_defaults(xp, P):
    from ..backends import sympy_backend

    return (sympy_backend() if xp is None else xp), P if P is not None else _plant_symbols()


def _plant_symbols():
    from flexmodal.derivation.plant import P

    return P


class BoundaryController(Controller):
    """Base of the boundary plug-ins: inputs u0 and uL, etd4 preferred, gains with the scenario's theta_d
    (as ``self.g``)."""

    inputs = ("u0", "uL")
    solver_method = "etd4"

    def __init__(self, scenario, x_nodes, node_weights) -> None:
        super().__init__(scenario, x_nodes, node_weights)
        self.g = replace(self.gains, theta_d=scenario.theta_d)


@register
class BoundaryPD(BoundaryController):
    """Boundary PD: u0 = -kp e - kd theta', uL = -k r_t(L) (issue #11 a)."""

    name = "boundary_pd"
    Gains = law.PDGains
    measures = signals("theta", "theta_dot", "w_t@tip")
    claims = ("boundary_pd.power_balance", "boundary_pd.dissipation", "boundary_pd.poincare",
              "boundary_pd.exponential")
    claim_modules = (("boundary_pd", "flexmodal.derivation.boundary:pd_claims"),)

    def _laws(self, s):
        return law.pd_law(NUMPY, self.g, self.params, theta=s.theta, theta_dot=s.theta_dot, w_t_L=s.w_t_tip)

    def hub_torque(self, s, obs):
        """u0, N m."""
        return self._laws(s)[0]

    def tip_force(self, s, obs, theta_ddot):
        """uL, N."""
        return self._laws(s)[1]

    @classmethod
    def symbolic(cls, xp=None, P=None) -> dict:
        """u0, uL of :func:`flexmodal.laws.boundary.pd_law` in the symbols of
        :mod:`flexmodal.derivation.plant`."""
        xp, P = _sym_defaults(xp, P)
        u0, uL = law.pd_law(xp, _sym_gains(xp, cls.Gains), P, theta=P.theta, theta_dot=P.theta_dot,
                            w_t_L=P.w_t_L)
        return {"u0": u0, "uL": uL}


@register
class BoundaryPDShear(BoundaryController):
    """Boundary PD with tip shear and shear-rate feedback (issue #11 a, second variant)."""

    name = "boundary_pd_shear"
    Gains = law.PDShearGains
    measures = signals("theta", "theta_dot", "w_t@tip", "w_xxx@tip", "w_xxx_t@tip")
    claims = ("boundary_pd_shear.dissipation", "boundary_pd_shear.exponential",
              "boundary_pd_shear.alpha_dropped")
    claim_modules = (("boundary_pd_shear", "flexmodal.derivation.boundary:pd_shear_claims"),)
    signal_units = {"z": "m/s"}

    def _laws(self, s):
        return law.pd_shear_law(NUMPY, self.g, self.params, theta=s.theta, theta_dot=s.theta_dot,
                                w_t_L=s.w_t_tip, w_xxx_L=s.w_xxx_tip, w_xxx_t_L=s.w_xxx_t_tip)

    def hub_torque(self, s, obs):
        """u0, N m."""
        return self._laws(s)[0]

    def tip_force(self, s, obs, theta_ddot):
        """uL, N."""
        return self._laws(s)[1]

    def result_signals(self, sig, s, z, obs) -> dict[str, np.ndarray]:
        """The auxiliary tip signal z = r_t(L) - gamma EI w_xxx(L), m/s."""
        zz = law.shear_aux(self.g, self.params, theta_dot=s.theta_dot, w_t_L=s.w_t_tip, w_xxx_L=s.w_xxx_tip)
        return {"z": np.ascontiguousarray(np.asarray(zz)[:, 0])}

    @classmethod
    def symbolic(cls, xp=None, P=None) -> dict:
        """u0, uL of :func:`flexmodal.laws.boundary.pd_shear_law` (symbols ``w_xxxL``, ``w_xxxtL``)."""
        xp, P = _sym_defaults(xp, P)
        u0, uL = law.pd_shear_law(xp, _sym_gains(xp, cls.Gains), P, theta=P.theta, theta_dot=P.theta_dot,
                                  w_t_L=P.w_t_L, w_xxx_L=P.w_xxxL, w_xxx_t_L=xp.Symbol("w_xxxtL", real=True))
        return {"u0": u0, "uL": uL}


@register
class BoundaryPDDamped(BoundaryPD):
    """Boundary PD plus distributed damping u(x) = -c r_t(x) (issue #11 d); u0 and uL are boundary PD's."""

    name = "boundary_pd_damped"
    Gains = law.DampedPDGains
    measures = signals("theta", "theta_dot", "w_t@tip", "w_t@nodes")
    inputs = ("u0", "uL", "u")
    claims = ("boundary_pd_damped.passive", "boundary_pd_damped.w_t_damping")
    claim_modules = (("boundary_pd_damped", "flexmodal.derivation.boundary:pd_damped_claims"),)

    def field_force(self, s, obs, theta_ddot):
        """u(x) = -c r_t(x) at the nodes, N/m."""
        return law.pd_damped_field(NUMPY, self.g, x=self.x, theta_dot=s.theta_dot, w_t=s.w_t_nodes)

    @classmethod
    def symbolic(cls, xp=None, P=None) -> dict:
        """u0, uL of the PD law and u(x) of :func:`flexmodal.laws.boundary.pd_damped_field`."""
        xp, P = _sym_defaults(xp, P)
        g = _sym_gains(xp, cls.Gains)
        u0, uL = law.pd_law(xp, g, P, theta=P.theta, theta_dot=P.theta_dot, w_t_L=P.w_t_L)
        return {"u0": u0, "uL": uL, "u": law.pd_damped_field(xp, g, x=P.x, theta_dot=P.theta_dot, w_t=P.w_t)}


@register
class BoundaryBarrier(BoundaryController):
    """Boundary barrier controller with a boundary disturbance observer (issue #11 b)."""

    name = "boundary_barrier"
    Gains = law.BarrierGains
    measures = signals("theta", "theta_dot", "w@tip", "w_t@tip", "w_xx@root", "w_xxx@tip")
    states = (("phi0", "scalar"), ("phiL", "scalar"))
    constraint_signals = signals("theta", "w@tip")
    claims = ("boundary_barrier.dissipation", "boundary_barrier.bounded",
              "boundary_barrier.observer_weight_dropped", "boundary_barrier.bound_with_d",
              "boundary_barrier.exponential")
    claim_modules = (("boundary_barrier", "flexmodal.derivation.boundary:barrier_claims"),)
    signal_units = {"d0_hat": "N m", "dL_hat": "N", "d0_tilde": "N m", "dL_tilde": "N", "margin_B1": "rad",
                    "margin_B2": "m"}

    def _observer(self, s, z, u0=0.0, uL=0.0):
        return law.boundary_observer(NUMPY, self.g, self.params, phi0=z[0], phiL=z[1], theta_dot=s.theta_dot,
                                     w_t_L=s.w_t_tip, w_xx_0=s.w_xx_root, w_xxx_L=s.w_xxx_tip, u0=u0, uL=uL)

    def initial_state(self, s) -> tuple:
        """phi0, phiL that start the estimates at the scenario's initial d0_hat, dL_hat."""
        p, g, ini = self.params, self.g, self.scenario.initial
        return (ini.d0_hat - g.k1 * p.I_h * s.theta_dot,
                ini.dL_hat - g.k2 * p.m * (p.L * s.theta_dot + s.w_t_tip))

    def observe(self, s, z) -> BoundaryEstimates:
        """d0_hat, dL_hat of the boundary observer."""
        d0, dL, _, _ = self._observer(s, z)
        return BoundaryEstimates(d0, dL)

    def _laws(self, s, est):
        return law.barrier_law(NUMPY, self.g, self.params, theta=s.theta, theta_dot=s.theta_dot, w_L=s.w_tip,
                               w_t_L=s.w_t_tip, d0_hat=est.d0, dL_hat=est.dL)

    def hub_torque(self, s, est):
        """u0, N m."""
        return self._laws(s, est)[0]

    def tip_force(self, s, est, theta_ddot):
        """uL, N."""
        return self._laws(s, est)[1]

    def rates(self, s, est, u0, uL, u) -> tuple:
        """phi0', phiL' of the boundary observer."""
        p, g = self.params, self.g
        phi0 = est.d0 - g.k1 * p.I_h * s.theta_dot
        phiL = est.dL - g.k2 * p.m * (p.L * s.theta_dot + s.w_t_tip)
        return self._observer(s, (phi0, phiL), u0, uL)[2:]

    def constraints(self) -> tuple[Constraint, ...]:
        """B1 on theta - theta_d and B2 on w(L)."""
        return (Constraint("B1", "margin_B1", self.g.B1), Constraint("B2", "margin_B2", self.g.B2))

    def margins(self, c: tuple) -> np.ndarray:
        """(B - |e|)/B for theta - theta_d and w(L)."""
        theta, w_L = c
        return np.array([(self.g.B1 - abs(theta - self.g.theta_d)) / self.g.B1,
                         (self.g.B2 - abs(w_L)) / self.g.B2])

    def check_initial(self, c: tuple) -> None:
        """|theta(0) - theta_d| < B1 and |w(L, 0)| < B2, else :class:`BarrierViolationError`."""
        theta, w_L = c
        if abs(theta - self.g.theta_d) >= self.g.B1:
            raise BarrierViolationError(f"initial |theta - theta_d| = {abs(theta - self.g.theta_d):g} rad is "
                                        f"not below B1 = {self.g.B1:g}")
        if abs(w_L) >= self.g.B2:
            raise BarrierViolationError(f"initial |w(L)| = {abs(w_L):g} m is not below B2 = {self.g.B2:g}")

    def result_signals(self, sig, s, z, est) -> dict[str, np.ndarray]:
        """Estimates, their errors and the margins B - |e| (rad, m)."""
        nt = sig["t"].size
        out = {k: np.ascontiguousarray(np.broadcast_to(v, (nt, 1))[:, 0], dtype=float)
               for k, v in (("d0_hat", est.d0), ("dL_hat", est.dL))}
        out["d0_tilde"] = sig["d0"] - out["d0_hat"]
        out["dL_tilde"] = sig["dL"] - out["dL_hat"]
        out["margin_B1"] = self.g.B1 - np.abs(sig["theta"] - self.g.theta_d)
        out["margin_B2"] = self.g.B2 - np.abs(sig["w_tip"])
        return out

    @classmethod
    def symbolic(cls, xp=None, P=None) -> dict:
        """u0, uL of :func:`flexmodal.laws.boundary.barrier_law` and the observer's estimates and rates."""
        xp, P = _sym_defaults(xp, P)
        g = _sym_gains(xp, cls.Gains)
        u0, uL = law.barrier_law(xp, g, P, theta=P.theta, theta_dot=P.theta_dot, w_L=P.w_L, w_t_L=P.w_t_L,
                                 d0_hat=P.d0_hat, dL_hat=P.dL_hat)
        d0, dL, r0, rL = law.boundary_observer(xp, g, P, phi0=P.phi0, phiL=P.phiL, theta_dot=P.theta_dot,
                                               w_t_L=P.w_t_L, w_xx_0=P.w_xx0, w_xxx_L=P.w_xxxL, u0=P.u0,
                                               uL=P.uL)
        return {"u0": u0, "uL": uL, "d0_hat": d0, "dL_hat": dL, "phi0_dot": r0, "phiL_dot": rL}


@register
class PaperNoU(PaperController):
    """The paper's observer and laws with u(x) removed (issue #11 c): B3 is reported, not enforced."""

    name = "paper_no_u"
    inputs = ("u0", "uL")
    claims = ("paper_no_u.field_conserved",)
    claim_modules = (("paper_no_u", "flexmodal.derivation.boundary:paper_no_u_claims"),)
    paper_figures = False
    solver_method = "etd4"  # the field keeps its bending stiffness (nothing cancels it without u)

    def constraints(self) -> tuple[Constraint, ...]:
        """B1 and B2 (nothing acts on the field, so B3 is only reported as ``margin_B3``)."""
        return (Constraint("B1", "margin_B1", self.B1), Constraint("B2", "margin_B2", self.B2))

    def margins(self, c: tuple) -> np.ndarray:
        """(B - |e|)/B for e1 and e2."""
        return super().margins(c)[:2]

    def check_initial(self, c: tuple) -> None:
        """The paper's initial checks."""
        super().check_initial(c)

    @classmethod
    def symbolic(cls, xp=None, P=None) -> dict:
        """The paper's u0 and uL (u removed)."""
        out = PaperController.symbolic(xp, P)
        out.pop("u")
        out.pop("phi_dot")
        out.pop("d_hat")
        return out


#: The boundary plug-ins of this module by registry name.
BOUNDARY_CONTROLLERS: dict[str, type[Controller]] = {c.name: c for c in (
    BoundaryPD, BoundaryPDShear, BoundaryPDDamped, BoundaryBarrier, PaperNoU)}
