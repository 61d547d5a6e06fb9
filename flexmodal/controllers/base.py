"""The controller plug-in interface.

A controller (with its observer, if it has one) is one class derived from :class:`Controller`,
registered by name with :func:`flexmodal.controllers.register`.  It declares, as class
attributes:

``name``
    Registry name (``[controller] kind`` in a scenario file, ``--controller`` on the CLI).
``Gains``
    A frozen dataclass of its gains, with defaults and validation in ``__post_init__``; field
    ``metadata={"doc": "unit, meaning"}`` becomes the scenario-file comment.
``measures``
    The signals it reads (:class:`flexmodal.signals.Signal`), in the order of the readings tuple
    its methods receive (``s.theta``, ``s.w_t_tip``, ``s.w_nodes`` ...: attribute = ``Signal.name``).
``inputs``
    The inputs it drives, a subset of ``("u0", "uL", "u")``; the others are zero.
``states``
    Its internal states: ``(name, "scalar" | "nodes")`` pairs (a ``"nodes"`` state has one value per
    field node), e.g. observer states.
``uses_theta_ddot``
    Whether uL or u contain the joint acceleration theta''.  They must then be affine in it with a
    coefficient that does not depend on the state; the closed loop derives that coefficient from
    the law itself (evaluating it at theta'' = 0 and 1 on the zero state) and closes the loop
    exactly, or uses :meth:`Controller.theta_ddot_estimate` (scenario ``theta_ddot = "estimate"``).
``constraint_signals``
    Signals the barrier constraints read (evaluated after every integrator step).
``claims``
    Ids of the derivation checker's claims about this controller (``flexmodal verify``).
``solver_method``
    The time integrator its closed loop prefers (e.g. ``"etd4"`` for loops that keep the beam's
    bending stiffness, which are stiff and lightly damped), or None for the scenario's default
    (``"LSODA"``).  The CLI uses it when the controller is chosen with ``--controller`` and no
    ``--method``/``--dt`` is given; :func:`flexmodal.simulate.simulate` itself never changes a
    scenario's solver.
``claim_modules``
    Where the checker finds them: ``(group, "module:function")`` pairs, the function returning a
    list of :class:`derivation.claims.Claim` (imported only by the checker).

and implements the methods below (defaults: no states, zero inputs, no constraints).  Every
method must work both on one instant (scalars as floats, fields as (n_nodes,) arrays) and on a
batch (scalars as (n_t, 1) columns, fields as (n_t, n_nodes)), which plain numpy arithmetic does.
"""

from __future__ import annotations

from abc import ABC
from collections import namedtuple
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ..signals import Signal

__all__ = ["Controller", "Constraint", "INPUTS", "BarrierViolationError"]

#: The inputs a controller may drive: hub torque (N m), tip force (N), distributed force (N/m).
INPUTS: tuple[str, ...] = ("u0", "uL", "u")


class BarrierViolationError(ValueError):
    """An initial condition violates a constraint (raised before integrating)."""


@dataclass(frozen=True)
class Constraint:
    """A bound watched as a barrier event.

    Attributes
    ----------
    name : str
        Its name in violation reports (``"B1"``).
    margin_signal : str
        The result signal holding the absolute margin (``"margin_B1"``).
    bound : float or None
        The scalar bound (the absolute margin of a violation is the relative margin times it), or
        None for a field constraint (then the last sample of ``margin_signal`` is reported).
    nodes_signal : str or None
        For a field constraint, the result signal of the margins at the nodes (locates x).
    """

    name: str
    margin_signal: str
    bound: float | None = None
    nodes_signal: str | None = None


