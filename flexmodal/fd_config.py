"""Named grid/time-step configurations of the finite-difference plant.

A :class:`FDConfig` fixes the space step, the time step and the time integrator.  It is
validated on its own (ranges, known method); the checks that need the beam (``L / dx``
an integer, ``dt`` below the explicit stability limit) are made by
:func:`flexmodal.fd_plant.fd_plant`, which knows the parameters.

Configurations
--------------
``PAPER_FD``
    dx = 0.1 m, dt = 1e-4 s, classical RK4 (the paper's section 5 grid).  Fixed-step and
    fully deterministic: the same inputs give bit-identical trajectories.
``REFINED_FD``
    dx = 0.025 m, dt = 5e-5 s, RK4 (stability limit 1.40e-4 s for the paper beam).
``MOL_FD``
    dx = 0.0125 m, method of lines with :func:`scipy.integrate.solve_ivp` (``DOP853``,
    rtol 1e-8, atol 1e-10); ``dt`` is only the output sampling interval.  The spectrum is
    purely imaginary (+- i omega_k, omega_max ~ 4 sqrt(EI/rho)/dx^2): an implicit solver
    buys nothing unless it may damp the high modes, and at these tolerances it must
    resolve them anyway.  Measured on 1 s of free vibration (``docs/fd-plant.md``):
    DOP853 needs ~4x fewer evaluations and ~10x less time than Radau with the sparse
    Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass

from flexmodal._validate import check_real

__all__ = ["FDConfig", "PAPER_FD", "REFINED_FD", "MOL_FD", "METHODS", "IVP_METHODS"]

#: Time integrators: fixed-step classical Runge-Kutta 4, or adaptive ``solve_ivp``.
METHODS = ("rk4", "solve_ivp")
#: ``solve_ivp`` methods accepted for ``method="solve_ivp"``.
IVP_METHODS = ("Radau", "BDF", "LSODA", "DOP853", "RK45")


@dataclass(frozen=True)
class FDConfig:
    """Space step, time step and integrator of the FD plant (SI units), validated.

    Parameters
    ----------
    dx : float
        Space step, m, > 0.  ``L / dx`` must be an integer >= 4 (checked by
        :func:`flexmodal.fd_plant.fd_plant`).
    dt : float
        Time step, s, > 0.  For ``method="rk4"`` the fixed step (must not exceed the
        stability limit, checked by the factory); for ``"solve_ivp"`` the output
        sampling interval only.
    method : str
        ``"rk4"`` (classical fourth-order Runge-Kutta, fixed step) or ``"solve_ivp"``.
    rtol, atol : float
        Tolerances for ``method="solve_ivp"`` (dimensionless; atol in state units: m, rad,
        m/s, rad/s).  Ignored for RK4.
    ivp_method : str
        The :func:`scipy.integrate.solve_ivp` method for ``method="solve_ivp"``.

    Raises
    ------
    ValueError
        If a field is out of range or unknown; the message names the field.
    """

    dx: float
    dt: float
    method: str = "rk4"
    rtol: float = 1e-8
    atol: float = 1e-10
    ivp_method: str = "DOP853"

    def __post_init__(self) -> None:
        object.__setattr__(self, "dx", check_real("dx", self.dx, lo=0.0, lo_open=True))
        object.__setattr__(self, "dt", check_real("dt", self.dt, lo=0.0, lo_open=True))
        object.__setattr__(self, "rtol", check_real("rtol", self.rtol, lo=0.0, lo_open=True, hi=1.0))
        object.__setattr__(self, "atol", check_real("atol", self.atol, lo=0.0, lo_open=True))
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        if self.ivp_method not in IVP_METHODS:
            raise ValueError(f"ivp_method must be one of {IVP_METHODS}, got {self.ivp_method!r}")

    @classmethod
    def from_solver(cls, dx: float, solver) -> FDConfig:
        """The grid ``dx`` with the integrator of a :class:`flexmodal.scenario.SolverSettings` (the one
        solver configuration of a simulation; ``dt`` is the RK4 step or, adaptive, the output interval)."""
        if solver.method == "rk4":
            return cls(dx=dx, dt=solver.dt, method="rk4")
        ivp = solver.method if solver.method in IVP_METHODS else "LSODA"  # etd4: closed loops only
        return cls(dx=dx, dt=solver.dt_out, method="solve_ivp", rtol=solver.rtol, atol=solver.atol,
                   ivp_method=ivp)


#: The paper's grid (section 5): dx = 0.1 m, dt = 1e-4 s, classical RK4.
PAPER_FD = FDConfig(dx=0.1, dt=1e-4, method="rk4")
#: Four times finer grid, RK4 at half the paper's step (limit 1.40e-4 s for PAPER_BEAM).
REFINED_FD = FDConfig(dx=0.025, dt=5e-5, method="rk4")
#: Method of lines on a fine grid with tolerance control (explicit DOP853).
MOL_FD = FDConfig(dx=0.0125, dt=1e-3, method="solve_ivp", rtol=1e-8, atol=1e-10, ivp_method="DOP853")
