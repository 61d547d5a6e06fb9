"""The benchmark cases of ``flexmodal bench``: what is timed, how often, against which target.

Every case is a :class:`Case`: a function that performs *one* timed repeat and returns a
dict with at least ``wall_time_s`` (plus extras such as ``nfev`` or the errors), the number
of repeats in the full and the ``--quick`` run, and the :class:`Limit` objects of its target.

Errors of a simulation are the maxima over the 2001 output samples (0..20 s every 10 ms) of
``|theta - theta_ref|`` (rad) and ``|w(L) - w_ref(L)|`` (m) against :data:`REFERENCE`, the
modal plant with N = 64 at rtol 1e-10, atol 1e-12 (DOP853), computed once per run.

Case names
----------
``modal-N<N>[-rtol<r>]``
    The paper scenario (section 5, 20 s) on the N-mode Galerkin plant; the suffix names a
    non-default tolerance (``atol = rtol / 100``).
``fd-paper``
    The finite-difference plant in the paper's setting: dx = 0.1 m, dt = 1e-4 s, classical RK4.
``fd-refined``
    dx = 0.025 m with the default adaptive solver (LSODA, rtol 1e-8, atol 1e-10).
``verify``, ``modes-100``, ``assembly-N50``, ``rss-paper``
    The symbolic checker, 100 modes with derivatives, Galerkin assembly, peak memory.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .machine import REPO_ROOT
from .stats import time_call

__all__ = [
    "Case",
    "Context",
    "Limit",
    "SkipCase",
    "REFERENCE",
    "all_cases",
    "case_name",
    "errors_vs_reference",
    "quick_case_names",
    "select_cases",
]

#: The converged reference every simulation error is measured against.
REFERENCE: dict[str, Any] = {"plant": "modal", "n_modes": 64, "method": "DOP853", "rtol": 1e-10,
                             "atol": 1e-12, "scenario": "paper", "t_final": 20.0, "dt_out": 0.01}

#: Comparison operators of a :class:`Limit`.
_OPS: dict[str, Callable[[float, float], bool]] = {"<=": lambda v, lim: v <= lim,
                                                   ">=": lambda v, lim: v >= lim,
                                                   "<": lambda v, lim: v < lim}


class SkipCase(Exception):  # noqa: N818 (a signal, not an error)
    """Raised by a case that cannot run here; the message is the reason shown in the report."""


@dataclass(frozen=True)
class Limit:
    """One condition of a target: ``record[quantity] <op> limit``.

    Parameters
    ----------
    quantity : str
        Key of the case record, e.g. ``"wall_time_s_median"`` or ``"theta_error"``.
    op : str
        ``"<="``, ``">="`` or ``"<"``.
    limit : float
        The bound, in the unit of the quantity.
    """

    quantity: str
    op: str
    limit: float

    def __post_init__(self) -> None:
        if self.op not in _OPS:
            raise ValueError(f"op must be one of {', '.join(_OPS)}, got {self.op!r}")

    def check(self, record: dict[str, Any]) -> dict[str, Any]:
        """Evaluate on a case record: ``{"quantity", "op", "limit", "value", "ok"}`` (ok None if missing)."""
        value = record.get(self.quantity)
        ok = None if value is None else bool(_OPS[self.op](float(value), self.limit))
        return {"quantity": self.quantity, "op": self.op, "limit": self.limit, "value": value, "ok": ok}


@dataclass
class Context:
    """State shared by the cases of one run: the reference solution, computed at most once.

    Parameters
    ----------
    reference_settings : dict
        How to compute the reference (default :data:`REFERENCE`).
    t_final : float
        Horizon of every simulation case, s.
    """

    reference_settings: dict[str, Any] = field(default_factory=lambda: dict(REFERENCE))
    t_final: float = 20.0
    _reference: Any = field(default=None, init=False, repr=False)
    #: theta(t) of the last repeat of simulation cases that keep it (by case name), for comparisons.
    trajectories: dict[str, Any] = field(default_factory=dict, init=False, repr=False)
    #: numba cache folder written by ``compile-first`` and read by ``compile-cached``.
    numba_cache_dir: str | None = field(default=None, init=False)
    reference_record: dict[str, Any] | None = field(default=None, init=False)

    def reference(self):
        """The reference :class:`flexmodal.results.SimulationResult` (computed on first use)."""
        if self._reference is None:
            from flexmodal.modes import clamped_modes
            from flexmodal.scenario import SolverSettings, paper_scenario
            from flexmodal.simulate import simulate

            s = self.reference_settings
            sc = paper_scenario(n_modes=s["n_modes"], t_final=self.t_final,
                                solver=SolverSettings(method=s["method"], rtol=s["rtol"], atol=s["atol"]))
            clamped_modes.cache_clear()
            wall, result = time_call(lambda: simulate(sc))
            if result.status != "ok":
                raise RuntimeError(f"the reference run did not complete: {result.meta['message']}")
            self._reference = result
            self.reference_record = {
                "case": f"reference-modal-N{s['n_modes']}-rtol{s['rtol']:g}", "role": "reference",
                **s, "t_final": self.t_final, "wall_time_s_min": wall, "wall_time_s_median": wall,
                "repeats": 1, "nfev": int(result.meta["nfev"]),
                "provenance": "computed in this run",
            }
        return self._reference


@dataclass(frozen=True)
class Case:
    """One benchmark case.

    Parameters
    ----------
    name : str
        Case name in the report (``modal-N8``, ``fd-paper``, ...).
    run : callable
        ``run(context) -> dict``: performs one timed repeat; the dict has ``wall_time_s`` and
        any extras (the runner keeps the extras of the last repeat and the median of every
        other ``*_time_s`` entry).  Raises :class:`SkipCase` if the case cannot run here.
    repeats : int
        Repeats in the full run.
    quick_repeats : int
        Repeats under ``--quick`` (0: not in the quick run).
    description : str
        What is measured, one line.
    target : str or None
        The target in words.
    limits : tuple of Limit
        The target's conditions (all must hold).
    compare_to : str or None
        Name of a case whose wall time and errors are compared with this one's
        (adds ``speedup_vs_<name>``, ``theta_error_ratio_vs_<name>`` and
        ``w_tip_error_ratio_vs_<name>``, with ``-`` in the name written ``_``).
    needs_reference : bool
        Whether ``run`` uses ``context.reference()``.
    """

    name: str
    run: Callable[[Context], dict[str, Any]]
    repeats: int
    quick_repeats: int
    description: str
    target: str | None = None
    limits: tuple[Limit, ...] = ()
    compare_to: str | None = None
    needs_reference: bool = False

    def repeats_for(self, quick: bool) -> int:
        """Number of repeats in a quick or full run."""
        return self.quick_repeats if quick else self.repeats


def case_name(plant: str, *, n_modes: int | None = None, rtol: float | None = None,
              label: str | None = None) -> str:
    """Name of a simulation case: ``modal-N8``, ``modal-N8-rtol1e-06`` -> ``modal-N8-rtol1e-6``, ``fd-paper``.

    Parameters
    ----------
    plant : str
        ``"modal"`` or ``"fd"``.
    n_modes : int, optional
        Number of modes (modal plant; required there).
    rtol : float, optional
        A non-default relative tolerance, appended as ``-rtol<r>`` (exponent without padding).
    label : str, optional
        A setting label instead of N (FD plant: ``"paper"``, ``"refined"``).

    Returns
    -------
    str
    """
    if plant == "modal":
        if n_modes is None:
            raise ValueError("a modal case needs n_modes")
        name = f"modal-N{int(n_modes)}"
    elif plant == "fd":
        if label is None:
            raise ValueError("an FD case needs a label such as 'paper'")
        name = "fd"
    else:
        raise ValueError(f"plant must be 'modal' or 'fd', got {plant!r}")
    if label is not None:
        name += f"-{label}"
    if rtol is not None:
        mant, _, exp = f"{rtol:.0e}".partition("e")
        name += f"-rtol{mant}e{int(exp)}"
    return name


# ---- simulation cases ------------------------------------------------------------------------
def errors_vs_reference(result, ref) -> dict[str, Any]:
    """theta and w(L) errors (max over the samples) against the reference; None if the run stopped."""
    if result.status != "ok" or result["t"].shape != ref["t"].shape:
        return {"theta_error": None, "w_tip_error": None, "status": result.status}
    return {"theta_error": float(np.abs(result["theta"] - ref["theta"]).max()),
            "w_tip_error": float(np.abs(result["w_tip"] - ref["w_tip"]).max()),
            "status": result.status}


def simulation_run(make_scenario: Callable[[float], Any], backend: str = "numpy", keep: str | None = None,
                   against: str | None = None) -> Callable[[Context], dict[str, Any]]:
    """A case function timing one whole :func:`flexmodal.simulate.simulate` call.

    Parameters
    ----------
    make_scenario : callable
        ``make_scenario(t_final) -> Scenario``.
    backend : str
        ``"numpy"`` or ``"fast"`` (:mod:`flexmodal.fast`; compiled or loaded from numba's cache by an
        untimed warm-up run of 10 ms of the same scenario first: compile times are their own cases).
    keep : str, optional
        Keep theta(t) in ``context.trajectories[keep]``.
    against : str, optional
        Add ``theta_max_diff_vs_<against>`` (rad): max |theta - theta of that kept run| over the samples.

    Returns
    -------
    callable
        ``run(context) -> {"wall_time_s", "cpu_time_s", "integration_time_s", "nfev", "theta_error",
        "w_tip_error", "status", ...}``.  The modes cache is cleared first so every repeat pays for the
        modes.  ``cpu_time_s`` (process CPU time) is the better measure on a machine shared with other
        jobs, where wall time includes the time the process waits for a core.
    """
    def run(ctx: Context) -> dict[str, Any]:
        from flexmodal.modes import clamped_modes
        from flexmodal.simulate import simulate

        ref = ctx.reference()
        sc = make_scenario(ctx.t_final)
        if backend == "fast":
            if importlib.util.find_spec("numba") is None:
                raise SkipCase("numba is not installed (pip install flexmodal[fast])")
            simulate(replace(sc, t_final=0.01), backend="fast")
        clamped_modes.cache_clear()
        cpu0 = time.process_time()
        wall, result = time_call(lambda: simulate(sc, backend=backend))
        cpu = time.process_time() - cpu0
        out = {"wall_time_s": wall, "cpu_time_s": cpu,
               "integration_time_s": float(result.meta["wall_time_s"]),
               "nfev": int(result.meta["nfev"]), "backend": result.meta.get("backend", "numpy"),
               "method": result.meta.get("fast", {}).get("method", sc.solver.method),
               **errors_vs_reference(result, ref)}
        if keep is not None:
            ctx.trajectories[keep] = result["theta"]
        if against is not None and against in ctx.trajectories:
            other = ctx.trajectories[against]
            if other.shape == result["theta"].shape:
                out[f"theta_max_diff_vs_{against.replace('-', '_')}"] = float(
                    np.abs(result["theta"] - other).max())
        return out

    return run


def _modal_scenario(n: int, rtol: float | None, method: str = "LSODA") -> Callable[[float], Any]:
    def make(t_final: float):
        from flexmodal.scenario import SolverSettings, paper_scenario

        solver = (SolverSettings(method=method) if rtol is None
                  else SolverSettings(method=method, rtol=rtol, atol=rtol * 1e-2))
        return paper_scenario(n_modes=n, t_final=t_final, solver=solver)

    return make


def _fd_scenario(dx: float, **solver: Any) -> Callable[[float], Any]:
    def make(t_final: float):
        from flexmodal.scenario import SolverSettings, paper_scenario

        return paper_scenario(plant="fd", dx=dx, t_final=t_final, solver=SolverSettings(**solver))

    return make


# ---- other cases -----------------------------------------------------------------------------
def _subprocess_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO_ROOT), *filter(None, [env.get("PYTHONPATH")])])
    return env


def verify_run(ctx: Context) -> dict[str, Any]:
    """Time ``python -m flexmodal verify --json`` in a subprocess (skipped if the command is missing)."""
    if importlib.util.find_spec("flexmodal.cli.verify") is None:
        raise SkipCase("'flexmodal verify' is not in this tree (flexmodal/cli/verify.py missing; "
                       "it is being built on another branch)")
    cmd = [sys.executable, "-m", "flexmodal", "verify", "--json"]
    wall, proc = time_call(lambda: subprocess.run(cmd, cwd=REPO_ROOT, env=_subprocess_env(),
                                                  capture_output=True, text=True, check=False))
    out: dict[str, Any] = {"wall_time_s": wall, "exit_code": proc.returncode}
    if proc.returncode != 0:
        out["stderr_tail"] = proc.stderr.strip().splitlines()[-3:]
    return out


def modes_run(ctx: Context, n_modes: int = 100, n_points: int = 200) -> dict[str, Any]:
    """Time ``clamped_modes(PAPER_BEAM, n_modes)`` plus ``all_shapes`` on ``n_points`` points (cold cache)."""
    from flexmodal.modes import clamped_modes
    from flexmodal.params import PAPER_BEAM

    x = np.linspace(0.0, PAPER_BEAM.L, n_points)
    clamped_modes.cache_clear()

    def work() -> np.ndarray:
        return clamped_modes(PAPER_BEAM, n_modes).all_shapes(x)

    wall, shapes = time_call(work)
    if not np.all(np.isfinite(shapes)):
        raise RuntimeError("non-finite mode shapes")
    return {"wall_time_s": wall, "n_modes": n_modes, "n_points": n_points}


def assembly_run(ctx: Context, n_modes: int = 50) -> dict[str, Any]:
    """Time ``galerkin_plant(PAPER_BEAM, n_modes)`` and its M, K, B and sensor matrices (cold cache)."""
    from flexmodal.measurements import PAPER_SIGNALS
    from flexmodal.modes import clamped_modes
    from flexmodal.params import PAPER_BEAM
    from flexmodal.plant import galerkin_plant

    clamped_modes.cache_clear()

    def work():  # the sensor matrix: the paper readings' compiled sampler (Plant protocol)
        p = galerkin_plant(PAPER_BEAM, n_modes)
        return p, (p.mass_matrix, p.stiffness_matrix, p.input_matrix, p.sampler(PAPER_SIGNALS))

    wall, (plant, _) = time_call(work)
    return {"wall_time_s": wall, "n_modes": n_modes, "n_nodes": int(plant.rule.n)}


#: Child process of the memory case: runs the paper scenario, prints peak RSS as JSON.
RSS_SCRIPT = """
import json, resource, sys
def hwm():
    for line in open('/proc/self/status'):
        if line.startswith('VmHWM:'):
            return int(line.split()[1])
    return None
