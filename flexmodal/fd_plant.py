"""Finite-difference plant of the hub-beam-tip system (paper eqs. 1-4), the reference plant.

An independent discretisation of the same PDE as the Galerkin plant in
:mod:`flexmodal.plant`, with the same :class:`flexmodal.plant_protocol.Plant` interface,
so that the observer, the controller and the closed loop run on it unchanged.

Model (r = x theta + w)
-----------------------
    hub   (1)  I_h theta_tt - EI w_xx(0) = f0
    field (2)  rho (x theta_tt + w_tt) + EI w_xxxx = f(x),      0 < x < L
    tip   (3)  m (L theta_tt + w_tt(L)) - EI w_xxx(L) = fL
    BCs   (4)  w(0) = 0,  w_x(0) = 0,  w_xx(L) = 0.

Grid, stencils and ghost points
-------------------------------
``x_i = i dx``, ``i = 0..n``, ``n = L / dx`` (an integer >= 4).  The unknowns are
``w_1..w_n`` (``w_0 = 0``).  Curvatures ``k_i = (w_{i-1} - 2 w_i + w_{i+1}) / dx^2`` use the
ghost values

* ``w_{-1} = w_1``            (central ``w_x(0) = 0``), so ``k_0 = 2 w_1 / dx^2``;
* ``w_{n+1} = 2 w_n - w_{n-1}`` (central ``w_xx(L) = 0``), so ``k_n = 0``;

and ``D4 w_i = (k_{i-1} - 2 k_i + k_{i+1}) / dx^2``, ``i = 1..n-1`` (the standard 5-point
stencil with the ghosts substituted).  The plant's reaction-form hub equation is
``I_h theta_tt = EI k_0 + f0`` and the field equation at the free nodes 1..n-1 is
``rho (x_i theta_tt + w_tt_i) = f_i - EI D4 w_i``.

Tip node.  At ``x_n = L`` both the field equation (2) and the tip equation (3) hold.  With
a second ghost ``g = w_{n+2}`` the central stencils are

    D4 w_n  = (w_{n-2} - 4 w_{n-1} + 6 w_n - 4 w_{n+1} + g) / dx^4,
    D3 w_n  = (g - 2 w_{n+1} + 2 w_{n-1} - w_{n-2}) / (2 dx^3),

and the two equations ``rho a + EI D4 w_n = f_n``, ``m a - EI D3 w_n = fL`` (``a`` the
absolute tip acceleration ``L theta_tt + w_tt_n``) are a 2x2 linear system in ``(a, g)``.
Eliminating ``g`` (``D3 - dx/2 D4 = -k_{n-1}/dx`` for *every* ``g``) gives the tip node's
equation of motion,

    (m + rho dx / 2) a = fL + (dx / 2) f_n - EI k_{n-1} / dx,

i.e. the momentum balance of the half cell [L - dx/2, L] plus the tip mass, sheared by
``EI (k_n - k_{n-1}) / dx`` (``k_n = 0``).  The plant integrates this; the value of ``g``
that makes both equations hold separately depends on the forces and never enters.
``measure`` (which sees only the state) reports the pair

    w_xxxx(L) ~ W4_n = 2 D4 w_{n-1} - D4 w_{n-2}          (linear extrapolation),
    w_xxx(L)  ~ W3   = (dx / 2) W4_n - k_{n-1} / dx        (= D3 w_n with the matching g),

which satisfies the identity above exactly, so the plant's tip equation is *exactly*
``m a - EI W3 - fL + (dx/2) (rho a + EI W4_n - f_n) = 0``: a controller that cancels
``EI w_xxxx`` at the nodes and ``EI w_xxx(L)`` in ``u_L`` (eqs. 25, 26) with these
readings cancels the plant's stiffness at the tip node exactly too.

Energy and structure
--------------------
With node masses ``mu_i = rho dx`` (``i < n``), ``mu_n = rho dx / 2 + m`` and curvature
weights ``(dx/2, dx, ..., dx)`` on ``(k_0, ..., k_{n-1})`` (trapezoid, ``k_n = 0``), the
scheme is Lagrange's equations of

    T = 1/2 I_h theta_t^2 + 1/2 sum_i mu_i (x_i theta_t + w_t_i)^2,
    U = 1/2 EI (dx/2 k_0^2 + dx sum_{i=1}^{n-1} k_i^2) = 1/2 w^T K w,

with generalised forces ``f_i dx`` (``f_n dx/2 + fL`` at the tip) and ``f0``.  The
reaction-form hub equation is *exactly* the energy-form one, because the discrete
summation by parts ``sum_i x_i (K w)_i = EI k_0`` holds identically.  So ``T + U``
(:meth:`FDPlant.energy`) is an exact invariant of the unforced semi-discrete system and
``dE/dt = f0 theta_t + sum_i Q_i r_t_i`` under forcing (:meth:`FDPlant.power`); the only
energy drift is the time integrator's.

Orders: second order in space (frequencies converge as dx^2, ``docs/fd-plant.md``);
RK4 is fourth order in time.  Boundary stencils: sampled smooth fields that do not meet
the ghost closures beyond (4) (``w_xxx(0) = 0``, ``w_xxxx(L) = 0``) see O(1/dx) and O(1)
stencil errors at nodes 1 and n-1; discrete solutions do not (their D4 equals the
converging ``(f - rho a)/EI``).

State layout
------------
``y = [theta, w_1, ..., w_n, theta_dot, w_t_1, ..., w_t_n]`` (length ``2 (n + 1)``);
rad, m, rad/s, m/s.  ``x_nodes = x_1..x_n`` (tip included, the clamped node excluded).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.interpolate import CubicSpline

from ._validate import check_int, check_real
from .fd_config import PAPER_FD, FDSetup
from .measurements import PAPER_SIGNALS, Measurements
from .params import PAPER_BEAM, BeamParams
from .sampling import SamplerMixin, StateLayout
from .scenario import SolverSettings


def _diag(v: np.ndarray) -> sp.csr_array:
    """Sparse diagonal matrix (``scipy.sparse.diags_array`` needs SciPy >= 1.13; this works from 1.8)."""
    idx = np.arange(v.size)
    return sp.csr_array((np.asarray(v, dtype=float), (idx, idx)), shape=(v.size, v.size))


__all__ = [
    "FDPlant",
    "fd_plant",
    "fd_state_names",
    "grid_size",
    "rk4_stability_estimate",
    "RK4_IMAG_BOUND",
    "Forcing",
]

#: Classical RK4 is stable on the imaginary axis for |omega dt| <= 2 sqrt(2).
RK4_IMAG_BOUND = 2.0 * math.sqrt(2.0)

#: A forcing law ``(t, y) -> (f0, fL, f)``: N m, N, N/m at ``x_nodes``.
Forcing = Callable[[float, np.ndarray], tuple[float, float, np.ndarray]]


def fd_state_names(n: int) -> list[str]:
    """Names of the FD state components for ``n`` free nodes, in layout order."""
    w = [f"w{i}" for i in range(1, n + 1)]
    return ["theta", *w, "theta_dot", *[f"{s}_dot" for s in w]]


def grid_size(L: float, dx: float) -> int:
    """Number of cells ``n = L / dx``; ValueError naming dx unless it is an integer >= 4.

    Parameters
    ----------
    L : float
        Beam length, m.
    dx : float
        Space step, m.
    """
    dx = check_real("dx", dx, lo=0.0, lo_open=True)
    ratio = L / dx
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9 * max(ratio, 1.0):
        raise ValueError(
            f"dx={dx:g} m must divide L={L:g} m into an integer number of cells (L/dx = {ratio:.10g})"
        )
    if n < 4:
        raise ValueError(f"dx={dx:g} m is too coarse: the stencils need L/dx >= 4, got {n}")
    return n


def rk4_stability_estimate(params: BeamParams, dx: float) -> float:
    """Closed-form RK4 step limit ``(sqrt(2)/2) dx^2 sqrt(rho/EI)``, s.

    From the interior symbol of the 5-point stencil, ``max (2 sin(k dx/2))^4 / dx^4 =
    16 / dx^4``, hence ``omega_max ~ 4 sqrt(EI/rho) / dx^2`` and ``dt <= 2 sqrt(2) /
    omega_max``.  The boundary rows (tip mass, hub) only lower omega_max, so this is a
    slightly conservative estimate of :meth:`FDPlant.stability_limit`.
    """
    dx = check_real("dx", dx, lo=0.0, lo_open=True)
    return RK4_IMAG_BOUND * dx**2 / (4.0 * params.wave_speed)


@dataclass(frozen=True, eq=False)
class FDPlant(SamplerMixin):
    """Finite-difference hub-beam-tip plant (open loop); build it with :func:`fd_plant`.

    Implements :class:`flexmodal.plant_protocol.Plant`.

    Attributes
    ----------
    params : BeamParams
        The physical parameters.
    config : FDSetup
        Space step and the shared :class:`flexmodal.scenario.SolverSettings` (integrator).
    n : int
        Number of cells ``L / dx`` (= number of free nodes).
    clamped : bool
        If True the hub is locked: ``theta_tt = 0`` whatever the hub torque (the torque is
        reacted by the clamp), for comparison with the clamped frequencies.
    """

    params: BeamParams
    config: FDSetup
    n: int
    clamped: bool = False

    # ---- sizes and grid -----------------------------------------------------------------
    @property
    def dx(self) -> float:
        """Space step L / n, m."""
        return self.params.L / self.n

    @property
    def n_dof(self) -> int:
        """Number of coordinates, n + 1 (theta and w_1..w_n)."""
        return self.n + 1

    @property
    def n_states(self) -> int:
        """Length of the state vector, 2 (n + 1)."""
        return 2 * self.n_dof

    @cached_property
    def x_grid(self) -> np.ndarray:
        """All grid points x_0..x_n, m (x_0 = 0 is the clamped node)."""
        x = np.arange(self.n + 1) * self.dx
        x[-1] = self.params.L
        x.setflags(write=False)
        return x

    @cached_property
    def x_nodes(self) -> np.ndarray:
        """Field nodes x_1..x_n (free nodes, tip included), m."""
        x = self.x_grid[1:].copy()
        x.setflags(write=False)
        return x

    @cached_property
    def state_names(self) -> list[str]:
        """Names of the state components."""
        return fd_state_names(self.n)

    # ---- operators ----------------------------------------------------------------------
    @cached_property
    def force_weights(self) -> np.ndarray:
        """Weights turning nodal force densities (N/m) into nodal forces (N): dx, ..., dx, dx/2."""
        w = np.full(self.n, self.dx)
        w[-1] = 0.5 * self.dx
        w.setflags(write=False)
        return w

    @cached_property
    def node_masses(self) -> np.ndarray:
        """Lumped node masses mu_i, kg: rho dx inside, rho dx/2 + m at the tip."""
        mu = self.params.rho * self.force_weights.copy()
        mu[-1] += self.params.m
        mu.setflags(write=False)
        return mu

    @cached_property
    def curvature_matrix(self) -> sp.csr_array:
        """D2, shape (n, n): curvatures k_0..k_{n-1} (1/m) from w_1..w_n (k_n = 0 by the BC)."""
        n, h2 = self.n, self.dx**2
        # row 0: k_0 = 2 w_1/dx^2; row i >= 1: w_{i-1} (col i-2), w_i (col i-1), w_{i+1} (col i)
        D = sp.lil_array((n, n))
        D[0, 0] = 2.0
        rows = np.arange(1, n)
        D[rows, rows - 1] = -2.0
        D[rows, rows] = 1.0
        D[rows[1:], rows[1:] - 2] = 1.0
        return sp.csr_array(D / h2)

    @cached_property
    def curvature_weights(self) -> np.ndarray:
        """Trapezoid weights on k_0..k_{n-1}, m: dx/2, dx, ..., dx (k_n = 0 carries none)."""
        w = np.full(self.n, self.dx)
        w[0] = 0.5 * self.dx
        w.setflags(write=False)
        return w

    @cached_property
    def stiffness_matrix(self) -> sp.csr_array:
        """K = EI D2^T diag(weights) D2, shape (n, n), N/m: the gradient of the bending energy."""
        D = self.curvature_matrix
        K = self.params.EI * (D.T @ _diag(self.curvature_weights) @ D)
        return sp.csr_array(K)

    @cached_property
    def _sensor_matrix(self) -> sp.csr_array:
        """Rows mapping w_1..w_n to [w_xxxx(x_1..x_n), w_xx(0), w_xxx(L)]."""
        n, dx, EI = self.n, self.dx, self.params.EI
        K = self.stiffness_matrix.toarray()  # small (n <= a few hundred): build densely, store sparse
        D4 = np.zeros((n, n))
        D4[: n - 1] = K[: n - 1] / (EI * dx)  # interior: (K w)_i = EI dx D4 w_i
        D4[n - 1] = 2.0 * D4[n - 2] - D4[n - 3]  # tip: linear extrapolation
        D2 = self.curvature_matrix.toarray()
        w3 = 0.5 * dx * D4[n - 1] - D2[n - 1] / dx
        return sp.csr_array(np.vstack([D4, D2[0], w3]))

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """Mass matrix of (theta, w_1..w_n), shape (n+1, n+1), kg m^2 / kg m / kg.

        ``[[I_h + sum mu x^2, (mu x)^T], [mu x, diag(mu)]]`` (the clamped plant uses only
        the lower block).
        """
        mu, x = self.node_masses, self.x_nodes
        M = np.zeros((self.n_dof, self.n_dof))
        M[0, 0] = self.params.I_h + float(np.sum(mu * x**2))
        M[0, 1:] = M[1:, 0] = mu * x
        M[1:, 1:] = np.diag(mu)
        return M

    @cached_property
    def full_stiffness_matrix(self) -> np.ndarray:
        """Stiffness of (theta, w_1..w_n): blockdiag(0, K), dense."""
        Kf = np.zeros((self.n_dof, self.n_dof))
        Kf[1:, 1:] = self.stiffness_matrix.toarray()
        return Kf

    def linear_operator(self, sparse: bool = False) -> np.ndarray | sp.csr_array:
        """Open-loop state matrix A with ``dy/dt = A y`` for zero forces, shape (n_states, n_states).

        Built from the same operators as :meth:`rhs` (reaction-form hub row).  Units: 1/s
        and 1/s^2 blocks.
        """
        n = self.n
        p = self.params
        K = self.stiffness_matrix
        mu = self.node_masses
        # accelerations as a map of the positions (theta, w)
        G = sp.lil_array((n + 1, n + 1))
        Gw = -_diag(1.0 / mu) @ K
        if not self.clamped:
            hub = np.zeros(n)
            hub[0] = p.EI * 2.0 / self.dx**2 / p.I_h  # theta_tt = EI k_0 / I_h
            Gw = Gw - sp.csr_array(np.outer(self.x_nodes, hub))
            G[0, 1:] = hub
        G[1:, 1:] = Gw
        Z = sp.csr_array((n + 1, n + 1))
        A = sp.block_array([[Z, sp.eye_array(n + 1)], [G, Z]], format="csr")
        return A if sparse else A.toarray()

    # ---- spectra and stability --------------------------------------------------------
    def frequencies(self) -> np.ndarray:
        """Elastic natural frequencies of the semi-discrete system, rad/s, ascending.

        Free hub: the n non-zero roots of ``det(K_full - omega^2 M) = 0`` (the rigid mode
        omega = 0 is dropped).  Clamped: ``det(K - omega^2 diag(mu)) = 0``.  Solved as a
        symmetric-definite generalised eigenproblem (``scipy.linalg.eigh``).
        """
        if self.clamped:
            lam = scipy.linalg.eigh(self.stiffness_matrix.toarray(), np.diag(self.node_masses),
                                    eigvals_only=True)
        else:
            lam = scipy.linalg.eigh(self.full_stiffness_matrix, self.mass_matrix, eigvals_only=True)[1:]
        return np.sqrt(np.abs(lam))

    @cached_property
    def omega_max(self) -> float:
        """Largest natural frequency of the open-loop FD operator, rad/s."""
        return float(self.frequencies()[-1])

    def stability_limit(self, method: str = "rk4") -> float:
        """Largest stable time step, s, for the open-loop operator.

        ``"rk4"``: ``2 sqrt(2) / omega_max`` (RK4's imaginary-axis bound; the spectrum of
        A is ``+- i omega_k``).  ``"solve_ivp"``: ``inf`` (adaptive step; stability is the
        solver's business).
        """
        if method == "rk4":
            return RK4_IMAG_BOUND / self.omega_max
        if method == "solve_ivp":
            return math.inf
        raise ValueError(f"method must be 'rk4' or 'solve_ivp', got {method!r}")

    # ---- dynamics -----------------------------------------------------------------------
    def _forces(self, fL: float, f) -> np.ndarray:
        Q = np.broadcast_to(np.asarray(f, dtype=float), (self.n,)) * self.force_weights
        Q[-1] += fL
        return Q

    def rhs(self, y: np.ndarray, f0: float, fL: float, f: np.ndarray) -> np.ndarray:
        """State derivative under hub torque f0 (N m), tip force fL (N), distributed force f (N/m).

        Parameters
        ----------
        y : ndarray, shape (n_states,)
            State (see the module docstring for the layout).
        f0 : float
            Total hub torque, N m.
        fL : float
            Total tip force, N.
        f : array_like, shape (n,) or scalar
            Total distributed force density at ``x_nodes``, N/m.

        Returns
        -------
        ndarray, shape (n_states,)
            ``dy/dt``; affine in (f0, fL, f).
        """
        n, p = self.n, self.params
        q = y[1 : n + 1]
        ydot = np.empty(self.n_states)
        ydot[0] = y[n + 1]
        ydot[1 : n + 1] = y[n + 2 :]
        th_dd = 0.0 if self.clamped else (p.EI * 2.0 * q[0] / self.dx**2 + f0) / p.I_h
        a = (self._forces(fL, f) - self.stiffness_matrix @ q) / self.node_masses
        ydot[n + 1] = th_dd
        ydot[n + 2 :] = a - self.x_nodes * th_dd
        return ydot

    def theta_ddot(self, ydot: np.ndarray) -> float:
        """Joint acceleration contained in a state derivative, rad/s^2."""
        return float(ydot[self.n + 1])

    # ---- sensors ------------------------------------------------------------------------
    @property
    def node_weights(self) -> np.ndarray:
        """Quadrature weights of the field nodes, m: dx, ..., dx, dx/2 (trapezoid, w(0) = 0)."""
        return self.force_weights

    @cached_property
    def layout(self) -> StateLayout:
        """theta at 0, w_1..w_n at 1..n, theta_dot at n+1, the rates after it."""
        n = self.n
        return StateLayout(0, n + 1, slice(1, n + 1), slice(n + 2, None))

    @cached_property
    def _stencil_rows(self) -> dict[str, np.ndarray]:
        n = self.n
        S = self._sensor_matrix.toarray()
        D2 = self.curvature_matrix.toarray()
        return {"D4": S[:n], "w_xx_root": S[n], "w_xxx_tip": S[n + 1],
                "D2_nodes": np.vstack([D2[1:], np.zeros((1, n))])}

    def _spline_rows(self, x: np.ndarray, k: int) -> np.ndarray:
        Y = np.zeros((self.n_states, self.n))
        Y[1 : self.n + 1] = np.eye(self.n)
        return self.field(Y, x, k)[0]

    def signal_rows(self, derivative: int, location) -> np.ndarray:
        """Rows (n_points, n) mapping w_1..w_n (or their rates) to ``d^k w/dx^k`` at ``location``.

        The plant's own stencils where it has them: ``w`` at the nodes (identity), ``w_xx`` at
        the nodes (k_1..k_{n-1}, k_n = 0) and at the root (k_0), ``w_xxxx`` at the nodes (the
        5-point stencil, W4_n at the tip), ``w_xxx`` at the tip (W3); the boundary conditions
        ``w(0) = w_x(0) = 0`` and ``w_xx(L) = 0``; ``w_xxxx`` at the root and at points by linear
        inter/extrapolation of the nodal stencil values; every other request from the cubic
        spline of :meth:`field` (derivatives 0..3).
        """
        k = check_int("derivative", derivative, lo=0, hi=4)
        n = self.n
        r = self._stencil_rows
        if location == "nodes":
            if k == 0:
                return np.eye(n)
            if k == 2:
                return r["D2_nodes"]
            if k == 4:
                return r["D4"]
            return self._spline_rows(self.x_nodes, k)
        if location == "root":
            if k in (0, 1):
                return np.zeros((1, n))
            if k == 2:
                return r["w_xx_root"][None, :]
            if k == 4:
                return (2.0 * r["D4"][0] - r["D4"][1])[None, :]
            return self._spline_rows(np.array([0.0]), k)
        if location == "tip":
            if k == 0:
                return np.eye(n)[-1:]
            if k == 2:
                return np.zeros((1, n))
            if k == 3:
                return r["w_xxx_tip"][None, :]
            if k == 4:
                return r["D4"][-1:]
            return self._spline_rows(np.array([self.params.L]), k)
        if isinstance(location, str):
            raise ValueError(f"location must be root, tip, nodes or points, got {location!r}")
        x = np.asarray(location, dtype=float)
        if k < 4:
            return self._spline_rows(x, k)
        L = self.params.L
        if np.any(x < -1e-12 * L) or np.any(x > L * (1 + 1e-12)):
            raise ValueError(f"x must lie in [0, L] = [0, {L:g}] m")
        grid = np.vstack([2.0 * r["D4"][0] - r["D4"][1], r["D4"]])  # values at x_0..x_n
        W = np.stack([np.interp(x, self.x_grid, np.eye(n + 1)[j]) for j in range(n + 1)], axis=1)
        return W @ grid

    @cached_property
    def _paper_sampler(self):
        return self.sampler(PAPER_SIGNALS)

    def measure(self, y: np.ndarray) -> Measurements:
        """The paper controller's readings of state ``y`` (the plant's own stencils).

        ``w_xxxx`` (1/m^3) at x_1..x_{n-1} is the 5-point stencil with ghosts, at the tip
        the linear extrapolation W4_n; ``w_xx_0 = 2 w_1/dx^2`` (1/m);
        ``w_xxx_L = dx/2 W4_n - k_{n-1}/dx`` (1/m^2).
        """
        return Measurements.from_values(self._paper_sampler(np.asarray(y, dtype=float)), self.x_nodes,
                                        self.params.L)

    def measure_many(self, Y: np.ndarray) -> Measurements:
        """:meth:`measure` of states ``Y`` (n_t, n_states): scalars (n_t, 1), fields (n_t, n)."""
        return Measurements.from_values(self._paper_sampler.many(Y), self.x_nodes, self.params.L)

    def field(self, y: np.ndarray, x: np.ndarray, derivative: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Deflection and rate at arbitrary points by cubic-spline interpolation of the nodes.

        The spline through (x_0 = 0, 0), (x_i, w_i) uses the end conditions w_x(0) = 0 and
        w_xx(L) = 0 of eq. (4) (same for w_t).

        Parameters
        ----------
        y : ndarray, shape (n_states,) or (n_states, n_t)
            One state or a trajectory (columns).
        x : array_like
            Points in [0, L], m.
        derivative : int
            x-derivative order 0..3 of both outputs.

        Returns
        -------
        w, w_t : ndarray, shape (len(x),) or (len(x), n_t)
            ``d^k w/dx^k`` (m^(1-k)) and its rate (m^(1-k)/s).
        """
        k = check_int("derivative", derivative, lo=0, hi=3)
        n, L = self.n, self.params.L
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if np.any(x < -1e-12 * L) or np.any(x > L * (1 + 1e-12)):
            raise ValueError(f"x must lie in [0, L] = [0, {L:g}] m")
        y = np.asarray(y, dtype=float)
        S = self._spline_matrix(x, k)
        return S @ y[1 : n + 1], S @ y[n + 2 :]

    def _spline_matrix(self, x: np.ndarray, k: int) -> np.ndarray:
        """(len(x), n) matrix of the spline of :meth:`field`: its k-th derivative at ``x`` is ``S @ values``.

        The spline through (0, 0) and the node values with the homogeneous end conditions is
        linear in the values, so interpolating the n unit vectors once gives the map; a trajectory of
        2001 samples is then one product instead of a spline fitted to all 2001 samples' node values
        (12.7 ms -> 1.9 ms at dx = 0.025 m onto 101 points; the same numbers to ~1e-15 relative).
        """
        n = self.n
        unit = np.concatenate([np.zeros((1, n)), np.eye(n)], axis=0)
        zero = np.zeros(n)
        return CubicSpline(self.x_grid, unit, axis=0, bc_type=((1, zero), (2, zero)))(x, k)

    def initial_state(self, theta: float, theta_dot: float = 0.0, w0=None, w_t0=None) -> np.ndarray:
        """State with hub angle (rad), rate (rad/s) and fields sampled at the nodes.

        ``w0`` and ``w_t0`` are callables of x (m -> m, m -> m/s) or None (zero).
        """
        n = self.n
        y = np.zeros(self.n_states)
        y[0] = check_real("theta", theta)
        y[n + 1] = check_real("theta_dot", theta_dot)
        for fun, sl in ((w0, slice(1, n + 1)), (w_t0, slice(n + 2, None))):
            if fun is not None:
                y[sl] = np.broadcast_to(np.asarray(fun(self.x_nodes), dtype=float), (n,))
        return y

    # ---- energy -------------------------------------------------------------------------
    def energy(self, y: np.ndarray) -> float | np.ndarray:
        """Total mechanical energy T + U of the scheme, J (the exact discrete invariant).

        ``T = 1/2 I_h theta_t^2 + 1/2 sum mu_i (x_i theta_t + w_t_i)^2`` (trapezoid, tip
        mass lumped at x_n), ``U = 1/2 EI sum c_i k_i^2`` (trapezoid on the curvatures).
        ``y`` may be a trajectory (n_states, n_t); then an array of energies is returned.
        """
        n, p = self.n, self.params
        y = np.asarray(y, dtype=float)
        q, thd, v = y[1 : n + 1], y[n + 1], y[n + 2 :]
        xs = self.x_nodes.reshape((n,) + (1,) * (y.ndim - 1))
        mu = self.node_masses.reshape(xs.shape)
        cw = self.curvature_weights.reshape(xs.shape)
        k = self.curvature_matrix @ q
        T = 0.5 * p.I_h * thd**2 + 0.5 * np.sum(mu * (xs * thd + v) ** 2, axis=0)
        U = 0.5 * p.EI * np.sum(cw * k**2, axis=0)
        E = T + U
        return float(E) if y.ndim == 1 else E

    def power(self, y: np.ndarray, f0: float, fL: float, f: np.ndarray) -> float:
        """Power of the forces, W: ``f0 theta_t + sum_i Q_i r_t_i`` (= dE/dt of the scheme)."""
        n = self.n
        r_t = self.x_nodes * y[n + 1] + y[n + 2 :]
        return float(f0 * y[n + 1] + self._forces(fL, f) @ r_t)

    # ---- open-loop integration ---------------------------------------------------------
    @cached_property
    def _rk4_matrix(self) -> np.ndarray:
        """One RK4 step of the unforced linear system, I + hA + (hA)^2/2 + (hA)^3/6 + (hA)^4/24."""
        hA = self.config.dt * self.linear_operator()
        P = np.eye(self.n_states)
        term = np.eye(self.n_states)
        for j in range(1, 5):
            term = term @ hA / j
            P = P + term
        return P

    def simulate(
        self, y0: np.ndarray, t_end: float, forcing: Forcing | None = None, every: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        """Integrate the open-loop plant with the configured method.

        Parameters
        ----------
        y0 : ndarray, shape (n_states,)
            Initial state.
        t_end : float
            Final time, s (> 0).  For RK4 it is rounded to a whole number of steps dt.
        forcing : callable, optional
            ``(t, y) -> (f0, fL, f)`` in N m, N, N/m; None means unforced.
        every : int
            RK4 only: keep every ``every``-th step in the output.

        Returns
        -------
        t : ndarray, shape (n_t,)
            Output times, s.
        Y : ndarray, shape (n_states, n_t)
            States at those times.

        Notes
        -----
        Forced RK4 and ``solve_ivp`` methods run on :func:`flexmodal.integrate.integrate`, the integrator
        the closed loop uses.  Unforced RK4 uses the precomputed one-step matrix of the linear system,
        which is RK4 exactly (up to rounding).
        """
        t_end = check_real("t_end", t_end, lo=0.0, lo_open=True)
        every = check_int("every", every, lo=1)
        from .integrate import integrate  # the one integrator of the package (closed loop and studies)

        cfg, solver = self.config, self.config.solver
        y0 = np.asarray(y0, dtype=float).copy()
        if cfg.adaptive:
            if forcing is None:
                fun = lambda t, y: self.linear_operator_sparse @ y  # noqa: E731
            else:
                def fun(t, y):
                    return self.rhs(y, *forcing(t, y))
            n_out = max(int(round(t_end / cfg.dt)), 1)
            t_eval = np.linspace(0.0, t_end, n_out + 1)
            jac = self.linear_operator_sparse if solver.method in ("Radau", "BDF", "LSODA") else None
            out = integrate(fun, t_end, y0, t_eval, method=solver.method, rtol=solver.rtol, atol=solver.atol,
                            jac=jac)
            if out.status != "ok":
                raise RuntimeError(f"time integration failed: {out.message}")
            return out.t, out.Y.T
        dt = cfg.dt
        n_steps = max(int(round(t_end / dt)), 1)
        keep = np.arange(0, n_steps + 1, every)
        if forcing is not None:
            def fun(t, y):
                return self.rhs(y, *forcing(t, y))
            out = integrate(fun, n_steps * dt, y0, keep * dt, method="rk4", dt=dt)
            return keep * dt, out.Y.T
        # unforced: RK4 of the linear system is one fixed matrix per step (exactly RK4, to rounding)
        Y = np.empty((self.n_states, keep.size))
        Y[:, 0] = y0
        y = y0
        j = 1
        PT = self._rk4_matrix
        for s in range(1, n_steps + 1):
            y = PT @ y
            if j < keep.size and s == keep[j]:
                Y[:, j] = y
                j += 1
        return keep * dt, Y

    @cached_property
    def linear_operator_sparse(self) -> sp.csr_array:
        """:meth:`linear_operator` as a sparse matrix (the Jacobian for implicit solvers)."""
        return self.linear_operator(sparse=True)


def fd_plant(
    params: BeamParams = PAPER_BEAM, config: FDSetup = PAPER_FD, *, clamped: bool = False
) -> FDPlant:
    """Build the FD plant for ``params`` on the grid of ``config``.

    Parameters
    ----------
    params : BeamParams
        Physical parameters.
    config : FDSetup
        Grid step and the shared solver settings, ``FDSetup(dx, SolverSettings(...))`` (e.g.
        :data:`flexmodal.fd_config.PAPER_FD`; a scenario's is ``FDSetup(scenario.dx, scenario.solver)``).
    clamped : bool
        Lock the hub (theta_tt = 0).

    Returns
    -------
    FDPlant

    Raises
    ------
    ValueError
        If ``L / dx`` is not an integer >= 4 (message names dx), or the solver method is
        ``"rk4"`` and ``dt`` exceeds :meth:`FDPlant.stability_limit` (message names dt).
    """
    if not isinstance(config, FDSetup) or not isinstance(config.solver, SolverSettings):
        raise ValueError(f"config must be an FDSetup(dx, SolverSettings), got {type(config).__name__}")
    n = grid_size(params.L, config.dx)
    plant = FDPlant(params, config, n, bool(clamped))
    if config.method == "rk4":
        lim = plant.stability_limit("rk4")
        if config.dt > lim:
            raise ValueError(
                f"dt={config.dt:g} s exceeds the explicit RK4 stability limit {lim:.4g} s "
                f"for dx={config.dx:g} m"
            )
    return plant