class Controller(ABC):
    """Base class of every controller plug-in (see the module docstring).

    Parameters
    ----------
    scenario : flexmodal.scenario.Scenario
        Beam, gains (an instance of ``Gains``), bounds, theta_d.
    x_nodes : ndarray
        The plant's field nodes, m.
    node_weights : ndarray
        Their quadrature weights, m.
    """

    name: ClassVar[str]
    Gains: ClassVar[type]
    measures: ClassVar[tuple[Signal, ...]]
    inputs: ClassVar[tuple[str, ...]]
    states: ClassVar[tuple[tuple[str, str], ...]] = ()
    uses_theta_ddot: ClassVar[bool] = False
    constraint_signals: ClassVar[tuple[Signal, ...]] = ()
    claims: ClassVar[tuple[str, ...]] = ()
    claim_modules: ClassVar[tuple[tuple[str, str], ...]] = ()
    #: Preferred time integrator of its closed loop (None: the scenario's, "LSODA" by default).
    solver_method: ClassVar[str | None] = None
    #: Units of the extra result signals of :meth:`result_signals`.
    signal_units: ClassVar[dict[str, str]] = {}
    #: The paper's Figures 2-11 (only the paper controller); others get generic figures.
    paper_figures: ClassVar[bool] = False
    Readings: ClassVar[type]

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if "measures" in cls.__dict__:
            # named and placed as the nested class it is (``PaperController.Readings``), so it can be
            # found by its dotted name (pickle, the API reference)
            cls.Readings = namedtuple("Readings", [s.name for s in cls.measures], module=cls.__module__)
            cls.Readings.__qualname__ = f"{cls.__qualname__}.Readings"
        bad = [i for i in cls.__dict__.get("inputs", ()) if i not in INPUTS]
        if bad:
            raise TypeError(f"{cls.__name__}.inputs: {bad} not in {INPUTS}")

    def __init__(self, scenario, x_nodes: np.ndarray, node_weights: np.ndarray) -> None:
        if not isinstance(scenario.gains, self.Gains):
            raise ValueError(f"controller {self.name!r} needs gains of type {self.Gains.__name__}, got "
                             f"{type(scenario.gains).__name__}")
        self.scenario = scenario
        self.params = scenario.beam
        self.gains = scenario.gains
        self.x = np.asarray(x_nodes, dtype=float)
        self.weights = np.asarray(node_weights, dtype=float)

    # ---- readings and states --------------------------------------------------------------
    def readings(self, values: tuple):
        """The readings object the methods receive, from the sampler's values (a named tuple)."""
        return self.Readings._make(values)

    def reader_spec(self) -> tuple:
        """``(make, layout)`` for :meth:`flexmodal.sampling.Sampler.reader`: how the closed loop builds the
        readings straight from the state (default: the ``Readings`` named tuple of ``measures``)."""
        return self.Readings, None

    def initial_state(self, s) -> tuple:
        """Initial internal states, one entry per ``states`` item (scalars, or (n_nodes,) arrays)."""
        return ()

    def observe(self, s, z: tuple):
        """Anything derived from readings and states that the laws share (e.g. estimates)."""
        return None

    # ---- laws -----------------------------------------------------------------------------
    def hub_torque(self, s, obs):
        """u0, N m (must not depend on theta'')."""
        return 0.0

    def tip_force(self, s, obs, theta_ddot):
        """uL, N."""
        return 0.0

    def field_force(self, s, obs, theta_ddot):
        """u at the nodes, N/m."""
        return np.zeros(np.shape(s[0])[:-1] + self.x.shape) if np.ndim(s[0]) else np.zeros(self.x.shape)

    def rates(self, s, obs, u0, uL, u) -> tuple:
        """Time derivatives of the states, one entry per ``states`` item."""
        return ()

    def theta_ddot_estimate(self, s, obs, u0):
        """A causal theta'' for uL and u (``theta_ddot = "estimate"``)."""
        raise ValueError(f"controller {self.name!r} has no causal theta'' estimate: use theta_ddot = 'true'")

    # ---- constraints ----------------------------------------------------------------------
    def constraints(self) -> tuple[Constraint, ...]:
        """The bounds watched as barrier events (one per entry of :meth:`margins`)."""
        return ()

    def margins(self, c: tuple) -> np.ndarray:
        """Relative margins (>= 0 inside) from the ``constraint_signals`` values ``c``."""
        return np.zeros(0)

    def check_initial(self, c: tuple) -> None:
        """Raise :class:`BarrierViolationError` if the initial readings ``c`` violate a constraint."""
        return None

    # ---- results --------------------------------------------------------------------------
    def result_signals(self, sig: dict[str, np.ndarray], s, z: tuple, obs) -> dict[str, np.ndarray]:
        """Extra named result signals (units in ``signal_units``) from the batched readings ``s``,
        states ``z``, ``obs`` and the generic signals ``sig`` computed so far."""
        return {}

    # ---- symbolic form ----------------------------------------------------------------------
    @classmethod
    def symbolic(cls) -> dict[str, Any]:
        """Its laws as SymPy expressions in the symbols of :mod:`flexmodal.derivation.plant` (``P``), keyed by
        input name (``"u0"``, ``"uL"``, ``"u"``), for the checker (imports SymPy)."""
        return {}

    @classmethod
    def describe(cls) -> dict[str, Any]:
        """The record ``flexmodal controllers --json`` prints."""
        from dataclasses import fields

        return {"name": cls.name, "measures": [str(s) for s in cls.measures], "inputs": list(cls.inputs),
                "states": [{"name": n, "kind": k} for n, k in cls.states],
                "gains": {f.name: f.default for f in fields(cls.Gains)},
                "constraints": [str(s) for s in cls.constraint_signals], "claims": list(cls.claims),
                "uses_theta_ddot": cls.uses_theta_ddot, "solver_method": cls.solver_method,
                "doc": (cls.__doc__ or "").strip().splitlines()[0]}
