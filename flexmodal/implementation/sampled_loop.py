"""The sampled (digital) closed loop, for any registered controller.

Between sample instants t_k = k Ts the plant is propagated with the inputs held (zero-order
hold) and the disturbances continuous.  The plants are linear, so this is exact
(:class:`~flexmodal.implementation.zoh.ExactZOH`: matrix exponentials, Gauss quadrature of the
disturbance); the constraint margins are checked at every sample and a crossing is located inside
the step by Brent's method on the exact propagation.  A plant that is not linear is integrated
step by step by the scenario's integrator (restarted at every sample) with the barrier monitor
on.  At t_k:

1. the sensors read the plant (:class:`~flexmodal.implementation.requests.RequestChain` for the
   controller's declared ``measures``: noise, quantisation, delay, strain-gauge spline, backward
   differences);
2. the controller (built with the controller's own beam model, ``[controller.model]``) forms its
   observations and commands;
3. the actuators (:class:`~flexmodal.implementation.actuation.ActuatorChain`) turn the commands
   into the held inputs;
4. the controller's states advance by forward Euler over Ts with its ``rates`` (fed the applied
   inputs), as a digital controller would: stable for an observer pole -k when k Ts < 2.

A controller that uses theta'' gets it from a joint-acceleration sensor (``theta_ddot="true"``:
the plant's acceleration at t_k under the inputs held over the previous sample, i.e. read just
before the update: causal, unlike the continuous loop's exact algebraic solution; noise name
``theta_ddot``) or from its causal estimate (``"estimate"``).

A non-finite command or observation stops the run naming the signal (status ``"non_finite"``;
when a *measured* error is at or beyond its bound the message says the barrier law is singular
there); a barrier stops it as in the continuous loop; a beam deflection reaching
``solver.divergence_limit * L`` stops it with status ``"diverged"``, located inside the step
(:mod:`flexmodal.divergence`: a digital loop can grow to 1e240 without a non-finite value); all
keep the samples so far.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .. import __version__
from ..closedloop import ClosedLoop, NonFiniteSignalError
from ..controllers import get_controller
from ..divergence import DIVERGED, DeflectionGuard
from ..integrate import IntegrationOutcome, integrate
from ..results import SimulationResult
from ..scenario import Scenario
from ..signals import Signal
from .actuation import ActuatorChain
from .mismatch import relative_mismatch
from .noise import NoiseSource
from .requests import RequestChain
from .zoh import ExactZOH

__all__ = ["simulate_sampled", "saturation_fractions", "model_controller", "noise_names"]


def model_controller(scenario: Scenario, plant):
    """The scenario's controller for ``plant``, built on the controller's own beam model."""
    sc = scenario if not scenario.controller_model else replace(scenario, beam=scenario.model_beam,
                                                                controller_model=())
    return get_controller(scenario.controller)(sc, np.asarray(plant.x_nodes), np.asarray(plant.node_weights))


def noise_names(controller_cls, sensors) -> tuple[str, ...]:
    """Signal names a noise std may be given for with this controller (and these sensor settings)."""
    dummy = RequestChain(replace(sensors, sample_period=sensors.sample_period or 1.0, noise_std=(),
                                 quantisation=()), 1.0, np.array([0.5]), controller_cls.measures, Signal)
    names = list(dummy.noise_names)
    if controller_cls.uses_theta_ddot:
        names.append("theta_ddot")
    return tuple(names)


def saturation_fractions(applied: dict[str, np.ndarray], limits: dict[str, float]) -> dict[str, float]:
    """Fraction of the samples each limited input spent at its limit (u: any node at it).

    Inputs a controller does not drive are at 0, never at a limit.
    """
    out = {}
    for name, lim in limits.items():
        if name not in applied:
            out[name] = 0.0
            continue
        v = np.abs(np.asarray(applied[name], dtype=float))
        hit = v >= lim * (1.0 - 1e-12)
        if hit.ndim > 1:
            hit = hit.any(axis=1)
        out[name] = float(hit.mean()) if hit.size else 0.0
    return out


def _check_finite(t: float, named: dict[str, object]) -> None:
    for name, v in named.items():
        if not np.all(np.isfinite(v)):
            raise NonFiniteSignalError(f"signal {name} is not finite at t = {t:.6g} s")


def _state_index(controller, ns: int, nq: int) -> tuple:
    idx, i = [], ns
    for _name, kind in controller.states:
        if kind == "scalar":
            idx.append(i)
            i += 1
        else:
            idx.append(slice(i, i + nq))
            i += nq
    return tuple(idx), i - ns


def _why(controller, readings, scenario) -> str:
    """Why a barrier law may be singular: a *measured* error at or beyond its bound."""
    names = readings._fields if hasattr(readings, "_fields") else ()
    b = scenario.bounds
    if "theta" in names and abs(readings.theta - scenario.theta_d) >= b.B1:
        return " (the measured |theta - theta_d| is at or beyond B1)"
    B3 = getattr(controller, "B3_nodes", None)
    w = getattr(readings, "w", None)
    if B3 is not None and w is not None:
        bad = np.abs(w) >= B3
        if np.any(bad):
            i = int(np.argmax(bad))
            return (f" (the measured |w| = {abs(w[i]):.3g} m >= B3 = {B3[i]:.3g} m at x = "
                    f"{controller.x[i]:.4g} m: the barrier law is singular there)")
    wL = getattr(readings, "w_L", None)
    if wL is not None and abs(wL) >= b.B2:
        return f" (the measured |w(L)| = {abs(wL):.3g} m >= B2)"
    return ""


def _zoh_step(zoh: ExactZOH, loop: ClosedLoop, y, h, held, tk, sc, x, tol, guard=None) -> IntegrationOutcome:
    """One exact ZOH step as an :class:`IntegrationOutcome` (a barrier crossing, or the divergence
    guard's limit, located inside the step; the earlier stops the run)."""
    from scipy.optimize import brentq

    def dist(s):
        d0, dL, d = sc.disturbances.at(tk + s, x)
        if not (math.isfinite(d0) and math.isfinite(dL) and np.all(np.isfinite(d))):
            _check_finite(tk + s, {"d0": d0, "dL": dL, "d": d})
        return d0, dL, d

    y1 = zoh.step(y, h, held, dist)
    if not np.all(np.isfinite(y1)):
        raise NonFiniteSignalError(f"the plant state is not finite at t = {tk + h:.6g} s")
    diverged = guard is not None and bool(np.any(guard.margins(y1) <= 0))
    if not diverged and (not loop.constraints or np.all(loop.margins(y1) - tol > 0)):
        return IntegrationOutcome(np.array([0.0, h]), np.array([y, y1]), "ok", None, "completed", 0)

    def locate(margins):
        i = int(np.argmin(margins(y1)))
        try:
            return brentq(lambda s: margins(zoh.step(y, s, held, dist, cache=False))[i], 1e-12 * h, h,
                          xtol=1e-12), i
        except ValueError:
            return h, i
    t_stop, i = (h, -1)
    if loop.constraints and np.any(loop.margins(y1) - tol <= 0):
        t_stop, i = locate(lambda yy: loop.margins(yy) - tol)
    if diverged:
        t_div, _ = locate(guard.margins)
        if i < 0 or t_div < t_stop:
            ys = zoh.step(y, t_div, held, dist, cache=False)
            return IntegrationOutcome(np.array([0.0, t_div]), np.array([y, ys]), DIVERGED,
                                      guard.event(ys, tk + t_div), guard.message(ys, tk + t_div), 0)
    ys = zoh.step(y, t_stop, held, dist, cache=False)
    return IntegrationOutcome(np.array([0.0, t_stop]), np.array([y, ys]), "barrier_violated",
                              {"index": i, "t": t_stop}, "barrier reached", 0)


def simulate_sampled(scenario: Scenario, plant=None, progress=None) -> SimulationResult:
    """Simulate the digital closed loop of ``scenario`` (``scenario.sensors.sample_period > 0``).

    Parameters
    ----------
    scenario : Scenario
        Plant, controller, gains, bounds, disturbances, initial state, horizon, integrator;
        ``sensors`` (sampling period, noise, quantisation, delay, gauges, velocity method),
        ``actuators`` (saturation, rate limits, lags, patches) and ``controller_model`` (mismatch).
    plant : Plant, optional
        A plant to use instead of the scenario's.
    progress : callable, optional
        Called with the time (s) after each sample.

    Returns
    -------
    SimulationResult
        Samples every ``max(Ts, dt_out)`` (a multiple of Ts) with the inputs actually applied
        (``u0_cmd``, ``uL_cmd`` the commands), the controller's estimates as it had them, and the
        sensed readings ``<signal>_meas``; ``meta["saturation"]``: fraction of time at each limit.
    """
    from ..simulate import build_plant, collect

    sensors, actuators = scenario.sensors, scenario.actuators
    if not sensors.sampled:
        raise ValueError("simulate_sampled needs sensors.sample_period > 0")
    t_start = time.perf_counter()
    plant = plant if plant is not None else build_plant(scenario)
    sc, Ts = scenario, sensors.sample_period
    c = model_controller(sc, plant)
    loop = ClosedLoop(plant, sc, controller=c)
    x, L, ns, nq = loop.x, sc.beam.L, loop.ns, loop.nq
    zidx, nz = _state_index(c, ns, nq)
    chain = RequestChain(sensors, L, x, c.measures, Signal)
    raw_sampler = plant.sampler(chain.raw)
    raw_names = tuple(s.name for s in chain.raw)
    rate_sampler = plant.sampler([s for s in c.measures if s.quantity in ("theta_dot", "w_t", "w_xxx_t")])
    act = ActuatorChain(actuators, Ts, L, x, loop.weights)
    accel_noise = NoiseSource({"theta_ddot": dict(sensors.noise_std).get("theta_ddot", 0.0)}, sensors.seed)
    accel_q = dict(sensors.quantisation).get("theta_ddot", 0.0)
    use_accel = c.uses_theta_ddot and sc.theta_ddot == "true"
    use_est = c.uses_theta_ddot and sc.theta_ddot == "estimate"
    has = {k: k in c.inputs for k in ("u0", "uL", "u")}
    Y0 = loop.initial_state()  # checks the constraints at t = 0
    guard = DeflectionGuard(plant, L, sc.solver.divergence_limit)
    guard.check_initial(Y0)
    y = Y0[:ns].copy()
    z_vec = Y0[ns:].copy()
    initial_rates = dict(zip(rate_sampler.names, rate_sampler(y), strict=True))
    n = int(np.floor(sc.t_final / Ts + 1e-9))
    t_grid = np.arange(n + 1) * Ts
    if t_grid[-1] < sc.t_final - 1e-12:
        t_grid = np.append(t_grid, sc.t_final)
    s_set = sc.solver
    tol = s_set.barrier_tol
    monitor = (lambda yy: loop.margins(yy) - tol) if loop.constraints else None
    try:
        zoh = ExactZOH(plant, ns, nq)
    except ValueError:
        zoh = None
    held = (0.0, 0.0, np.zeros(nq))
    keys = ("t", "y", "z", "u0", "uL", "u", "u0_cmd", "uL_cmd", "theta_ddot", "readings")
    rec: dict[str, list] = {k: [] for k in keys}
    status, message, event, nfev = "ok", "completed", None, 0

    def record(t, yv, zv, held, u0c, uLc, a, readings):
        for k, v in zip(keys, (t, yv.copy(), zv.copy(), held[0], held[1], held[2], u0c, uLc, a, readings),
                        strict=True):
            rec[k].append(v)

    last = None
    try:
        for k in range(t_grid.size):
            tk = float(t_grid[k])
            d0, dL, d = sc.disturbances.at(tk, x)
            _check_finite(tk, {"d0": d0, "dL": dL, "d": d})
            truth = dict(zip(raw_names, raw_sampler(y), strict=True))
            values = chain.read(truth, initial_rates)
            s = c.readings(values)
            z = tuple(z_vec[k_ - ns] if isinstance(k_, int) else z_vec[k_.start - ns:k_.stop - ns]
                      for k_ in zidx)
            obs = c.observe(s, z)
            u0c = c.hub_torque(s, obs) if has["u0"] else 0.0
            if use_accel:
                a_true = plant.theta_ddot(plant.rhs(y, held[0] + d0, held[1] + dL, held[2] + d))
                from .quantise import quantise

                a = quantise(accel_noise.add("theta_ddot", a_true), accel_q)
            elif use_est:
                a = c.theta_ddot_estimate(s, obs, u0c)
            else:
                a = 0.0
            uLc = c.tip_force(s, obs, a) if has["uL"] else 0.0
            uc = np.asarray(c.field_force(s, obs, a), dtype=float) if has["u"] else np.zeros(nq)
            named = {f"{n_}_meas": v for n_, v in zip(s._fields, s, strict=False)
                     if n_ not in ("x", "L")}
            if hasattr(obs, "_fields"):
                named.update({f"{n_}_hat": v for n_, v in zip(obs._fields, obs, strict=True)})
            named.update({"theta_ddot": a, "u0": u0c, "uL": uLc, "u": uc})
            try:
                _check_finite(tk, named)
            except NonFiniteSignalError as exc:
                if last is not None:
                    record(tk, y, z_vec, *last[:4], last[4])
                else:
                    record(tk, y, z_vec, held, 0.0, 0.0, 0.0, values)
                raise NonFiniteSignalError(f"{exc}{_why(c, s, sc)}") from None
            held = (act.apply("u0", u0c) if has["u0"] else 0.0, act.apply("uL", uLc) if has["uL"] else 0.0,
                    np.asarray(act.apply("u", uc)) if has["u"] else np.zeros(nq))
            record(tk, y, z_vec, held, u0c, uLc, a, values)
            last = (held, u0c, uLc, a, values)
            if k == t_grid.size - 1:
                break
            h = Ts if k + 1 <= n else float(t_grid[k + 1] - tk)  # one propagator for every full step
            if nz:
                rates = c.rates(s, obs, *held)
                for k_, r in zip(zidx, rates, strict=True):
                    z_vec[(k_ - ns) if isinstance(k_, int) else slice(k_.start - ns, k_.stop - ns)] += h * r

            if zoh is not None:
                out = _zoh_step(zoh, loop, y, h, held, tk, sc, x, tol, guard)
            else:
                def fun(tau, yy, tk=tk, held=held):
                    e0, eL, e = sc.disturbances.at(tk + tau, x)
                    return plant.rhs(yy, held[0] + e0, held[1] + eL, held[2] + e)

                out = integrate(fun, h, y, np.array([h]), method=s_set.method, rtol=s_set.rtol,
                                atol=s_set.atol, dt=s_set.dt, monitor=monitor, nonfinite=NonFiniteSignalError,
                                guard=guard)
            nfev += out.nfev
            y_new = out.Y[-1].copy()
            if out.status != "ok" or not np.all(np.isfinite(y_new)):
                status = out.status if out.status != "ok" else "non_finite"
                t_stop = tk + float(out.t[-1])
                message = {"barrier_violated": f"barrier reached at t = {t_stop:.6g} s"}.get(
                    status, out.message if out.status == "non_finite" else
                    f"the plant state is not finite at t = {t_stop:.6g} s")
                if out.event is not None and status != DIVERGED:
                    event = {"index": out.event["index"], "t": t_stop}
                if status == DIVERGED:  # the step's own clock starts at t_k
                    event, message = guard.event(y_new, t_stop), guard.message(y_new, t_stop)
                if np.all(np.isfinite(y_new)) and t_stop > tk:
                    record(t_stop, y_new, z_vec, held, u0c, uLc, a, values)
                break
            y = y_new
            if progress is not None:
                progress(float(t_grid[k + 1]))
    except NonFiniteSignalError as exc:
        status, message = "non_finite", str(exc)
    wall = time.perf_counter() - t_start
    result = _collect(loop, c, zidx, nz, rec, Ts, s_set.dt_out, collect)
    result.meta["saturation"] = saturation_fractions(
        {k: np.array(rec[k], dtype=float) for k in ("u0", "uL", "u") if has[k]}, dict(actuators.saturation))
    violation = None
    if status == "barrier_violated" and event is not None:
        i = event["index"]
        marg = loop.margins(np.asarray(rec["y"][-1]))[i]
        con = loop.constraints[i]
        violation = {"t": event["t"], "bound": con.name, "relative_margin": float(marg),
                     "margin": float(marg * con.bound) if con.bound is not None else
                     float(result.signals[con.margin_signal][-1])}
        if con.nodes_signal is not None:
            violation["x"] = float(loop.x[int(np.argmin(result.signals[con.nodes_signal][-1]))])
    units = dict(c.signal_units)
    units.update({f"{m.name}_meas": m.unit for m in c.measures})
    units.update({"u0_cmd": "N m", "uL_cmd": "N"})
    result.meta.update({
        "status": status, "message": message, "violation": violation, "scenario": sc.to_dict(),
        "version": __version__, "plant": sc.plant, "controller": sc.controller, "inputs": list(c.inputs),
        "paper_figures": bool(c.paper_figures), "n_modes": sc.n_modes if sc.plant == "modal" else None,
        "n_nodes": int(nq), "wall_time_s": wall, "nfev": int(nfev), "signal_units": units,
        "sensors": sensors.to_dict(), "actuators": actuators.to_dict(),
        "controller_model": sc.model_beam.to_dict(),
        "model_mismatch": relative_mismatch(sc.beam, sc.model_beam),
        "n_samples": len(rec["t"]),
        "divergence": event if status == DIVERGED else None,
    })
    return result


def _stack(values: list, scalar: bool) -> np.ndarray:
    a = np.array(values, dtype=float)
    return a[:, None] if scalar else a


def _collect(loop: ClosedLoop, c, zidx: tuple, nz: int, rec: dict, Ts: float, dt_out: float,
             collect) -> SimulationResult:
    """Named signals on the output grid: the plant's from its states (as the continuous loop's), the
    inputs as applied, the estimates as the controller had them (from the sensed readings)."""
    nt = len(rec["t"])
    stride = max(1, int(round(dt_out / Ts)))
    idx = np.arange(0, nt, stride)
    if nt and idx[-1] != nt - 1:
        idx = np.append(idx, nt - 1)
    t = np.array(rec["t"], dtype=float)[idx]
    Y = np.hstack([np.array(rec["y"])[idx], np.array(rec["z"]).reshape(nt, nz)[idx]])
    res = collect(loop, t, Y)
    sig = res.signals
    for k in ("u0", "uL"):
        if k in c.inputs:
            sig[k] = np.array(rec[k], dtype=float)[idx]
    sig["u0_cmd"] = np.array(rec["u0_cmd"], dtype=float)[idx]
    sig["uL_cmd"] = np.array(rec["uL_cmd"], dtype=float)[idx]
    if "u" in c.inputs:
        sig["u"] = np.array(rec["u"], dtype=float)[idx]
        sig["u_max"] = np.abs(sig["u"]).max(axis=1)
    sig["theta_ddot"] = np.array(rec["theta_ddot"], dtype=float)[idx]
    # the sensed readings, batched as the controller's methods accept them
    cols = []
    for j, m in enumerate(c.measures):
        col = _stack([rec["readings"][i][j] for i in idx], not m.is_field)
        cols.append(col)
        sig[f"{m.name}_meas"] = col[:, 0] if not m.is_field else col
    s_b = c.readings(tuple(cols))
    z_b = tuple(Y[:, k][:, None] if isinstance(k, int) else Y[:, k] for k in zidx)
    obs = c.observe(s_b, z_b)
    digital = c.result_signals(dict(sig), s_b, z_b, obs)
    for k, v in digital.items():  # the estimates as the controller had them; plant margins stay true
        if k.endswith(("_hat", "_tilde")):
            sig[k] = v
    return res
