"""Run a scenario: build the plant, close the loop, integrate, collect named signals."""

from __future__ import annotations

import time

import numpy as np

from . import __version__
from .closedloop import ClosedLoop, NonFiniteSignalError
from .divergence import DIVERGED, DeflectionGuard, truncate_diverged
from .integrate import integrate
from .plant_protocol import Plant
from .results import SimulationResult, first_samples
from .scenario import Scenario
from .signals import signals

__all__ = ["simulate", "build_plant", "finish", "collect", "sample_times"]

def build_plant(scenario: Scenario) -> Plant:
    """The plant a scenario asks for, from the plant registry (:mod:`flexmodal.plants`: ``"modal"``,
    Galerkin with ``n_modes``; ``"fd"``, grid ``dx``)."""
    from .plants import build

    return build(scenario)


def simulate(scenario: Scenario, plant: Plant | None = None, progress=None, loop_factory=ClosedLoop,
             backend: str = "numpy") -> SimulationResult:
    """Simulate the closed loop of ``scenario``.

    Parameters
    ----------
    scenario : Scenario
        What to run.
    plant : Plant, optional
        A plant to use instead of :func:`build_plant` (e.g. an FD plant with custom settings).
    progress : callable, optional
        Called with the current time (s) after each step.
    loop_factory : callable, optional
        ``loop_factory(plant, scenario)`` builds the closed loop (default :class:`ClosedLoop`; e.g.
        :class:`flexmodal.implementation.continuous.SaturatedClosedLoop` via ``functools.partial``).
    backend : str
        ``"numpy"`` (this function) or ``"fast"``: :func:`flexmodal.fast.api.simulate_fast`, the
        compiled path (needs numba; otherwise it falls back to numpy with a notice). Scenarios with
        sensor or actuator models run on numpy (with a notice).

    Returns
    -------
    SimulationResult
        Samples every ``solver.dt_out`` up to ``t_final`` or to where the run stopped; the
        metadata say why (``status``) and, for a barrier stop, which bound, when, and the margin;
        for a divergence (status ``"diverged"``, :mod:`flexmodal.divergence`), ``divergence``:
        the signal, where, when and the limit.

    Raises
    ------
    flexmodal.closedloop.BarrierViolationError
        If the initial condition violates a bound (nothing is integrated).
    ValueError
        If the initial deflection is at or beyond ``solver.divergence_limit * L``, or if
        ``solver.method`` is ``"rk4"`` and ``dt`` is above the closed loop's RK4 stability
        limit (:mod:`flexmodal.rk4_limit`; the FD plant checks its own when built).
    """
    if backend not in ("numpy", "fast"):
        raise ValueError(f"backend must be 'numpy' or 'fast', got {backend!r}")
    if backend == "fast" and (scenario.sensors.sampled or scenario.implemented):
        import sys

        print("flexmodal: the fast path has no sensor/actuator models; running the numpy path",
              file=sys.stderr)
        backend = "numpy"
    if backend == "fast":
        from .fast.api import simulate_fast

        return simulate_fast(scenario, plant=plant, progress=progress)
    if scenario.sensors.sampled:  # the digital loop (flexmodal.implementation)
        from .implementation.sampled_loop import simulate_sampled

        return simulate_sampled(scenario, plant=plant, progress=progress)
    if scenario.implemented and loop_factory is ClosedLoop:  # Ts = 0 with saturation/patches/mismatch
        from functools import partial

        from .implementation.continuous import SaturatedClosedLoop

        loop_factory = partial(SaturatedClosedLoop, actuators=scenario.actuators)
    t_start = time.perf_counter()
    plant = plant if plant is not None else build_plant(scenario)
    loop = loop_factory(plant, scenario)
    Y0 = loop.initial_state()
    if scenario.plant == "modal" and scenario.solver.method == "rk4":
        from .rk4_limit import check_rk4_step  # the FD plant checks its own limit when built

        check_rk4_step(loop, scenario.solver.dt)
    s = scenario.solver
    t_eval = sample_times(scenario.t_final, s.dt_out)
    tol = s.barrier_tol
    monitor = (lambda Y: loop.margins(Y) - tol) if loop.constraints else None
    jac, dt = None, s.dt
    if s.method in ("BDF", "Radau", "etd4"):  # the closed loop's Jacobian (flexmodal.jacobian)
        from .jacobian import LoopJacobian

        lj = LoopJacobian(loop.rhs, Y0)
        jac = lj.matrix if s.method == "etd4" else lj.for_solver()
        dt = s.dt if s.dt is not None or s.method != "etd4" else s.dt_out / 20
    guard = DeflectionGuard(plant, scenario.beam.L, s.divergence_limit)
    guard.check_initial(Y0)
    out = integrate(loop.rhs, scenario.t_final, Y0, t_eval, method=s.method, rtol=s.rtol, atol=s.atol,
                    dt=dt, monitor=monitor, progress=progress, nonfinite=NonFiniteSignalError, jac=jac,
                    guard=guard)
    return finish(loop, out, time.perf_counter() - t_start)


