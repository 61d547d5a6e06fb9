"""The finite-difference plant's configuration: a grid step dx and the shared :class:`SolverSettings`.

A simulation configures its integrator with one object, :class:`flexmodal.scenario.SolverSettings`
(method, tolerances, RK4 step, output interval), and the FD grid with the scenario's ``dx``.  The FD
plant and its open-loop studies use the same pair, :class:`FDSetup` ``(dx, solver)``; it holds no
setting of its own.  The checks that need the beam (``L / dx`` an integer, ``dt`` below the explicit
stability limit) are made by :func:`flexmodal.fd_plant.fd_plant`, which knows the parameters.

Configurations
--------------
``PAPER_FD``
    dx = 0.1 m, classical RK4 with dt = 1e-4 s (the paper's section 5 grid).  Fixed-step and
    fully deterministic: the same inputs give bit-identical trajectories.
``REFINED_FD``
    dx = 0.025 m, RK4 with dt = 5e-5 s (stability limit 1.40e-4 s for the paper beam).
``MOL_FD``
    dx = 0.0125 m, method of lines with :func:`scipy.integrate.solve_ivp` (``DOP853``, rtol 1e-8,
    atol 1e-10, output every 1e-3 s).  The spectrum is purely imaginary (+- i omega_k, omega_max ~
    4 sqrt(EI/rho)/dx^2): an implicit solver buys nothing unless it may damp the high modes, and at
    these tolerances it must resolve them anyway.  Measured on 1 s of free vibration
    (``docs/fd-plant.md``): DOP853 needs ~4x fewer evaluations and ~10x less time than Radau with
    the sparse Jacobian.

:func:`FDConfig` is the old constructor (deprecated): it builds the same pair.
"""

from __future__ import annotations

from typing import NamedTuple

from flexmodal._validate import check_real
from flexmodal.scenario import SolverSettings

__all__ = ["FDSetup", "FDConfig", "PAPER_FD", "REFINED_FD", "MOL_FD", "METHODS", "IVP_METHODS"]

#: Time integrators of the old :func:`FDConfig`: fixed-step RK4, or adaptive ``solve_ivp``.
METHODS = ("rk4", "solve_ivp")
#: ``solve_ivp`` methods (``SolverSettings.method`` values other than ``"rk4"``).
IVP_METHODS = ("Radau", "BDF", "LSODA", "DOP853", "RK45")


class FDSetup(NamedTuple):
    """Grid step and integrator of an FD plant: ``dx`` (m) and the shared ``SolverSettings``.

    Attributes
    ----------
    dx : float
        Space step, m; ``L / dx`` must be an integer >= 4 (checked by :func:`flexmodal.fd_plant.fd_plant`).
    solver : SolverSettings
        ``method="rk4"`` with its fixed step ``dt`` (s), or a ``solve_ivp`` method with ``rtol``,
        ``atol`` and the output interval ``dt_out`` (s).
    """

    dx: float
    solver: SolverSettings

    @property
    def method(self) -> str:
        """The solver's method (``"rk4"`` or a ``solve_ivp`` method)."""
        return self.solver.method

    @property
    def adaptive(self) -> bool:
        """True for a ``solve_ivp`` method (step chosen by the tolerances)."""
        return self.solver.method != "rk4"

    @property
    def dt(self) -> float:
        """The RK4 step, or for an adaptive method the output interval, s."""
        return self.solver.dt_out if self.adaptive else self.solver.dt


def FDConfig(dx: float, dt: float, method: str = "rk4", rtol: float = 1e-8, atol: float = 1e-10,  # noqa: N802
             ivp_method: str = "DOP853") -> FDSetup:
    """Deprecated: the FD configuration as the old fields; returns ``FDSetup(dx, SolverSettings(...))``.

    Parameters
    ----------
    dx : float
        Space step, m, > 0.
    dt : float
        RK4 step (``method="rk4"``) or output interval (``"solve_ivp"``), s, > 0.
    method : str
        ``"rk4"`` or ``"solve_ivp"``.
    rtol, atol : float
        Tolerances of ``solve_ivp`` (validated also for RK4, as before).
    ivp_method : str
        The ``solve_ivp`` method for ``method="solve_ivp"``.

    Raises
    ------
    ValueError
        If a field is out of range or unknown; the message names the field.
    """
    dx = check_real("dx", dx, lo=0.0, lo_open=True)
    dt = check_real("dt", dt, lo=0.0, lo_open=True)
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if ivp_method not in IVP_METHODS:
        raise ValueError(f"ivp_method must be one of {IVP_METHODS}, got {ivp_method!r}")
    if method == "rk4":
        return FDSetup(dx, SolverSettings(method="rk4", dt=dt, rtol=rtol, atol=atol))
    return FDSetup(dx, SolverSettings(method=ivp_method, rtol=rtol, atol=atol, dt_out=dt))


#: The paper's grid (section 5): dx = 0.1 m, dt = 1e-4 s, classical RK4.
PAPER_FD = FDSetup(0.1, SolverSettings(method="rk4", dt=1e-4))
#: Four times finer grid, RK4 at half the paper's step (limit 1.40e-4 s for PAPER_BEAM).
REFINED_FD = FDSetup(0.025, SolverSettings(method="rk4", dt=5e-5))
#: Method of lines on a fine grid with tolerance control (explicit DOP853).
MOL_FD = FDSetup(0.0125, SolverSettings(method="DOP853", rtol=1e-8, atol=1e-10, dt_out=1e-3))
