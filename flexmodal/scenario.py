"""A complete simulation scenario: plant, laws, disturbances, initial state, solver.

:func:`paper_scenario` is section 5 of the paper; :mod:`flexmodal.scenario_file` reads and
writes scenarios as TOML.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ._validate import check_int, check_real
from .bounds import Bounds, paper_bounds
from .disturbances import Disturbances, paper_disturbances
from .gains import PAPER_GAINS, Gains
from .implementation.actuation import ActuatorSettings
from .implementation.sensing import SensorSettings
from .params import PAPER_BEAM, BeamParams

__all__ = ["InitialConditions", "SolverSettings", "Scenario", "paper_scenario", "paper_fd_scenario",
           "BUILTIN_SCENARIOS", "PLANTS", "THETA_DDOT"]

#: Plant kinds a :class:`Scenario` accepts: the Galerkin modal plant or the finite-difference reference.
PLANTS = ("modal", "fd")
#: How the controller gets theta_ddot: the closed loop's exact value or the causal estimate.
THETA_DDOT = ("true", "estimate")
METHODS = ("LSODA", "DOP853", "RK45", "Radau", "BDF", "rk4", "etd4")


@dataclass(frozen=True, eq=False)
class InitialConditions:
    """Initial state: hub angle (rad) and rate (rad/s), deflection w(x,0) (m) and rate (m/s).

    The initial fields are given either as vectorised callables of x (``w0`` / ``w_t0``; None is
    zero) or as modal amplitudes (``w0_modes`` / ``w_t0_modes``): ``w(x, 0) = sum_i a_i
    phi_i(x) / phi_i(L)`` over the clamped-free tip-mass modes of the scenario's beam, so ``a_i``
    is mode i's contribution to the tip deflection (m; m/s for the rate) and the same field is
    used by either plant.  Giving both forms for the same field is an error.  The observer
    estimates start at ``d0_hat``, ``dL_hat`` and ``d_hat`` (paper: 0).
    """

    theta: float = field(default=0.2, metadata={"doc": "rad, joint angle theta(0)"})
    theta_dot: float = field(default=0.0, metadata={"doc": "rad/s, joint rate"})
    w0: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False, metadata={
        "doc": "m, deflection w(x, 0), formula in x", "formula": ("x",), "optional": True})
    w_t0: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False, metadata={
        "doc": "m/s, deflection rate w_t(x, 0), formula in x", "formula": ("x",), "optional": True})
    w0_modes: tuple[float, ...] = field(default=(), metadata={
        "doc": "m, w(x, 0) as peak amplitudes of the clamped tip-mass modes (instead of w0)"})
    w_t0_modes: tuple[float, ...] = field(default=(), metadata={
        "doc": "m/s, w_t(x, 0) as modal peak amplitudes (instead of w_t0)"})
    d0_hat: float = field(default=0.0, metadata={"doc": "N m, observer estimate of d0 at t = 0"})
    dL_hat: float = field(default=0.0, metadata={"doc": "N, observer estimate of dL at t = 0"})
    d_hat: float = field(default=0.0, metadata={"doc": "N/m, observer estimate of d (uniform) at t = 0"})
    sources: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("theta", "theta_dot", "d0_hat", "dL_hat", "d_hat"):
            object.__setattr__(self, name, check_real(name, getattr(self, name)))
        for name, fun in (("w0_modes", self.w0), ("w_t0_modes", self.w_t0)):
            amps = getattr(self, name)
            if isinstance(amps, str) or not hasattr(amps, "__iter__"):
                raise ValueError(f"{name} must be a list of numbers (m per mode), got {amps!r}")
            amps = tuple(check_real(f"{name}[{i}]", a) for i, a in enumerate(amps))
            if len(amps) > 400:
                raise ValueError(f"{name} may have at most 400 amplitudes, got {len(amps)}")
            if amps and fun is not None:
                field_name = name.removesuffix("_modes")
                raise ValueError(f"give either {field_name} or {name}, not both")
            object.__setattr__(self, name, amps)

    def fields(self, params: BeamParams):
        """The initial deflection and rate as callables of x (or None), for ``Plant.initial_state``."""
        return (self.w0 if not self.w0_modes else _ModalField(params, self.w0_modes),
                self.w_t0 if not self.w_t0_modes else _ModalField(params, self.w_t0_modes))


@dataclass(frozen=True, eq=False)
class _ModalField:
    """``x -> sum_i a_i phi_i(x) / max|phi_i|`` over the clamped tip-mass modes (peak-normalised)."""

    params: BeamParams
    amplitudes: tuple[float, ...]

    def __call__(self, x):
        from .modes import clamped_modes

        modes = clamped_modes(self.params, len(self.amplitudes))
        x = np.asarray(x, dtype=float)
        phi = modes.shapes(np.atleast_1d(x))
        peak = np.abs(modes.shapes(np.linspace(0.0, self.params.L, 4001))).max(axis=1)
        return (np.asarray(self.amplitudes) / peak) @ phi


@dataclass(frozen=True)
class SolverSettings:
    """Time integration.

    Parameters
    ----------
    method : str
        ``"LSODA"`` (default: ODEPACK's Adams/BDF switching multistep method; the closed loop
        is smooth and not stiff, because the laws cancel the bending stiffness, so it runs Adams
        at 1-2 RHS evaluations per step: on the paper scenario, N = 8, it needs 2 880 evaluations
        at rtol 1e-8 against 6 704 for DOP853, with a time-integration error of 8e-10 rad in theta,
        well below the N = 8 truncation error of 1e-7 rad; ``docs/performance.md``), another
        ``solve_ivp`` method (``"DOP853"``, ...), or ``"rk4"`` (classical fixed step, the FD paper
        setting), or ``"etd4"`` (exponential RK4 on the closed loop's Jacobian, fixed step ``dt``,
        default ``dt_out / 20``: :mod:`flexmodal.exponential`; for the stiff, lightly damped
        boundary-controlled loops).
    rtol, atol : float
        Tolerances of adaptive methods.
    dt : float or None
        Fixed step of ``"rk4"``, s.
    dt_out : float
        Output sampling interval, s.
    n_x_out : int
        Number of points of the uniform output grid on [0, L].
    barrier_tol : float
        Stop when a margin B - |e| falls below ``barrier_tol * B`` ("about to cross").
    divergence_limit : float
        Stop with status ``"diverged"`` when the deflection |w(x, t)| at a field node or the tip
        reaches ``divergence_limit * L`` (default 1: a deflection as large as the beam is outside the
        small-deflection Euler-Bernoulli model by orders of magnitude; :mod:`flexmodal.divergence`).
    """

    method: str = field(default="LSODA", metadata={
        "doc": '"LSODA", "DOP853", "RK45", "Radau", "BDF", "rk4" (fixed step dt) or "etd4"'})
    rtol: float = field(default=1e-8, metadata={"doc": "relative tolerance of adaptive methods"})
    atol: float = field(default=1e-10, metadata={"doc": "absolute tolerance of adaptive methods"})
    dt: float | None = field(default=None, metadata={"doc": 's, fixed step of "rk4"', "optional": True})
    dt_out: float = field(default=0.01, metadata={"doc": "s, output sampling interval"})
    n_x_out: int = field(default=51, metadata={"doc": "points of the output grid on [0, L], >= 2"})
    barrier_tol: float = field(default=1e-3, metadata={
        "doc": "stop when a margin B - |e| < barrier_tol * B, in [0, 0.5]"})
    divergence_limit: float = field(default=1.0, metadata={
        "doc": 'stop ("diverged") when |w(x, t)| reaches divergence_limit * L, > 0'})

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"solver method must be one of {', '.join(METHODS)}, got {self.method!r}")
        object.__setattr__(self, "rtol", check_real("rtol", self.rtol, lo=1e-14, hi=1e-1))
        object.__setattr__(self, "atol", check_real("atol", self.atol, lo=0.0, lo_open=True))
        if self.dt is not None:
            object.__setattr__(self, "dt", check_real("dt", self.dt, lo=0.0, lo_open=True))
        if self.method == "rk4" and self.dt is None:
            raise ValueError("solver method 'rk4' needs a fixed step dt")
        object.__setattr__(self, "dt_out", check_real("dt_out", self.dt_out, lo=0.0, lo_open=True))
        object.__setattr__(self, "n_x_out", check_int("n_x_out", self.n_x_out, lo=2))
        object.__setattr__(self, "barrier_tol", check_real("barrier_tol", self.barrier_tol, lo=0.0, hi=0.5))
        object.__setattr__(self, "divergence_limit",
                           check_real("divergence_limit", self.divergence_limit, lo=0.0, lo_open=True))


@dataclass(frozen=True, eq=False)
class Scenario:
    """Everything a simulation needs.

    Parameters
    ----------
    beam : BeamParams
    gains : dataclass
        The controller's gains: an instance of ``get_controller(controller).Gains``
        (:class:`flexmodal.gains.Gains` for the paper's controller).
    bounds : Bounds
    disturbances : Disturbances
    initial : InitialConditions
    theta_d : float
        Desired joint angle, rad.
    t_final : float
        Horizon, s, > 0.
    n_modes : int
        Modes of the Galerkin plant, >= 1.
    plant : str
        ``"modal"`` or ``"fd"``.
    dx : float
        Grid step of the FD plant, m.
    theta_ddot : str
        ``"true"`` (the plant's joint acceleration, algebraic loop solved exactly) or
        ``"estimate"`` (causal: ``(EI w_xx(0) + u0 + d0_hat) / I_h`` from eq. 1).
    solver : SolverSettings
    controller : str
        Registered controller name (:func:`flexmodal.controllers.list_controllers`), default
        ``"paper"``.
    sensors : SensorSettings
        Sampling period, noise, quantisation, delay, strain gauges (``[sensors]``; default ideal,
        continuous).
    actuators : ActuatorSettings
        Saturation, rate limits, lags, patches (``[actuators]``; default ideal).
    controller_model : tuple of (str, float)
        The controller's own beam parameters where they differ from ``beam``
        (``[controller.model]``; default none: no model mismatch).
    """

    beam: BeamParams = PAPER_BEAM
    gains: Gains = PAPER_GAINS
    bounds: Bounds = field(default_factory=paper_bounds)
    disturbances: Disturbances = field(default_factory=paper_disturbances)
    initial: InitialConditions = field(default_factory=InitialConditions)
    # the [simulation] keys of a scenario file are the fields with a "doc" (scenario_file.keys_of)
    name: str = field(default="custom", metadata={"doc": "label of the scenario (kept in results)"})
    theta_d: float = field(default=0.5, metadata={"doc": "rad, desired joint angle"})
    t_final: float = field(default=20.0, metadata={"doc": "s, horizon, > 0"})
    plant: str = field(default="modal", metadata={
        "doc": '"modal" (Galerkin, n_modes) or "fd" (finite differences, dx)'})
    n_modes: int = field(default=8, metadata={"doc": "modes of the modal plant, 1..400"})
    dx: float = field(default=0.1, metadata={"doc": "m, grid step of the fd plant, > 0"})
    theta_ddot: str = field(default="true", metadata={
        "doc": '"true" (exact joint acceleration) or "estimate" (causal, eq. 1)'})
    solver: SolverSettings = field(default_factory=SolverSettings)
    controller: str = "paper"
    sensors: SensorSettings = field(default_factory=SensorSettings)
    actuators: ActuatorSettings = field(default_factory=ActuatorSettings)
    controller_model: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "theta_d", check_real("theta_d", self.theta_d))
        object.__setattr__(self, "t_final", check_real("t_final", self.t_final, lo=0.0, lo_open=True))
        object.__setattr__(self, "n_modes", check_int("n_modes", self.n_modes, lo=1, hi=400))
        object.__setattr__(self, "dx", check_real("dx", self.dx, lo=0.0, lo_open=True))
        from .plants import plant_names

        if self.plant not in plant_names():
            raise ValueError(f"plant must be one of {', '.join(plant_names())}, got {self.plant!r}")
        if self.theta_ddot not in THETA_DDOT:
            raise ValueError(f"theta_ddot must be one of {', '.join(THETA_DDOT)}, got {self.theta_ddot!r}")
        self.bounds.validate(self.beam.L)
        from .controllers import get_controller

        cls = get_controller(self.controller)
        if not isinstance(self.gains, cls.Gains):
            raise ValueError(f"gains must be {cls.Gains.__name__} for controller {self.controller!r}, got "
                             f"{type(self.gains).__name__}")
        from .implementation.mismatch import controller_model

        table = dict(self.controller_model)
        object.__setattr__(self, "controller_model", tuple(sorted(table.items())))
        controller_model(self.beam, table)  # raises naming controller.model.KEY
        if self.sensors.strain_gauges and max(self.sensors.strain_gauges) > self.beam.L:
            raise ValueError(f"sensors.strain_gauges must lie in [0, L = {self.beam.L:g}] m, "
                             f"got {list(self.sensors.strain_gauges)}")

    @property
    def model_beam(self) -> BeamParams:
        """The controller's beam parameters (``beam`` with ``controller_model`` applied)."""
        from .implementation.mismatch import controller_model

        return controller_model(self.beam, dict(self.controller_model))

    @property
    def implemented(self) -> bool:
        """True if sensors, actuators or the controller's model are not the ideal ones."""
        return self.sensors.sampled or not self.actuators.is_identity or bool(self.controller_model)

    def to_dict(self) -> dict[str, object]:
        """Serializable description (for results metadata)."""
        from dataclasses import asdict

        from .implementation.config import to_dict_entries

        ini = self.initial
        return {
            "name": self.name,
            "controller": self.controller,
            "beam": self.beam.to_dict(),
            "gains": asdict(self.gains),
            "bounds": self.bounds.to_dict(),
            "disturbances": self.disturbances.to_dict(),
            "initial": {"theta": ini.theta, "theta_dot": ini.theta_dot, "d0_hat": ini.d0_hat,
                        "dL_hat": ini.dL_hat, "d_hat": ini.d_hat, **ini.sources,
                        "w0_modes": list(ini.w0_modes), "w_t0_modes": list(ini.w_t0_modes)},
            "theta_d": self.theta_d,
            "t_final": self.t_final,
            "n_modes": self.n_modes,
            "plant": self.plant,
            "dx": self.dx,
            "theta_ddot": self.theta_ddot,
            "solver": asdict(self.solver),
            **to_dict_entries(self.sensors, self.actuators, self.controller_model),
        }


def paper_scenario(**changes) -> Scenario:
    """Section 5 of the paper (20 s horizon, 8 modes, modal plant); keyword overrides allowed."""
    from dataclasses import replace

    return replace(Scenario(name="paper"), **changes)


def paper_fd_scenario(**changes) -> Scenario:
    """Section 5 on the finite-difference plant in the paper's own setting: dx = 0.1 m, explicit
    classical RK4 with dt = 1e-4 s (``flexmodal.fd_config.PAPER_FD``; ~40 s of wall time)."""
    from dataclasses import replace

    base = Scenario(name="paper-fd", plant="fd", dx=0.1, solver=SolverSettings(method="rk4", dt=1e-4))
    return replace(base, **changes)


#: Built-in scenarios by name (``flexmodal scenario show NAME``, ``flexmodal simulate --scenario NAME``).
BUILTIN_SCENARIOS = {"paper": paper_scenario, "paper-fd": paper_fd_scenario}
