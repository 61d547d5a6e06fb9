"""``simulate_fast(scenario)``: the closed loop on the compiled path, same result as the numpy path.

The plant, the closed loop, the initial state and the result collection are the numpy
objects of :mod:`flexmodal.simulate` (so results are built, named and checked exactly as
there); only the time integration runs compiled (:mod:`flexmodal.fast.stepper` on the
kernels of :mod:`flexmodal.fast.kernels`).

Integrators: ``DOP853`` and ``rk4`` run compiled.  ``LSODA`` (the default, a Fortran
multistep code that cannot be reproduced here) is replaced by DOP853 at the same
tolerances, and the result's ``meta["fast"]["method"]`` says so.  Other methods, plants
that are not linear, controllers without generated kernels, and a missing numba fall back
to the numpy path with a one-line notice on stderr.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from ..closedloop import ClosedLoop, Evaluation, NonFiniteSignalError
from ..integrate import IntegrationOutcome
from ..results import SimulationResult
from ..scenario import Scenario
from ..simulate import build_plant, collect, finish, sample_times
from .blocks import BlockCollector

__all__ = ["simulate_fast", "fast_path_available", "one_blas_thread", "FAST_METHODS"]

#: Requested method -> compiled method.
FAST_METHODS = {"DOP853": "DOP853", "LSODA": "DOP853", "rk4": "rk4"}


def fast_path_available() -> str | None:
    """None if numba imports, else the reason (text)."""
    try:
        import numba  # noqa: F401
    except ImportError as exc:
        return f"numba is not installed ({exc.__class__.__name__})"
    return None


def _notice(reason: str) -> None:
    print(f"flexmodal: fast path not used ({reason}); running the numpy path", file=sys.stderr)


def _fallback(reason: str, scenario: Scenario, plant, progress) -> SimulationResult:
    from ..simulate import simulate

    _notice(reason)
    result = simulate(scenario, plant=plant, progress=progress)
    result.meta["backend"] = "numpy"
    result.meta["fast_fallback"] = reason
    return result


def simulate_fast(scenario: Scenario, plant=None, progress=None) -> SimulationResult:
    """Simulate ``scenario`` on the compiled path (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
    plant : Plant, optional
        A plant instead of :func:`flexmodal.simulate.build_plant`.
    progress : callable, optional
        Called with the time reached, s: 0 at the start, between the compiled calls of a long DOP853
        run (:data:`flexmodal.fast.stepper.INTERRUPT_EVALS` evaluations each) and at the end.

    Returns
    -------
    SimulationResult
        As :func:`flexmodal.simulate.simulate`; ``meta["backend"]`` is ``"fast"`` (or ``"numpy"``
        after a fallback) and ``meta["fast"]`` records the compiled method.

    Raises
    ------
    flexmodal.closedloop.BarrierViolationError
        If the initial condition violates a bound.
    flexmodal.closedloop.NonFiniteSignalError
        If the very first evaluations are not finite (as the numpy path, whose solvers make
        them before their loop).
    """
    reason = fast_path_available()
    if reason is None and scenario.solver.method not in FAST_METHODS:
        reason = f"no compiled {scenario.solver.method} stepper (compiled: DOP853, rk4; LSODA runs as DOP853)"
    if reason is not None:
        return _fallback(reason, scenario, plant, progress)
    from .model import Unsupported, build_model

    with one_blas_thread():
        t_start = time.perf_counter()
        loop = ClosedLoop(plant if plant is not None else build_plant(scenario), scenario)
        try:
            model = build_model(loop)
        except Unsupported as exc:
            reason = str(exc)
        else:
            return _run(scenario, loop, model, t_start, progress)
    # outside the BLAS limit, with the caller's plant or none: the numpy path exactly as it runs alone
    return _fallback(reason, scenario, plant, progress)


def one_blas_thread():
    """A context running its block with every loaded OpenBLAS at one thread (then restored).

    The plant build and the signal collection call BLAS on matrices of a few hundred entries, where
    OpenBLAS's second thread only waits: on the 2-core machine, with other processes busy, it cost
    up to ~75 ms of CPU time per paper run (a 9 x 9 ``inv`` 12 ms instead of ~0.1 ms) and slowed the
    compiled loop running beside it.  Only the fast path is limited: the numpy path's arithmetic (BLAS
    blocking and so its rounding) stays as it is.  The limit is :func:`flexmodal.blas_threads.blas_threads`,
    the one the sweep workers use (Linux; elsewhere a no-op).
    """
    import scipy.linalg  # noqa: F401  (scipy's own OpenBLAS is loaded before the scan)

    from ..blas_threads import blas_threads

    return blas_threads(1, refresh=False)  # numpy's and scipy's are loaded by now


def _run(scenario: Scenario, loop: ClosedLoop, M, t_start: float, progress) -> SimulationResult:
    """Integrate on the compiled path and collect the result (see :func:`simulate_fast`)."""
    from . import kernels, stepper
    from .model import DIST_CALLBACK

    Y0 = loop.initial_state()
    s = scenario.solver
    if scenario.plant == "modal" and s.method == "rk4":
        from ..rk4_limit import check_rk4_step  # as the numpy path (the FD plant checks its own)

        check_rk4_step(loop, s.dt)
    t_eval = sample_times(scenario.t_final, s.dt_out)
    out_t = np.empty(t_eval.size + 2)
    out_Y = np.empty((t_eval.size + 2, Y0.size))
    st = np.zeros(stepper.ST_SIZE, dtype=np.int64)
    ff = np.zeros(2)
    fail_y = np.zeros(Y0.size)
    method = FAST_METHODS[s.method]
    if M.dist_kind == DIST_CALLBACK:
        kernels.set_callback(scenario.disturbances)
    run = _RunSamples(loop, M, out_t, out_Y)
    samples = run.arrays
    if progress is not None:
        progress(0.0)
    try:  # per method: the compiled integration, then the compiled signals at its samples
        if method == "rk4":
            stepper.rk4(M.iv, M.fv, Y0, float(scenario.t_final), float(s.dt), t_eval, out_t, out_Y, st, ff,
                        fail_y, *samples)
        else:
            run.followed = stepper.dop853(M.iv, M.fv, Y0, float(scenario.t_final), t_eval, float(s.rtol),
                                         float(s.atol), *stepper.DOP853_TABLES, out_t, out_Y, st, ff, fail_y,
                                         *samples, after=run.sampled, tail=run, progress=progress)
    finally:
        kernels.set_callback(None)
    out = _outcome(loop, st, ff, fail_y, out_t, out_Y)
    wall = time.perf_counter() - t_start
    if progress is not None:
        progress(float(out.t[-1]))
    n = out.t.size
    result = finish(loop, out, wall, _CompiledSamples(loop, M, out.t, tuple(a[:n] for a in samples)),
                    run.deflection_max(n), run.signals(n))
    result.meta["backend"] = "fast"
    result.meta["fast"] = {"method": method, "requested_method": s.method,
                           "disturbances": ("paper", "constant", "python callback")[M.dist_kind]}
    return result


def _nonfinite_message(loop: ClosedLoop, t: float, y: np.ndarray) -> str:
    """The numpy closed loop names the signal at the failing evaluation (same message as that path)."""
    try:
        loop.rhs(t, y)
    except NonFiniteSignalError as exc:
        return str(exc)
    return f"the state derivative is not finite at t = {t:.6g} s"


def _outcome(loop: ClosedLoop, st, ff, fail_y, out_t, out_Y) -> IntegrationOutcome:
    from . import stepper

    n, code, index, nfev = (int(v) for v in st[:4])
    status, event, message = "ok", None, "completed"
    if code == stepper.NON_FINITE_AT_START:
        raise NonFiniteSignalError(_nonfinite_message(loop, float(ff[1]), fail_y))
    if code == stepper.BARRIER:
        status, event = "barrier_violated", {"index": index, "t": float(ff[0])}
        message = f"barrier reached at t = {ff[0]:.6g} s"
    elif code == stepper.NON_FINITE:
        status, message = "non_finite", _nonfinite_message(loop, float(ff[1]), fail_y)
    elif code == stepper.FAILED:
        status, message = "non_finite", f"integrator failed at t = {ff[1]:.6g} s"
    elif code == stepper.INTERRUPTED:  # Ctrl-C: as the numpy path, the samples so far
        if n == 0:  # (before the first sample: nothing to keep)
            raise KeyboardInterrupt
        status, message = "interrupted", f"interrupted at t = {out_t[n - 1]:.6g} s"
    # views of the run's own sample arrays (allocated per run, two rows longer): no 2 x 3.7 MB copy at N = 32
    return IntegrationOutcome(out_t[:n], out_Y[:n], status, event, message, nfev)


def _deflection_max(loop: ClosedLoop, model, meas: np.ndarray) -> np.ndarray | None:
    """Largest |w| (m) at the nodes and the tip per sample, from the sampler's sensor rows (the
    divergence guard's points when the loop's nodes are the plant's), else None (the guard then
    computes them).  The same deflections as the guard's own product, summed in another order."""
    if not _guard_points_are_nodes(loop):
        return None
    return _node_tip_max(model, meas)