from flexmodal.heap import keep_freed_memory
from flexmodal.scenario import paper_scenario
from flexmodal.simulate import simulate
keep_freed_memory()  # as the command line does (the policy keeps freed memory: the worst case here)
after_import = hwm()
result = simulate(paper_scenario(t_final=float(sys.argv[1])))
print(json.dumps({"ru_maxrss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
                  "vmhwm_kb": hwm(), "import_kb": after_import, "status": result.status}))
"""


def rss_run(ctx: Context) -> dict[str, Any]:
    """Peak resident memory of a fresh interpreter that imports flexmodal and runs the paper scenario."""
    cmd = [sys.executable, "-c", RSS_SCRIPT, repr(ctx.t_final)]
    wall, proc = time_call(lambda: subprocess.run(cmd, cwd=REPO_ROOT, env=_subprocess_env(),
                                                  capture_output=True, text=True, check=False))
    if proc.returncode != 0:
        raise RuntimeError(f"memory probe failed: {proc.stderr.strip().splitlines()[-1:]}")
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    # VmHWM (KiB) is the child's own peak; ru_maxrss of a forked child can include the parent's
    # pages at fork time (observed: 145 MB "after import" against a 94 MB VmHWM), so it is a fallback.
    peak_kb = data["vmhwm_kb"] or data["ru_maxrss_kb"]
    out = {"wall_time_s": wall, "peak_rss_mb": peak_kb / 1024.0, "status": data["status"]}
    if data["import_kb"] is not None:
        out["import_rss_mb"] = data["import_kb"] / 1024.0
    return out


def _clamped_tip_force_model(n_modes: int):
    """The clamped-hub N-mode model from tip force (N) to w(L) (m) as a ``control.StateSpace``.

    ``plant_ss(..., hub="clamped")`` where this tree has it (issue 15); otherwise built here from the
    clamped tip-mass modes (mass-normalised with the tip: ``q'' + diag(omega^2) q = phi(L) F``,
    ``w(L) = phi(L) . q``), the same model.
    """
    import inspect

    import control

    from flexmodal.export import plant_ss
    from flexmodal.modes import clamped_modes
    from flexmodal.params import PAPER_BEAM

    if "hub" in inspect.signature(plant_ss).parameters:
        sys_ = plant_ss(PAPER_BEAM, n_modes, hub="clamped")
        sub = sys_[sys_.output_labels.index("w_tip"), sys_.input_labels.index("uL")]
        return sub, "plant_ss(hub='clamped')"
    modes = clamped_modes(PAPER_BEAM, n_modes)
    phi_L = modes.shapes(PAPER_BEAM.L)[:, 0]
    n = n_modes
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.diag(modes.omega**2)
    B = np.concatenate([np.zeros(n), phi_L])[:, None]
    C = np.concatenate([phi_L, np.zeros(n)])[None, :]
    return control.ss(A, B, C, np.zeros((1, 1))), "hand-built from clamped_modes (no hub= in plant_ss here)"


def openloop_run(n_modes: int) -> Callable[[Context], dict[str, Any]]:
    """The PyInduct comparison problem: tip-mass cantilever, tip force sin(3 t), 10 s, through
    python-control's ``forced_response`` (exact for an LTI model with a piecewise-linear input).

    Timed after imports: the model (modes cache cleared) and the response on 1001 samples.
    """
    def run(ctx: Context) -> dict[str, Any]:
        import control

        from flexmodal.modes import clamped_modes

        T = np.linspace(0.0, 10.0, 1001)
        U = np.sin(3.0 * T)
        clamped_modes.cache_clear()

        def work():
            model, how = _clamped_tip_force_model(n_modes)
            return control.forced_response(model, T, U), how

        wall, (resp, how) = time_call(work)
        y = np.asarray(resp.outputs).ravel()
        if not np.all(np.isfinite(y)):
            raise RuntimeError("non-finite open-loop response")
        return {"wall_time_s": wall, "n_modes": n_modes, "w_tip_peak_m": float(np.abs(y).max()), "model": how}

    return run


#: Child process of the compile cases: import, then first and second call of each compiled stepper.
COMPILE_SCRIPT = """
import json, time
t0 = time.perf_counter()
from flexmodal.fast.api import simulate_fast
from flexmodal.scenario import SolverSettings, paper_scenario
import numba
t_import = time.perf_counter() - t0
out = {"import_s": t_import, "numba": numba.__version__}
for key, sc in (("dop853", paper_scenario(n_modes=4, t_final=0.01, solver=SolverSettings(method="DOP853"))),
                ("rk4", paper_scenario(plant="fd", dx=0.1, t_final=0.001,
                                       solver=SolverSettings(method="rk4", dt=1e-4)))):
    walls, cpus = [], []
    for _ in range(2):
        t0, c0 = time.perf_counter(), time.process_time()
        r = simulate_fast(sc)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    assert r.meta["backend"] == "fast", r.meta
    out[key + "_first_s"], out[key + "_second_s"] = walls
    out[key + "_first_cpu_s"], out[key + "_second_cpu_s"] = cpus