def finish(loop: ClosedLoop, out, wall: float, sampled=None, w_max=None, collected=None) -> SimulationResult:
    """The result of a run: signals at the samples and the metadata (status, violation, ...).

    Parameters
    ----------
    loop : ClosedLoop
    out : flexmodal.integrate.IntegrationOutcome
        What the integrator returned (samples, status, event, nfev).
    wall : float
        Wall time of the run, s.
    sampled : optional
        What :func:`collect` evaluates the laws' signals on instead of ``loop`` (the compiled
        path passes its kernels' sampler; same attributes and ``evaluate_many``).
    w_max : numpy.ndarray, optional
        Largest |w| (m) over the plant's nodes and the tip per sample of ``out``, for the divergence
        guard, if the caller has them (:func:`flexmodal.divergence.truncate_diverged`).
    collected : dict of str to numpy.ndarray, optional
        The signals :func:`collect` returns, already collected by the caller at ``out``'s samples
        (at least as many as the guard keeps; the compiled path's, collected in blocks while it
        integrated): their first samples are the result's.
    """
    scenario = loop.scenario
    # the guard on samples computed elsewhere (the compiled path); a no-op on the numpy path's
    guard = DeflectionGuard(loop.plant, scenario.beam.L, scenario.solver.divergence_limit)
    out = truncate_diverged(out, guard, w_max)
    if collected is not None:
        result = SimulationResult(first_samples(collected, out.t.size))
    else:
        result = collect(loop if sampled is None else sampled, out.t, out.Y)
    violation = None
    if out.status == "barrier_violated":
        i = out.event["index"]
        marg = loop.margins(out.Y[-1])[i]
        con = loop.constraints[i]
        violation = {"t": out.event["t"], "bound": con.name, "relative_margin": float(marg),
                     "margin": float(marg * con.bound) if con.bound is not None else
                     float(result.signals[con.margin_signal][-1])}
        if con.nodes_signal is not None:
            j = int(np.argmin(result.signals[con.nodes_signal][-1]))
            violation["x"] = float(loop.x[j])
    result.meta.update({
        "status": out.status, "message": out.message, "violation": violation,
        "scenario": scenario.to_dict(), "version": __version__, "plant": scenario.plant,
        "controller": scenario.controller, "inputs": list(loop.controller.inputs),
        "paper_figures": bool(loop.controller.paper_figures),
        "n_modes": scenario.n_modes if scenario.plant == "modal" else None,
        "n_nodes": int(loop.nq), "wall_time_s": wall, "nfev": int(out.nfev),
        "divergence": out.event if out.status == DIVERGED else None,
    })
    result.meta["signal_units"] = dict(loop.controller.signal_units)
    if scenario.implemented:
        from .implementation.sampled_loop import saturation_fractions

        result.meta["saturation"] = saturation_fractions(result.signals, dict(scenario.actuators.saturation))
        result.meta["controller_model"] = scenario.model_beam.to_dict()
    return result