def _guard_points_are_nodes(loop: ClosedLoop) -> bool:
    """Whether the loop's nodes are the plant's (the divergence guard's points, with the tip)."""
    return bool(np.array_equal(loop.x, loop.plant.x_nodes))


def _node_tip_max(model, meas: np.ndarray) -> np.ndarray:
    """Largest |w| (m) over the nodes and the tip of each sensor row (NaN only if all are NaN)."""
    nq = model.nq
    return np.fmax(np.fmax.reduce(np.abs(meas[:, 1:1 + nq]), axis=1), np.abs(meas[:, 1 + 2 * nq]))


class _RunSamples:
    """The sample arrays of one run (:func:`_sample_arrays`) and what is derived from them.

    On the followed DOP853 path (``followed``: :class:`flexmodal.fast.stepper.SampleFollower`) the
    follower thread calls :meth:`sampled` after each batch of samples it has evaluated: the batch's
    deflection maxima (the divergence guard's) and the whole blocks of result signals
    (:class:`~flexmodal.fast.blocks.BlockCollector`) are computed there, while the integration goes
    on.  When it has ended, the calling thread evaluates the rows of the last, partial block the
    follower has not begun (:meth:`start`, :meth:`run`) and collects that block, while the follower
    finishes the whole blocks.  Otherwise both are computed at the end, as before.
    """

    def __init__(self, loop: ClosedLoop, model, out_t: np.ndarray, out_Y: np.ndarray) -> None:
        self.loop, self.model, self.out_t, self.out_Y = loop, model, out_t, out_Y
        self.arrays = _sample_arrays(model, out_t.size)
        self.followed = False
        self._guard_rows = _guard_points_are_nodes(loop)  # once: the follower reuses it per batch
        self._w_max = np.empty(out_t.size)
        self.blocks = BlockCollector(self._rows, out_t.size)

    def sampled(self, a: int, b: int) -> None:
        """Rows a..b-1 have their laws' signals (called by the follower thread)."""
        if self._guard_rows:
            self._w_max[a:b] = _node_tip_max(self.model, self.arrays[0][a:b])
        self.blocks.sampled(b)

    def start(self, n: int) -> int:
        """The first row of the last, partial block of ``n`` samples (the calling thread's rows)."""
        return self.blocks.partial_start(n)

    def run(self, a: int, n: int) -> None:
        """In the calling thread, once all ``n`` samples have their signals (rows ``a..n-1`` had
        theirs there): their deflection maxima and the last, partial block."""
        if self._guard_rows and n > a:
            self._w_max[a:n] = _node_tip_max(self.model, self.arrays[0][a:n])
        self.blocks.tail(n)

    def deflection_max(self, n: int) -> np.ndarray | None:
        """Largest |w| at the nodes and the tip of the first ``n`` samples (:func:`_deflection_max`)."""
        if not self.followed:
            return _deflection_max(self.loop, self.model, self.arrays[0][:n])
        return self._w_max[:n] if self._guard_rows else None

    def signals(self, n: int) -> dict[str, np.ndarray] | None:
        """The result signals of the first ``n`` samples if collected in blocks, else None."""
        return self.blocks.signals(n) if self.followed else None

    def _rows(self, a: int, b: int) -> dict[str, np.ndarray]:
        """:func:`flexmodal.simulate.collect` of samples a..b-1 (their laws' signals computed)."""
        t = self.out_t[a:b]
        sampled = _CompiledSamples(self.loop, self.model, t, tuple(x[a:b] for x in self.arrays))
        return collect(sampled, t, self.out_Y[a:b]).signals


