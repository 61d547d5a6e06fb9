"""The Galerkin hub-beam-tip plant in generalised coordinates (theta, q_1..q_N).

Kinematics: ``w(x, t) = sum_i phi_i(x) q_i(t)`` with the clamped-free tip-mass modes of
:mod:`flexmodal.modes`, and absolute transverse position ``r(x, t) = x theta + w``.

Equations of motion
-------------------
From the kinetic energy of hub, beam and tip,

    T = 1/2 I_h theta_t^2 + 1/2 int_0^L rho (x theta_t + w_t)^2 dx + 1/2 m (L theta_t + w_t(L))^2,

the potential energy ``U = 1/2 int EI w_xx^2 dx`` and the virtual work of the hub torque
``f0 = u0 + d0``, the tip force ``fL = uL + dL`` and the distributed force
``f(x) = u(x) + d(x)``, Lagrange's equations give ``M p_tt + K p = Q`` with ``p = (theta, q)``:

    M = [[J,   c^T],      J   = I_h + rho L^3/3 + m L^2,
         [c,   I  ]],     c_i = int rho x phi_i dx + m L phi_i(L)   (= EI phi_i''(0) / omega_i^2),
    K = diag(0, omega_1^2, ..., omega_N^2),
    Q = [f0 + int x f dx + L fL,   int phi_i f dx + phi_i(L) fL].

Distributed forces are known only at the Gauss nodes ``x_nodes`` of a fixed rule
(:mod:`flexmodal.quadrature`), and ``int phi_i f dx`` is that rule applied to the samples.

Relation to the paper's eq. (1)
-------------------------------
Eq. (1), ``I_h theta_tt - EI w_xx(0) = u0 + d0``, is the hub equation in *reaction form*:
the first row of ``M p_tt + K p = Q`` after the field and tip equations (2), (3) are
substituted and integrated by parts.  In a truncated basis (2) and (3) hold only in the
Galerkin (projected) sense, so the plant integrates the *energy form* (the first row
above), which is what makes the model conservative and its frequencies converge from
above.  The reaction-form residual

    I_h theta_tt - EI w_xx(0) - f0 = [int x f + L fL - sum_i c_i Q_i]
                                     - [J - I_h - sum_i c_i^2] theta_tt

(using ``omega_i^2 c_i = EI phi_i''(0)`` exactly) is the tail of two Parseval sums and
goes to zero as N grows; ``docs/modal-model.md`` measures the rate.  The observer of
eq. (14) is built on the reaction form, so its hub channel sees this residual as part
of the disturbance.

State layout
------------
``y = [theta, q_1, ..., q_N, theta_dot, q_1_dot, ..., q_N_dot]`` (length ``2 (N + 1)``);
theta in rad, q_i in kg^1/2 m (so that phi_i q_i is in m).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from ._validate import check_int
from .measurements import PAPER_SIGNALS, Measurements
from .modes import ModeSet, clamped_modes
from .params import BeamParams
from .quadrature import GaussRule, gauss_rule, nodes_for_wavenumber
from .sampling import SamplerMixin, StateLayout

__all__ = ["GalerkinPlant", "galerkin_plant", "state_names"]


def state_names(n_modes: int) -> list[str]:
    """Names of the Galerkin state components, in the state layout order."""
    q = [f"q{i}" for i in range(1, n_modes + 1)]
    return ["theta", *q, "theta_dot", *[f"{s}_dot" for s in q]]


@dataclass(frozen=True, eq=False)
class GalerkinPlant(SamplerMixin):
    """The N-mode Galerkin model of the hub-beam-tip system (open loop).

    Build it with :func:`galerkin_plant`.  Implements the :class:`flexmodal.plant_protocol.Plant`
    protocol, so the laws and the closed loop use it without reaching into its internals.

    Attributes
    ----------
    params : BeamParams
        The physical parameters.
    modes : ModeSet
        The N clamped-free tip-mass modes of the basis.
    rule : GaussRule
        The quadrature rule; its nodes are the field nodes ``x_nodes``.
    """

    params: BeamParams
    modes: ModeSet
    rule: GaussRule

    # ---- sizes -------------------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        """Number of elastic modes N."""
        return self.modes.n_modes

    @cached_property
    def n_dof(self) -> int:
        """Number of generalised coordinates, N + 1."""
        return self.n_modes + 1

    @cached_property
    def n_states(self) -> int:
        """Length of the state vector, 2 (N + 1)."""
        return 2 * self.n_dof

    @property
    def x_nodes(self) -> np.ndarray:
        """Field nodes (the Gauss nodes, strictly inside (0, L)), m."""
        return self.rule.x

    @cached_property
    def state_names(self) -> list[str]:
        """Names of the state components."""
        return state_names(self.n_modes)

    @property
    def node_weights(self) -> np.ndarray:
        """Gauss weights of the field nodes, m."""
        return self.rule.weights

    @cached_property
    def layout(self) -> StateLayout:
        """theta at 0, q at 1..N, theta_dot at N+1, q_dot after it."""
        n = self.n_dof
        return StateLayout(0, n, slice(1, n), slice(n + 1, None))

    def signal_rows(self, derivative: int, location) -> np.ndarray:
        """Rows (n_points, N) mapping q (or q_dot) to ``d^k w/dx^k`` at ``location``: the mode shapes.

        The rows of a named location (``"nodes"``, ``"root"``, ``"tip"``) are computed once per
        plant and returned read-only (the samplers of one run ask for the same ones ~17 times).
        """
        if isinstance(location, str):
            key = (int(derivative), location)
            rows = self._named_rows.get(key)
            if rows is None:
                rows = self._rows_at(derivative, location)
                rows.setflags(write=False)
                self._named_rows[key] = rows
            return rows
        return self._rows_at(derivative, location)

    @cached_property
    def _named_rows(self) -> dict:
        return {}

    def _rows_at(self, derivative: int, location) -> np.ndarray:
        if location == "nodes":
            x = self.rule.x
        elif location == "root":
            x = 0.0
        elif location == "tip":
            x = self.params.L
        elif isinstance(location, str):
            raise ValueError(f"location must be root, tip, nodes or points, got {location!r}")
        else:
            x = np.asarray(location, dtype=float)
        return self.modes.shapes(x, derivative).T

    # ---- shape samples ------------------------------------------------------------------
    @cached_property
    def _phi_nodes(self) -> np.ndarray:
        """phi_i(x_nodes), shape (N, n_nodes) (the cached rows of :meth:`signal_rows`, read-only)."""
        return self.signal_rows(0, "nodes").T

    @cached_property
    def _phi_tip(self) -> np.ndarray:
        """phi_i(L), shape (N,) (read-only, as :attr:`_phi_nodes`)."""
        return self.signal_rows(0, "tip")[0]

    # ---- matrices -----------------------------------------------------------------------
    @cached_property
    def coupling(self) -> np.ndarray:
        """c_i = int rho x phi_i dx + m L phi_i(L), kg^1/2 m (rotation-mode coupling)."""
        p = self.params
        return self.rule.integrate(p.rho * self.rule.x * self._phi_nodes) + p.m * p.L * self._phi_tip

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """M, shape (N+1, N+1): from the kinetic energy of hub, beam and tip."""
        p = self.params
        n = self.n_modes
        M = np.zeros((n + 1, n + 1))
        M[0, 0] = p.rigid_inertia
        M[0, 1:] = M[1:, 0] = self.coupling
        w = self.rule.weights
        Mqq = (p.rho * self._phi_nodes * w) @ self._phi_nodes.T + p.m * np.outer(self._phi_tip, self._phi_tip)
        M[1:, 1:] = 0.5 * (Mqq + Mqq.T)  # exactly symmetric (I to rounding)
        return M

    @cached_property
    def stiffness_matrix(self) -> np.ndarray:
        """K = diag(0, omega_1^2, ..., omega_N^2), shape (N+1, N+1) (mass-normalised modes)."""
        return np.diag(np.concatenate([[0.0], self.modes.omega**2]))

    @cached_property
    def _mass_inverse(self) -> np.ndarray:
        return scipy.linalg.inv(self.mass_matrix)

    @cached_property
    def input_matrix(self) -> np.ndarray:
        """Generalised-force map: Q = B @ [f0, fL, f(x_nodes)...], shape (N+1, 2 + n_nodes).

        Column 0: hub torque (N m); column 1: tip force (N); columns 2..: distributed force
        samples (N/m) times the quadrature weights.
        """
        L = self.params.L
        x, w = self.rule.x, self.rule.weights
        B = np.zeros((self.n_dof, 2 + x.size))
        B[0, 0] = 1.0
        B[0, 1] = L
        B[1:, 1] = self._phi_tip
        B[0, 2:] = x * w
        B[1:, 2:] = self._phi_nodes * w
        return B

    @cached_property
    def _accel_maps(self) -> tuple[np.ndarray, np.ndarray]:
        Minv = self._mass_inverse
        return -Minv @ self.stiffness_matrix, Minv @ self.input_matrix

    def free_hub_omegas(self) -> np.ndarray:
        """Elastic natural frequencies (rad/s) of the N-mode model with the hub free, ascending.

        The generalised eigenproblem ``K v = lambda M v`` is reduced (eliminating q) to the
        secular equation

            g(lambda) = J + sum_i c_i^2 lambda / (omega_i^2 - lambda) = 0,

        which has exactly one root in each interval ``(omega_k^2, omega_{k+1}^2)`` and one
        above ``omega_N^2`` (so free-hub and clamped frequencies interlace).  Each root is
        bracketed and found by Brent's method to full relative precision; a dense ``eigh``
        would lose ``cond(K)`` digits in the low frequencies at large N.
        """
        J = self.params.rigid_inertia
        c2 = self.coupling**2
        w2 = self.modes.omega**2

        def g(lam: float) -> float:
            return J + float(np.sum(c2 * lam / (w2 - lam)))

        eps = 1e-13
        roots = []
        for k in range(self.n_modes):
            lo = w2[k] * (1 + eps)
            if k + 1 < self.n_modes:
                hi = w2[k + 1] * (1 - eps)
            else:
                hi = 2.0 * w2[k]
                while g(hi) < 0:
                    hi *= 2.0
            roots.append(brentq(g, lo, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500))
        return np.sqrt(np.array(roots))

    # ---- dynamics ----------------------------------------------------------------------
    def rhs(self, y: np.ndarray, f0: float, fL: float, f: np.ndarray) -> np.ndarray:
        """State derivative ``dy/dt`` for forces ``f0`` (N m), ``fL`` (N), ``f`` (N/m at nodes)."""
        n = self.n_dof
        A, Bm = self._accel_maps
        ydot = np.empty_like(y, dtype=float)
        ydot[:n] = y[n:]
        ydot[n:] = A @ y[:n] + Bm[:, 0] * f0 + Bm[:, 1] * fL + Bm[:, 2:] @ f
        return ydot

    def theta_ddot(self, ydot: np.ndarray) -> float:
        """Joint acceleration in a state derivative, rad/s^2."""
        return float(ydot[self.n_dof])

    # ---- sensors -----------------------------------------------------------------------
    @cached_property
    def _samplers(self) -> dict:
        return {}

    def sampler(self, requests):
        """:meth:`flexmodal.sampling.SamplerMixin.sampler`, built once per tuple of requests.

        A :class:`flexmodal.sampling.Sampler` does not change after it is built, and the closed
        loop and the fast path's operator probing ask for the same readings: building it once saves
        ~0.35 ms of a paper run.
        """
        key = tuple(requests)
        found = self._samplers.get(key)
        if found is None:
            found = self._samplers[key] = super().sampler(key)
        return found

    @cached_property
    def _paper_sampler(self):
        return self.sampler(PAPER_SIGNALS)

    def measure(self, y: np.ndarray) -> Measurements:
        """The paper controller's readings (:data:`flexmodal.measurements.PAPER_SIGNALS`) of ``y``."""
        return Measurements.from_values(self._paper_sampler(y), self.rule.x, self.params.L)

    def measure_many(self, Y: np.ndarray) -> Measurements:
        """:meth:`measure` of states ``Y`` (n_t, n_states): scalars as (n_t, 1), fields (n_t, n_nodes)."""
        return Measurements.from_values(self._paper_sampler.many(Y), self.rule.x, self.params.L)

    def field(self, y: np.ndarray, x: np.ndarray, derivative: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Deflection and its rate at points ``x``.

        Parameters
        ----------
        y : ndarray, shape (n_states,) or (n_states, n_t)
            One state or a trajectory of states (columns).
        x : array_like
            Points in [0, L], m.
        derivative : int
            x-derivative order 0..4 of both outputs.

        Returns
        -------
        w, w_t : ndarray, shape (len(x),) or (len(x), n_t)
            ``d^k w / dx^k`` (m^(1-k)) and its time derivative (m^(1-k)/s).
        """
        n = self.n_dof
        P = self._shapes_at(np.asarray(x, dtype=float), int(derivative))
        return P @ y[1:n], P @ y[n + 1:]

    @cached_property
    def _shapes_cache(self) -> dict:
        return {}

    def _shapes_at(self, x: np.ndarray, derivative: int) -> np.ndarray:
        """``modes.shapes(x, derivative).T``, kept for the last few point sets: the compiled path
        collects a run's result in blocks of samples, each asking for the shapes at ``x_out``
        (~0.15 ms each at N = 32).  The same array as a fresh evaluation."""
        key = (derivative, x.shape, x.tobytes())
        found = self._shapes_cache.get(key)
        if found is None:
            if len(self._shapes_cache) >= 8:
                self._shapes_cache.clear()
            found = self._shapes_cache[key] = self.modes.shapes(x, derivative).T
            found.flags.writeable = False
        return found

    def initial_state(self, theta: float, theta_dot: float = 0.0, w0=None, w_t0=None) -> np.ndarray:
        """State with given hub angle (rad) and rate (rad/s) and initial fields.

        ``w0`` and ``w_t0`` are callables of x (m -> m, m -> m/s) or None (zero); they are
        projected onto the modes in the mass inner product (including the tip).
        """
        n = self.n_dof
        y = np.zeros(self.n_states)
        y[0], y[n] = float(theta), float(theta_dot)
        for fun, sl in ((w0, slice(1, n)), (w_t0, slice(n + 1, None))):
            if fun is None:
                continue
            vals = np.broadcast_to(np.asarray(fun(self.rule.x), dtype=float), self.rule.x.shape)
            tip = float(np.squeeze(fun(np.array([self.params.L]))))
            p = self.params
            y[sl] = self.rule.integrate(p.rho * self._phi_nodes * vals) + p.m * self._phi_tip * tip
        return y

    def energy(self, y: np.ndarray) -> float | np.ndarray:
        """Total mechanical energy 1/2 v^T M v + 1/2 p^T K p, J.

        ``y`` may be a trajectory (n_states, n_t); then an array of energies is returned.
        """
        n = self.n_dof
        y = np.asarray(y, dtype=float)
        if y.ndim == 1:
            p, v = y[:n], y[n:]
            return 0.5 * float(v @ self.mass_matrix @ v + p @ self.stiffness_matrix @ p)
        p, v = y[:n], y[n:]
        kinetic = np.sum(v * (self.mass_matrix @ v), axis=0)
        return 0.5 * (kinetic + np.sum(p * (self.stiffness_matrix @ p), axis=0))


def galerkin_plant(params: BeamParams, n_modes: int, n_quad: int | None = None) -> GalerkinPlant:
    """Build the N-mode Galerkin plant.

    Parameters
    ----------
    params : BeamParams
        The physical parameters.
    n_modes : int
        Number of elastic modes N >= 1.
    n_quad : int, optional
        Number of Gauss nodes (field nodes).  Default
        :func:`flexmodal.quadrature.nodes_for_wavenumber` of the highest mode, which
        integrates products of two basis functions to rounding error.

    Returns
    -------
    GalerkinPlant
    """
    n_modes = check_int("n_modes", n_modes, lo=1)
    modes = clamped_modes(params, n_modes)
    if n_quad is None:
        n_quad = nodes_for_wavenumber(modes.beta[-1], params.L)
    rule = gauss_rule(n_quad, params.L)
    return GalerkinPlant(params, modes, rule)