def sample_times(t_final: float, dt_out: float) -> np.ndarray:
    """Output samples ``0, dt_out, 2 dt_out, ...`` up to ``t_final``, and ``t_final`` itself last."""
    n_out = int(np.floor(t_final / dt_out + 1e-9))
    t_eval = np.linspace(0.0, n_out * dt_out, n_out + 1)
    if t_final - t_eval[-1] > 1e-9 * dt_out:
        t_eval = np.append(t_eval, t_final)
    return t_eval


def collect(loop: ClosedLoop, t: np.ndarray, Y: np.ndarray) -> SimulationResult:
    """Recompute every named signal at the samples (laws evaluated exactly as in the RHS).

    Generic signals (every controller): t, x_out, x_nodes, theta, theta_dot, theta_ddot, w_tip,
    w_t_tip, the inputs the controller drives (u0, uL, u, u_max), the disturbances d0, dL, d, the
    fields w, w_t on x_out and w_max, the plant's energy and the power supplied to it
    (``theta'(u0 + d0) + r_t(L)(uL + dL) + int r_t (u + d) dx``, node quadrature); then the
    controller's own (``Controller.result_signals``).
    """
    sc = loop.scenario
    c = loop.controller
    L = sc.beam.L
    x_out = np.linspace(0.0, L, sc.solver.n_x_out)
    nt = t.size
    sig: dict[str, np.ndarray] = {"t": t, "x_out": x_out, "x_nodes": loop.x.copy()}
    ev = loop.evaluate_many(t, Y)
    ns = loop.ns
    base = loop.plant.sample_many(Y[:, :ns], _GENERIC)
    scal = {"theta": base["theta"], "theta_dot": base["theta_dot"], "theta_ddot": ev.theta_ddot,
            "w_tip": base["w_tip"], "w_t_tip": base["w_t_tip"], "d0": ev.d0, "dL": ev.dL}
    if "u0" in c.inputs:
        scal["u0"] = ev.u0
    if "uL" in c.inputs:
        scal["uL"] = ev.uL
    scal = {k: np.ascontiguousarray(np.broadcast_to(v, (nt, 1))[:, 0], dtype=float) for k, v in scal.items()}
    sig.update(scal)
    sig["d"] = np.ascontiguousarray(np.broadcast_to(ev.d, (nt, loop.nq)))
    if "u" in c.inputs:
        sig["u"] = np.ascontiguousarray(np.broadcast_to(ev.u, (nt, loop.nq)))
        sig["u_max"] = np.abs(sig["u"]).max(axis=1)
    r_t = loop.x * base["theta_dot"] + base["w_t_nodes"]
    u_nodes = sig["u"] if "u" in sig else 0.0
    sig["power"] = (sig["theta_dot"] * (scal.get("u0", 0.0) + sig["d0"])
                    + (L * sig["theta_dot"] + sig["w_t_tip"]) * (scal.get("uL", 0.0) + sig["dL"])
                    + (r_t * (u_nodes + sig["d"])) @ loop.weights)
    sig["energy"] = np.asarray(loop.plant.energy(Y[:, :ns].T), dtype=float).reshape(nt)
    w, w_t = loop.plant.field(Y[:, :ns].T, x_out)
    sig["w"], sig["w_t"] = w.T, w_t.T
    sig["w_max"] = np.abs(sig["w"]).max(axis=1)
    z = tuple(Y[:, k][:, None] if isinstance(k, int) else Y[:, k] for k in loop.state_index)
    if ev.precomputed:  # the controller's signals the evaluation computed already (Evaluation)
        sig.update(ev.precomputed)
    sig.update(c.result_signals(sig, ev.readings, z, ev.observed))
    return SimulationResult(sig)


#: Signals every result holds, whatever the controller reads.
_GENERIC = signals("theta", "theta_dot", "w@tip", "w_t@tip", "w_t@nodes")