def _sample_arrays(model, n: int) -> tuple[np.ndarray, ...]:
    """Arrays for the laws' signals at up to ``n`` samples: (sensors, scalars and V3, u, d_hat, d)."""
    from .kernels import SV_V3

    nq = model.nq
    return (np.empty((n, 6 + 3 * nq)), np.empty((n, SV_V3 + 1)), np.empty((n, nq)), np.empty((n, nq)),
            np.empty((n, nq)))


class _CompiledSamples:
    """The closed loop as :func:`flexmodal.simulate.collect` reads it, with ``evaluate_many`` compiled.

    The laws' signals at the samples come from :func:`flexmodal.fast.kernels.sample_signals` (the
    same kernels as the integration, run by the stepper at the end of its run: ``t`` and
    ``signals``) instead of the numpy laws; everything else is the loop's.
    """

    def __init__(self, loop: ClosedLoop, model, t=None, signals=None) -> None:
        self.loop, self.model = loop, model
        self._t, self._signals = t, signals
        self.scenario, self.plant, self.controller = loop.scenario, loop.plant, loop.controller
        self.x, self.weights, self.ns, self.nq = loop.x, loop.weights, loop.ns, loop.nq
        self.state_index = loop.state_index

    def evaluate_many(self, t: np.ndarray, Y: np.ndarray) -> Evaluation:
        """:meth:`ClosedLoop.evaluate_many` from the kernels (the paper controller's readings, estimates)."""
        from ..controllers.paper import Estimates
        from ..measurements import Measurements
        from . import kernels
        from .kernels import sample_signals
        from .model import DIST_CALLBACK

        M = self.model
        nq = M.nq
        if self._t is not None and t is self._t:  # the samples of the run: computed by its stepper
            meas, sv, u, dh, d = self._signals
        else:
            meas, sv, u, dh, d = _sample_arrays(M, t.size)
            tt, YY = np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(Y, dtype=float)
            if M.dist_kind == DIST_CALLBACK:
                kernels.set_callback(self.scenario.disturbances)
            try:
                sample_signals(tt, YY, M.iv, M.fv, meas, sv, u, dh, d)
            finally:
                kernels.set_callback(None)
        col = [meas[:, [k]] for k in (0, 4 + 2 * nq)] + [sv[:, [k]] for k in range(7)]
        theta, theta_dot, u0, uL, d0, dL, d0h, dLh, a = col
        w_L, w_xx_0, w_xxx_L, w_t_L = (meas[:, [k]] for k in (1 + 2 * nq, 2 + 2 * nq, 3 + 2 * nq, 5 + 3 * nq))
        m = Measurements(theta, theta_dot, self.x, meas[:, 1:1 + nq], meas[:, 5 + 2 * nq:5 + 3 * nq],
                         meas[:, 1 + nq:1 + 2 * nq], w_L, w_t_L, w_xx_0, w_xxx_L, self.scenario.beam.L)
        V3 = {"V3": sv[:, kernels.SV_V3]}  # the field part of the Lyapunov function, from the sampler
        return Evaluation(m, Estimates(d0h, dLh, dh), u0, uL, u, d0, dL, d, a, None, V3)