out["first_call_overhead_s"] = sum(out[k + "_first_s"] - out[k + "_second_s"] for k in ("dop853", "rk4"))
out["first_call_overhead_cpu_s"] = sum(out[k + "_first_cpu_s"] - out[k + "_second_cpu_s"]
                                       for k in ("dop853", "rk4"))
print(json.dumps(out))
"""


def _compile_child(cache_dir: str) -> tuple[float, dict[str, Any]]:
    env = _subprocess_env()
    env["NUMBA_CACHE_DIR"] = cache_dir
    cmd = [sys.executable, "-c", COMPILE_SCRIPT]
    wall, proc = time_call(lambda: subprocess.run(cmd, cwd=REPO_ROOT, env=env, capture_output=True, text=True,
                                                  check=False))
    if proc.returncode != 0:
        raise RuntimeError(f"compile probe failed: {proc.stderr.strip().splitlines()[-1:]}")
    return wall, json.loads(proc.stdout.strip().splitlines()[-1])


def compile_first_run(ctx: Context) -> dict[str, Any]:
    """A fresh process with an empty numba cache: import, then compile (first calls) DOP853 and RK4.

    ``compile_s`` is the first-call overhead (first minus second call) of both steppers, which is
    numba compiling the kernels and writing them to the cache.
    """
    import tempfile

    if importlib.util.find_spec("numba") is None:
        raise SkipCase("numba is not installed (pip install flexmodal[fast])")
    ctx.numba_cache_dir = tempfile.mkdtemp(prefix="flexmodal-numba-")
    wall, data = _compile_child(ctx.numba_cache_dir)
    return {"wall_time_s": wall, "compile_s": data["first_call_overhead_s"],
            "compile_cpu_s": data["first_call_overhead_cpu_s"], **data}


def compile_cached_run(ctx: Context) -> dict[str, Any]:
    """A later process loading the kernels from the cache written by ``compile-first``.

    ``load_s`` is the first-call overhead of both steppers (loading from the cache).
    """
    if importlib.util.find_spec("numba") is None:
        raise SkipCase("numba is not installed (pip install flexmodal[fast])")
    if ctx.numba_cache_dir is None:  # run alone: fill a cache first (untimed)
        compile_first_run(ctx)
    wall, data = _compile_child(ctx.numba_cache_dir)
    return {"wall_time_s": wall, "load_s": data["first_call_overhead_s"],
            "load_cpu_s": data["first_call_overhead_cpu_s"], **data}


#: Runs of a ``sweep-fast-workers<W>`` repeat (the 20 s paper scenario at N = 8, EI drawn in
#: [1.95, 2.05] N m^2, as :mod:`benchmarks.sweep_throughput`).
SWEEP_RUNS = 64


def sweep_run(workers: int) -> Callable[[Context], dict[str, Any]]:
    """A case function timing one sweep of :data:`SWEEP_RUNS` runs on the fast backend.

    ``wall_time_s`` is the sweep on a started, warm executor (a process pool for ``workers > 1``, in
    this process for 1): :func:`benchmarks.sweep_throughput.measure`'s ``runs_s``; ``runs_per_s`` is
    ``SWEEP_RUNS / wall_time_s`` of the repeat (the target is judged on the median wall time:
    50 runs/s is 64 runs in at most 1.28 s); ``total_time_s`` adds the executor's start and warm-up.
    """
    def run(ctx: Context) -> dict[str, Any]:
        if importlib.util.find_spec("numba") is None:
            raise SkipCase("numba is not installed (pip install flexmodal[fast])")
        from flexmodal.heap import keep_freed_memory

        from .sweep_throughput import measure

        keep_freed_memory()  # as `flexmodal sweep` does (its driver and workers)
        rec = measure("workers-1" if workers == 1 else "workers-2", "fast", SWEEP_RUNS, 1)
        return {"wall_time_s": rec["runs_s"], "runs_per_s": rec["runs_per_s"], "total_time_s": rec["total_s"],
                "sum_run_cpu_time_s": rec["all"]["sum_run_cpu_s"][0], "n_runs": SWEEP_RUNS,
                "workers": workers}

    return run


# ---- the case list ---------------------------------------------------------------------------
_N8_TARGET = "<= 0.2 s with theta error <= 1e-6 rad; >= 30x faster than fd-paper, smaller errors"
_N8_LIMITS = (Limit("wall_time_s_median", "<=", 0.2), Limit("theta_error", "<=", 1e-6),
              Limit("speedup_vs_fd_paper", ">=", 30.0), Limit("theta_error_ratio_vs_fd_paper", "<", 1.0),
              Limit("w_tip_error_ratio_vs_fd_paper", "<", 1.0))
#: Relative tolerance of ``modal-N8`` and its numpy twin (atol = rtol / 100).  At 1e-6 the theta error
#: is the N = 8 truncation floor (1.1e-7 rad, as at 1e-8) with 3 122 evaluations instead of 6 704, and
#: both paths take the same steps (theta within 2e-14 rad).  1e-5 would do for the error (2.0e-7 rad,
#: 1 916 evaluations) but there one borderline step decision differs between the paths (1 916 against
#: 1 943 evaluations, theta 1.4e-7 rad apart), which breaks the 1e-10 comparison.
N8_RTOL = 1e-6
#: Targets of the fast path (issue 14).
_FAST_N8_TARGET = ("<= 20 ms with theta error <= 1e-6 rad; >= 5x faster than modal-N8-numpy (same method), "
                   "theta(t) of both within 1e-10 rad")
_FAST_N8_LIMITS = (Limit("wall_time_s_median", "<=", 0.020), Limit("theta_error", "<=", 1e-6),
                   Limit("speedup_vs_modal_N8_numpy", ">=", 5.0),
                   Limit("theta_max_diff_vs_modal_N8_numpy", "<=", 1e-10))


def _e(v: float) -> str:
    """``1e-05`` -> ``1e-5`` (a power of ten as the case names write it)."""
    mant, _, exp = f"{v:.0e}".partition("e")
    return f"{mant}e{int(exp)}"


def all_cases() -> list[Case]:
    """Every case, in run order (the reference is computed before the first simulation case).

    ``modal-N<N>`` is the compiled fast path (DOP853; the default LSODA runs as DOP853 there),
    ``modal-N<N>-numpy`` the numpy path with the same method, just before it; ``modal-N8-lsoda``
    the numpy path's default solver.  The FD cases keep their names for the numpy path and add
    ``-fast`` (and ``fd-refined-numpy``, DOP853).
    """
    cases: list[Case] = [Case("modal-N4", simulation_run(_modal_scenario(4, None, "DOP853"), "fast"), 5, 0,
                              "paper scenario 20 s, modal N=4, fast path (compiled DOP853, rtol 1e-8)",
                              needs_reference=True)]
    for n in (8, 16, 32):
        n8 = n == 8
        numpy_name = f"modal-N{n}-numpy"
        # N = 8 at N8_RTOL (theta error at its truncation floor, see there); N = 16, 32 at rtol 1e-8
        rtol = N8_RTOL if n8 else None
        tol_text = f"rtol {_e(N8_RTOL)} atol {_e(N8_RTOL * 1e-2)}" if n8 else "rtol 1e-8 atol 1e-10"
        cases.append(Case(numpy_name, simulation_run(_modal_scenario(n, rtol, "DOP853"), keep=numpy_name),
                          3, 3 if n8 else 0,
                          f"paper scenario 20 s, modal N={n}, numpy path, DOP853 {tol_text}",
                          needs_reference=True))
        target = _FAST_N8_TARGET if n8 else ("<= 60 ms" if n == 32 else None)
        limits = _FAST_N8_LIMITS if n8 else ((Limit("wall_time_s_median", "<=", 0.060),) if n == 32 else ())
        cases.append(Case(case_name("modal", n_modes=n),
                          simulation_run(_modal_scenario(n, rtol, "DOP853"), "fast", against=numpy_name),
                          5, 5 if n8 else 0,
                          f"paper scenario 20 s, modal N={n}, fast path (compiled DOP853, {tol_text})",
                          target=target, limits=limits, compare_to=numpy_name, needs_reference=True))
        if n8:
            cases.append(Case("modal-N8-lsoda", simulation_run(_modal_scenario(8, None)), 5, 3,
                              "paper scenario 20 s, modal N=8, numpy path, default solver (LSODA rtol 1e-8 "
                              "atol 1e-10)", target=_N8_TARGET, limits=_N8_LIMITS, compare_to="fd-paper",
                              needs_reference=True))
            cases.append(Case(case_name("modal", n_modes=8, rtol=1e-6),
                              simulation_run(_modal_scenario(8, 1e-6)), 5, 3,
                              "paper scenario 20 s, modal N=8, numpy path, LSODA rtol 1e-6 atol 1e-8",
                              target=_N8_TARGET, limits=_N8_LIMITS, compare_to="fd-paper",
                              needs_reference=True))
            for r, quick in ((1e-5, 3), (1e-8, 0)):
                cases.append(Case(f"modal-N8-fast-rtol{_e(r)}",
                                  simulation_run(_modal_scenario(8, r, "DOP853"), "fast"), 5, quick,
                                  f"paper scenario 20 s, modal N=8, fast path, DOP853 rtol {_e(r)} "
                                  f"atol {_e(r * 1e-2)}",
                                  target="<= 20 ms with theta error <= 1e-6 rad",
                                  limits=_FAST_N8_LIMITS[:2], needs_reference=True))
    cases += [
        Case(case_name("fd", label="paper"),
             simulation_run(_fd_scenario(0.1, method="rk4", dt=1e-4), keep="fd-paper"), 2, 1,
             "paper scenario 20 s, FD plant dx=0.1 m, classical RK4 dt=1e-4 s (slow: 2 repeats, 1 quick)",
             needs_reference=True),
        Case("fd-paper-fast",
             simulation_run(_fd_scenario(0.1, method="rk4", dt=1e-4), "fast", against="fd-paper"), 3, 3,
             "the same on the fast path (compiled RK4)",
             target="<= 1 s; theta(t) within 1e-10 rad of fd-paper",
             limits=(Limit("wall_time_s_median", "<=", 1.0),
                     Limit("theta_max_diff_vs_fd_paper", "<=", 1e-10)),
             compare_to="fd-paper", needs_reference=True),
        Case(case_name("fd", label="refined"), simulation_run(_fd_scenario(0.025)), 3, 1,
             "paper scenario 20 s, FD plant dx=0.025 m, default solver (LSODA rtol 1e-8 atol 1e-10)",
             compare_to="fd-paper", needs_reference=True),
        Case("fd-refined-numpy",
             simulation_run(_fd_scenario(0.025, method="DOP853"), keep="fd-refined-numpy"),
             3, 1, "paper scenario 20 s, FD plant dx=0.025 m, numpy path, DOP853 rtol 1e-8 atol 1e-10",
             needs_reference=True),
        Case("fd-refined-fast",
             simulation_run(_fd_scenario(0.025, method="DOP853"), "fast", against="fd-refined-numpy"), 5, 3,
             "the same on the fast path (compiled DOP853)", target="<= 50 ms; theta(t) within 1e-10 rad",
             limits=(Limit("wall_time_s_median", "<=", 0.050),
                     Limit("theta_max_diff_vs_fd_refined_numpy", "<=", 1e-10)),
             compare_to="fd-refined-numpy", needs_reference=True),
        Case("openloop-N8", openloop_run(8), 20, 0,
             "open loop, clamped hub, tip force sin(3t), 10 s, N=8: model + control.forced_response"),
        Case("openloop-N16", openloop_run(16), 20, 5,
             "the same with N=16 (PyInduct 0.5.2: 11.1 s a process)", target="<= 20 ms after imports",
             limits=(Limit("wall_time_s_median", "<=", 0.020),)),
        Case("sweep-fast-workers1", sweep_run(1), 3, 3,
             f"sweep of {SWEEP_RUNS} paper runs (20 s, N=8, EI in [1.95, 2.05]) on the fast backend, "
             "--workers 1 (in this process); runs_per_s"),
        Case("sweep-fast-workers2", sweep_run(2), 3, 3,
             "the same sweep with --workers 2 (a process pool); runs_per_s",
             target=">= 50 runs/s on 2 workers",
             limits=(Limit("wall_time_s_median", "<=", SWEEP_RUNS / 50.0),),
             compare_to="sweep-fast-workers1"),
        Case("compile-first", compile_first_run, 1, 1,
             "fresh process, empty numba cache: first calls of compiled DOP853 and RK4 (compile_s)",
             target="compile <= 10 s", limits=(Limit("compile_s", "<=", 10.0),)),
        Case("compile-cached", compile_cached_run, 3, 1,
             "later process, kernels loaded from the cache of compile-first (load_s)",
             target="load <= 0.5 s", limits=(Limit("load_s", "<=", 0.5),)),
        Case("verify", verify_run, 2, 0, "python -m flexmodal verify --json (the whole symbolic check)",
             target="<= 20 s", limits=(Limit("wall_time_s_median", "<=", 20.0),)),
        Case("modes-100", modes_run, 20, 5,
             "100 clamped modes (cold cache): frequencies + phi and 4 derivatives on 200 points",
             target="<= 20 ms", limits=(Limit("wall_time_s_median", "<=", 0.020),)),
        Case("assembly-N50", assembly_run, 20, 5,
             "galerkin_plant(PAPER_BEAM, 50) + M, K, B, sensor matrix, cold modes cache",
             target="<= 50 ms", limits=(Limit("wall_time_s_median", "<=", 0.050),)),
        Case("rss-paper", rss_run, 3, 1,
             "peak RSS (VmHWM) of a fresh python running the paper scenario (modal N=8); "
             "wall time includes interpreter start and imports",
             target="<= 250 MB", limits=(Limit("peak_rss_mb", "<=", 250.0),)),
    ]
    return cases


def quick_case_names() -> list[str]:
    """Names of the cases of ``flexmodal bench --quick``."""
    return [c.name for c in all_cases() if c.quick_repeats > 0]


def select_cases(quick: bool = False, names: list[str] | None = None) -> list[Case]:
    """The cases of a run: all (or the quick ones), optionally only ``names`` (in run order).

    Parameters
    ----------
    quick : bool
        Keep only cases with ``quick_repeats > 0``.
    names : list of str, optional
        Keep only these (unknown names raise ``ValueError`` listing the known ones).  With
        ``quick`` a named case that is not in the quick set runs once.

    Returns
    -------
    list of Case
    """
    cases = all_cases()
    if names:
        known = {c.name for c in cases}
        unknown = [n for n in names if n not in known]
        if unknown:
            raise ValueError(f"unknown case(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
        cases = [c for c in cases if c.name in names]
        if quick:
            cases = [c if c.quick_repeats else replace(c, quick_repeats=1) for c in cases]
        return cases
    return [c for c in cases if c.quick_repeats > 0] if quick else cases
