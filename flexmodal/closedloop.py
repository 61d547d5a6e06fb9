"""The closed loop: a plant and a controller plug-in, one right-hand side.

State ``Y = [y_plant, z]``: the plant's state (layout of the plant) followed by the
controller's internal states (``Controller.states``: scalars, or one value per field node).

Joint acceleration
------------------
A controller with ``uses_theta_ddot`` feeds theta'' to ``uL`` and ``u(x)``, and theta''
depends on them through the plant.  Two ways, selected by ``Scenario.theta_ddot``:

* ``"true"``: the plant is affine in the forces and the laws are affine in theta'' with a
  state-independent coefficient, so the fixed point ``a = theta_dd(u(a))`` is solved exactly:
  ``a = a0 / (1 - s)`` with ``a0`` the acceleration with the laws evaluated at ``a = 0`` and
  ``s`` the acceleration produced by the feed-forward forces ``du/da`` on the plant at rest.
  ``du/da`` is derived from the law itself at construction (its values at a = 1 minus a = 0 on
  the zero state; affinity is checked at a = 2).  This is what the paper's proof assumes: a
  perfect accelerometer read before the inputs it depends on are applied (non-causal).
* ``"estimate"``: ``a = Controller.theta_ddot_estimate(...)``; causal (``u0`` needs no theta'').

Controllers without theta'' ignore the choice.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .controllers import BarrierViolationError, Controller, get_controller
from .plant_protocol import Plant
from .scenario import Scenario

__all__ = ["ClosedLoop", "Evaluation", "FeedForward", "NonFiniteSignalError", "BarrierViolationError"]

#: Short names of readings in non-finite reports.
_SHORT = {"w_nodes": "w", "w_t_nodes": "w_t", "w_xxxx_nodes": "w_xxxx", "w_xx_root": "w_xx0",
          "w_xx_0": "w_xx0", "w_xxx_tip": "w_xxxL", "w_xxx_L": "w_xxxL"}


class NonFiniteSignalError(FloatingPointError):
    """A signal became NaN or infinite; the message names it and the time."""


class Evaluation(NamedTuple):
    """Everything at one instant (or, from :meth:`ClosedLoop.evaluate_many`, at many: scalars as
    (n_t, 1) columns, fields as (n_t, n_nodes); ``Ydot`` is then None).

    Attributes
    ----------
    readings : the controller's readings (named tuple, attributes = signal names)
    observed : what ``Controller.observe`` returned (the paper's: the disturbance estimates)
    u0, uL, u : hub torque (N m), tip force (N), distributed force at the nodes (N/m)
    d0, dL, d : the disturbances (same units)
    theta_ddot : the joint acceleration the laws used, rad/s^2
    Ydot : the closed-loop state derivative
    precomputed : result signals of the controller's the evaluation computed too, from the same
        definitions (``{name: values}``; the compiled path's sampler: the paper controller's
        ``V3``), or None; :func:`flexmodal.simulate.collect` hands them to ``result_signals``
    """

    readings: object
    observed: object
    u0: object
    uL: object
    u: object
    d0: object
    dL: object
    d: object
    theta_ddot: object
    Ydot: np.ndarray | None
    precomputed: dict | None = None


class FeedForward(NamedTuple):
    """The theta'' feed-forward derived from the laws (``theta_ddot = "true"``; see the module docstring).

    Attributes
    ----------
    uL : d uL / d theta'', N per rad/s^2
    u : d u / d theta'' at the nodes, N/m per rad/s^2
    response : plant state derivative produced by (0, uL, u) on the plant at rest
    slope : theta'' of ``response`` (dimensionless): ``a = a0 / (1 - slope)``
    """

    uL: float
    u: np.ndarray
    response: np.ndarray
    slope: float


@dataclass(eq=False)
class ClosedLoop:
    """A plant closed by the scenario's controller.

    Parameters
    ----------
    plant : Plant
        Modal or finite-difference plant.
    scenario : Scenario
        Controller kind and gains, bounds, disturbances, theta_d and the theta_ddot choice.
    controller : Controller, optional
        An instance to use instead of building ``scenario.controller`` for this plant.
    """

    plant: Plant
    scenario: Scenario
    controller: Controller | None = None
    nfev: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        sc, plant = self.scenario, self.plant
        self.x = np.asarray(plant.x_nodes)
        self.nq = self.x.size
        self.ns = plant.n_states
        self.weights = np.asarray(plant.node_weights)
        if self.controller is None:
            self.controller = get_controller(sc.controller)(sc, self.x, self.weights)
        c = self.controller
        self._sampler = plant.sampler(c.measures)
        self._reader = self._sampler.reader(*c.reader_spec())  # state -> readings, one call
        self._csampler = plant.sampler(c.constraint_signals) if c.constraint_signals else None
        self._constraints = c.constraints()
        idx, i = [], self.ns  # controller states: an index (scalar) or a slice (nodes) into Y
        for name, kind in c.states:
            if kind == "scalar":
                idx.append(i)
                i += 1
            elif kind == "nodes":
                idx.append(slice(i, i + self.nq))
                i += self.nq
            else:
                raise ValueError(f"controller {c.name!r}: state {name!r} kind must be 'scalar' or 'nodes'")
        self._zidx = tuple(idx)
        # one C-level call that picks every controller state out of Y (a tuple, even for one state)
        self._zget = (operator.itemgetter(*idx) if len(idx) > 1 else
                      (lambda Y, k=idx[0]: (Y[k],)) if idx else (lambda Y: ()))
        self._nz = i - self.ns
        self._has_u0 = "u0" in c.inputs
        self._has_uL = "uL" in c.inputs
        self._has_u = "u" in c.inputs
        self._zero_u = np.zeros(self.nq)
        self._full = self._has_u0 and self._has_uL and self._has_u
        self._estimate = c.uses_theta_ddot and sc.theta_ddot == "estimate"
        self._exact = c.uses_theta_ddot and not self._estimate
        if self._exact:
            self._ffL, self._ff = self._feedforward()
            self._ff_response = plant.rhs(np.zeros(self.ns), 0.0, self._ffL, self._ff)
            self._ff_slope = plant.theta_ddot(self._ff_response)

    # ---- derived feed-forward -------------------------------------------------------------
    @property
    def theta_ddot_mode(self) -> str:
        """``"exact"`` (fixed point solved with :attr:`feedforward`), ``"estimate"`` (the controller's
        causal estimate) or ``"none"`` (the controller does not use theta'')."""
        return "exact" if self._exact else "estimate" if self._estimate else "none"

    @property
    def feedforward(self) -> FeedForward | None:
        """The derived theta'' feed-forward (None unless :attr:`theta_ddot_mode` is ``"exact"``)."""
        if not self._exact:
            return None
        return FeedForward(float(self._ffL), np.broadcast_to(self._ff, self.x.shape).copy(),
                           self._ff_response.copy(), float(self._ff_slope))

    @property
    def state_index(self) -> tuple:
        """Where each of ``controller.states`` sits in the closed-loop state: an int (scalar) or a slice."""
        return self._zidx

    def _feedforward(self) -> tuple[float, np.ndarray]:
        """``d uL / d theta''`` and ``d u / d theta''`` from the laws (zero state, a = 0, 1, 2)."""
        c = self.controller
        s = c.readings(self._sampler(np.zeros(self.ns)))
        z = tuple(0.0 if isinstance(k, int) else np.zeros(self.nq) for k in self._zidx)
        obs = c.observe(s, z)

        def inputs(a):
            uL = c.tip_force(s, obs, a) if self._has_uL else 0.0
            u = c.field_force(s, obs, a) if self._has_u else self._zero_u
            return float(uL), np.asarray(u, dtype=float)

        (L0, f0), (L1, f1), (L2, f2) = inputs(0.0), inputs(1.0), inputs(2.0)
        ffL, ff = L1 - L0, f1 - f0
        scale = max(abs(ffL), float(np.abs(ff).max(initial=0.0)), 1e-300)
        if abs(L2 - L0 - 2 * ffL) > 1e-9 * scale or np.abs(f2 - f0 - 2 * ff).max(initial=0.0) > 1e-9 * scale:
            raise ValueError(f"controller {c.name!r}: uL and u must be affine in theta'' (uses_theta_ddot)")
        return ffL, ff

    @property
    def n_states(self) -> int:
        """Length of the closed-loop state: plant states + controller states."""
        return self.ns + self._nz

    def split(self, Y: np.ndarray) -> tuple[np.ndarray, tuple]:
        """(plant state, controller states) views of a closed-loop state."""
        return Y[: self.ns], tuple(Y[k] for k in self._zidx)

    # ---- evaluation -----------------------------------------------------------------------
    def _laws(self, s, obs, a):
        """u0, uL, u for a given theta'' (the one place the laws are called)."""
        c = self.controller
        u0 = c.hub_torque(s, obs) if self._has_u0 else 0.0
        uL = c.tip_force(s, obs, a) if self._has_uL else 0.0
        u = c.field_force(s, obs, a) if self._has_u else self._zero_u
        return u0, uL, u

    def evaluate(self, t: float, Y: np.ndarray) -> Evaluation:
        """Everything at one instant, with the state derivative."""
        s = self._reader(Y[: self.ns])
        obs = self.controller.observe(s, self._zget(Y))
        d0, dL, d = self.scenario.disturbances.at(t, self.x)
        u0, uL, u, a, ydot = self._close(s, obs, d0, dL, d, self._step_one, Y)
        Ydot = np.empty_like(Y)
        Ydot[: self.ns] = ydot
        for k, r in zip(self._zidx, self.controller.rates(s, obs, u0, uL, u), strict=True):
            Ydot[k] = r
        return Evaluation(s, obs, u0, uL, u, d0, dL, d, a, Ydot)

    def evaluate_many(self, t: np.ndarray, Y: np.ndarray) -> Evaluation:
        """:meth:`evaluate` for many samples at once (no state derivative): t (n_t,), Y (n_t, n_states).

        The same laws and the same theta'' solution (one private code path), on batched readings (scalars
        as (n_t, 1) columns, fields (n_t, n_nodes)).
        """
        c, ns = self.controller, self.ns
        s = c.readings(self._sampler.many(Y[:, :ns]))
        obs = c.observe(s, tuple(Y[:, k][:, None] if isinstance(k, int) else Y[:, k] for k in self._zidx))
        d0, dL, d = self.scenario.disturbances.at_many(np.asarray(t, dtype=float), self.x)
        u0, uL, u, a, _ = self._close(s, obs, d0, dL, d, self._step_many, Y)
        return Evaluation(s, obs, u0, uL, u, d0, dL, d, a, None)

    def _step_one(self, Y, f0, fL, fu, want_a):
        """Plant derivative and its theta'' under the forces (f0, fL, fu), one sample."""
        ydot = self.plant.rhs(Y[: self.ns], f0, fL, fu)
        return ydot, (self.plant.theta_ddot(ydot) if want_a else None)

    def _step_many(self, Y, f0, fL, fu, want_a):
        """theta'' under the forces, sample by sample, as an (n_t, 1) column (no derivative kept)."""
        if not want_a:
            return None, None
        plant, n, ns = self.plant, Y.shape[0], self.ns
        f0 = np.broadcast_to(f0, (n, 1))[:, 0]
        fL = np.broadcast_to(fL, (n, 1))[:, 0]
        fu = np.broadcast_to(fu, (n, self.nq))
        a = [plant.theta_ddot(plant.rhs(Y[i, :ns], float(f0[i]), float(fL[i]), fu[i])) for i in range(n)]
        return None, np.array(a)[:, None]

    def _close(self, s, obs, d0, dL, d, step, Y) -> tuple:
        """``(u0, uL, u, theta'', plant derivative or None from the batch)``:
        the one code path of :meth:`evaluate` and :meth:`evaluate_many`.  ``step(Y, f0, fL, fu, want_a)``
        applies the forces to the plant (one sample or many)."""
        c = self.controller
        if self._estimate:
            u0 = c.hub_torque(s, obs)
            a = c.theta_ddot_estimate(s, obs, u0)
            _, uL, u = self._laws(s, obs, a)
            ydot, _ = step(Y, u0 + d0, uL + dL, u + d, False)
        elif self._exact:
            if self._full:  # the paper's case: every input, no indirection
                u0, uL0, u_a0 = c.hub_torque(s, obs), c.tip_force(s, obs, 0.0), c.field_force(s, obs, 0.0)
            else:
                u0, uL0, u_a0 = self._laws(s, obs, 0.0)  # u_a0: u(x) at theta'' = 0
            ydot, a0 = step(Y, u0 + d0, uL0 + dL, u_a0 + d, True)
            a = a0 / (1.0 - self._ff_slope)
            if ydot is not None:  # one sample: the affine form (no second call of the laws)
                ydot = ydot + a * self._ff_response
                uL, u = uL0 + a * self._ffL, u_a0 + a * self._ff
            else:  # the batch: the laws at the solved theta'' (equal up to an ulp; results as before)
                _, uL, u = self._laws(s, obs, a)
        else:
            u0, uL, u = self._laws(s, obs, 0.0)
            ydot, a = step(Y, u0 + d0, uL + dL, u + d, True)
        return u0, uL, u, a, ydot

    def rhs(self, t: float, Y: np.ndarray) -> np.ndarray:
        """dY/dt; raises :class:`NonFiniteSignalError` naming the first non-finite signal."""
        self.nfev += 1
        ev = self.evaluate(t, Y)
        if not np.all(np.isfinite(ev.Ydot)):
            self._name_nonfinite(t, ev)
        return ev.Ydot

    def _name_nonfinite(self, t, ev: Evaluation) -> None:
        r = ev.readings
        checks = [(_SHORT.get(n, n), v) for n, v in zip(r._fields, r, strict=True) if n not in ("x", "L")]
        checks += [("d0", ev.d0), ("dL", ev.dL), ("d", ev.d)]
        if hasattr(ev.observed, "_fields"):
            checks += [(f"{n}_hat", v) for n, v in zip(ev.observed._fields, ev.observed, strict=True)]
        checks += [("u0", ev.u0), ("uL", ev.uL), ("u", ev.u), ("theta_ddot", ev.theta_ddot)]
        for name, v in checks:
            if not np.all(np.isfinite(v)):
                raise NonFiniteSignalError(f"signal {name} is not finite at t = {t:.6g} s")
        raise NonFiniteSignalError(f"the state derivative is not finite at t = {t:.6g} s")

    # ---- constraints ----------------------------------------------------------------------
    @property
    def constraints(self):
        """The controller's :class:`~flexmodal.controllers.Constraint` list."""
        return self._constraints

    def margins(self, Y: np.ndarray) -> np.ndarray:
        """Relative margins of the controller's constraints (empty without constraints)."""
        if self._csampler is None:
            return np.zeros(0)
        return self.controller.margins(self._csampler(Y[: self.ns]))

    # ---- initial state --------------------------------------------------------------------
    def initial_state(self) -> np.ndarray:
        """Closed-loop initial state; raises :class:`BarrierViolationError` if a constraint is violated."""
        sc = self.scenario
        ini = sc.initial
        y0 = self.plant.initial_state(ini.theta, ini.theta_dot, *ini.fields(sc.beam))
        c = self.controller
        if self._csampler is not None:
            c.check_initial(self._csampler(y0))
        z0 = c.initial_state(c.readings(self._sampler(y0)))
        return np.concatenate([y0] + [np.atleast_1d(np.asarray(v, dtype=float)) for v in z0])
