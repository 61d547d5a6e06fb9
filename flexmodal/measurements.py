"""What the sensors read at one instant: the interface between plants and laws.

Both plants (the Galerkin plant in :mod:`flexmodal.plant` and the
finite-difference plant in :mod:`verification.fd_plant`) produce a
:class:`Measurements` from their state; the observer and controller in
:mod:`flexmodal.laws` only ever see this object.  A plant also exposes the
:class:`Plant` protocol below so that :mod:`flexmodal.closedloop` can drive it.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np

from .params import BeamParams

__all__ = ["Measurements", "Plant"]


class Measurements(NamedTuple):
    """Sensor readings at one instant (SI units); immutable (a named tuple: cheap to build in a RHS).

    Attributes
    ----------
    theta : float
        Joint angle, rad.
    theta_dot : float
        Joint rate, rad/s.
    x : ndarray, shape (n,)
        Field nodes, m: where u(x) is applied and d(x) is estimated (interior of (0, L)
        for the modal plant; the free grid nodes for the FD plant).
    w, w_t : ndarray, shape (n,)
        Deflection (m) and its rate (m/s) at the field nodes.
    w_xxxx : ndarray, shape (n,)
        Fourth x-derivative of the deflection at the field nodes, m^-3.
    w_L, w_t_L : float
        Tip deflection (m) and rate (m/s).
    w_xx_0 : float
        Root curvature w_xx(0), 1/m (root bending moment / EI).
    w_xxx_L : float
        Third derivative at the tip w_xxx(L), 1/m^2 (tip shear / EI).
    L : float
        Beam length, m (for the tip position L theta + w(L)).
    """

    theta: float
    theta_dot: float
    x: np.ndarray
    w: np.ndarray
    w_t: np.ndarray
    w_xxxx: np.ndarray
    w_L: float
    w_t_L: float
    w_xx_0: float
    w_xxx_L: float
    L: float

    @property
    def r_t(self) -> np.ndarray:
        """Absolute transverse velocity x theta_dot + w_t at the field nodes, m/s."""
        return self.x * self.theta_dot + self.w_t

    @property
    def r_t_L(self) -> float:
        """Absolute tip velocity L theta_dot + w_t(L), m/s."""
        return self.L * self.theta_dot + self.w_t_L


class Plant(Protocol):
    """The interface the closed loop needs from a plant.

    The state ``y`` is a flat float array of length ``n_states``; its layout is the
    plant's business.  ``rhs`` must be affine in the forces: the closed loop relies on
    it to solve for theta_ddot exactly when the control law depends on it.

    Optional: ``measure_many(Y)`` for a (n_t, n_states) array, returning batched
    :class:`Measurements` (scalars as (n_t, 1) columns, fields as (n_t, n_nodes)); result
    collection uses it when present (the Galerkin plant has it) and measures sample by sample
    otherwise.
    """

    params: BeamParams

    @property
    def x_nodes(self) -> np.ndarray:
        """Field nodes (m) where distributed forces are applied and measured."""
        ...

    @property
    def n_states(self) -> int:
        """Length of the state vector."""
        ...

    def measure(self, y: np.ndarray) -> Measurements:
        """Sensor readings of state ``y``."""
        ...

    def rhs(self, y: np.ndarray, f0: float, fL: float, f: np.ndarray) -> np.ndarray:
        """State derivative under hub torque f0 (N m), tip force fL (N) and distributed force
        f (N/m, at ``x_nodes``): each the sum of control and disturbance."""
        ...

    def theta_ddot(self, ydot: np.ndarray) -> float:
        """The joint acceleration (rad/s^2) contained in a state derivative."""
        ...

    def initial_state(self, theta: float, theta_dot: float, w0=None, w_t0=None) -> np.ndarray:
        """State for given hub angle/rate and initial deflection/rate fields (callables of x)."""
        ...

    def field(self, y: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Deflection w (m) and rate w_t (m/s) at arbitrary points x (m) for output."""
        ...
