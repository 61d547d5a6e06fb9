"""The compiled fast path (flexmodal.fast) against the numpy path it mirrors.

The numpy closed loop (flexmodal.closedloop + scipy/integrate.RK4) is the reference: the fast
path runs the same laws (generated from the SymPy definitions), the same plant operators and
the same integrators (DOP853 replicated from scipy, RK4 from flexmodal.integrate), so the two
agree to rounding.  Short horizons keep this file quick; the first run pays numba's compile.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field, replace

import numpy as np
import pytest

pytest.importorskip("numba")

from flexmodal.closedloop import ClosedLoop  # noqa: E402
from flexmodal.controllers import Controller  # noqa: E402
from flexmodal.disturbances import Disturbances, constant_disturbances  # noqa: E402
from flexmodal.fast import codegen, kernels  # noqa: E402
from flexmodal.fast.api import simulate_fast  # noqa: E402
from flexmodal.fast.model import DIST_CALLBACK, DIST_CONSTANT, DIST_PAPER, build_model  # noqa: E402
from flexmodal.scenario import SolverSettings, paper_scenario  # noqa: E402
from flexmodal.signals import signals  # noqa: E402
from flexmodal.simulate import build_plant, simulate  # noqa: E402

DOP = SolverSettings(method="DOP853")
SCENARIOS = {
    "modal-true": dict(plant="modal", n_modes=6),
    "modal-estimate": dict(plant="modal", n_modes=6, theta_ddot="estimate"),
    "fd-true": dict(plant="fd", dx=0.1),
    "fd-estimate": dict(plant="fd", dx=0.1, theta_ddot="estimate"),
}


def test_generated_kernels_are_current():
    """The committed _generated_paper.py is what the generator writes from the SymPy laws now."""
    assert codegen.GENERATED.read_text() == codegen.generate()


def test_simulation_does_not_import_sympy():
    import subprocess

    code = ("import sys; from flexmodal.fast.api import simulate_fast; "
            "from flexmodal.scenario import paper_scenario; simulate_fast(paper_scenario(t_final=0.05)); "
            "print('sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("name", SCENARIOS)
def test_compiled_rhs_equals_numpy_rhs_on_random_states(name):
    sc = paper_scenario(**SCENARIOS[name])
    loop = ClosedLoop(build_plant(sc), sc)
    M = build_model(loop)
    assert M.dist_kind == DIST_PAPER
    rng = np.random.default_rng(7)
    Y0 = loop.initial_state()
    w = kernels.work_arrays(M.iv)
    out = np.empty(Y0.size)
    for _ in range(20):
        # perturbations small enough to stay inside the tip barrier B2 (3e-3 m)
        Y = Y0 + rng.standard_normal(Y0.size) * 1e-5
        t = float(rng.uniform(0.0, 20.0))
        ref = loop.rhs(t, Y)
        kernels.closed_loop_rhs(t, Y, M.iv, M.fv, w, out)
        # same operations in another order (generated law expressions, probed operators): rounding
        # of sums of O(max|ydot|) terms, 1e-12 relative leaves three orders of margin (measured 2e-15)
        np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def _compare(fast, ref, input_rtol):
    assert fast.status == ref.status and fast.meta["message"] == ref.meta["message"]
    np.testing.assert_array_equal(fast.t, ref.t)
    assert fast.meta["nfev"] == ref.meta["nfev"]  # same steps taken: same accept/reject sequence
    # theta (rad, O(0.5)): the two paths differ by rounding propagated through the loop
    np.testing.assert_allclose(fast["theta"], ref["theta"], rtol=0, atol=1e-10)
    for k in ("u0", "uL", "u"):
        scale = np.abs(ref[k]).max()
        np.testing.assert_allclose(fast[k], ref[k], rtol=0, atol=input_rtol * scale, err_msg=k)


@pytest.mark.parametrize("name", SCENARIOS)
def test_fast_and_numpy_trajectories_agree_dop853(name):
    sc = paper_scenario(t_final=1.0, solver=DOP, **SCENARIOS[name])
    fast, ref = simulate_fast(sc), simulate(sc)
    assert fast.meta["backend"] == "fast" and fast.meta["fast"]["method"] == "DOP853"
    # inputs relative to their peak: the field law reads w_xxxx, which amplifies state rounding
    # (measured <= 3e-12 modal N = 6, <= 2e-11 FD dx = 0.1 over 1 s); 1e-10 as the issue asks
    _compare(fast, ref, 1e-10)


def test_fast_and_numpy_agree_rk4_fd_paper_setting():
    sc = paper_scenario(plant="fd", dx=0.1, t_final=0.3, solver=SolverSettings(method="rk4", dt=1e-4))
    fast, ref = simulate_fast(sc), simulate(sc)
    assert fast.meta["fast"]["method"] == "rk4"
    _compare(fast, ref, 1e-10)  # measured 1.2e-13 relative


def test_barrier_stop_same_time_bound_and_partial_results():
    sc = paper_scenario(n_modes=6, t_final=3.0, solver=DOP)
    sc = replace(sc, bounds=replace(sc.bounds, B2=2e-4))
    fast, ref = simulate_fast(sc), simulate(sc)
    assert ref.status == fast.status == "barrier_violated"
    vf, vr = fast.meta["violation"], ref.meta["violation"]
    assert vf["bound"] == vr["bound"] == "B2"
    # both locate the crossing on the same interpolant with Brent's method to xtol 1e-12 s
    assert abs(vf["t"] - vr["t"]) < 1e-11
    assert fast.t.size == ref.t.size and abs(fast.t[-1] - ref.t[-1]) < 1e-11
    np.testing.assert_array_equal(fast.t[:-1], ref.t[:-1])
    np.testing.assert_allclose(fast["theta"], ref["theta"], rtol=0, atol=1e-10)
    np.testing.assert_allclose(fast["w_tip"], ref["w_tip"], rtol=0, atol=1e-12)  # m, O(2e-4)


def test_non_finite_stop_same_signal_time_and_partial_results():
    """A Python disturbance (called back from the compiled loop) turns NaN at 0.5 s: both paths stop
    with the same message naming d0, at the same time, with the same samples."""
    bad = Disturbances(lambda t: 0.2 if t < 0.5 else float("nan"), lambda t: 0.0,
                       lambda x, t: np.zeros_like(x), {"d0": "nan after 0.5 s"})
    sc = paper_scenario(n_modes=6, disturbances=bad, t_final=1.0, solver=DOP)
    loop = ClosedLoop(build_plant(sc), sc)
    assert build_model(loop).dist_kind == DIST_CALLBACK
    fast, ref = simulate_fast(sc), simulate(sc)
    assert ref.status == fast.status == "non_finite"
    assert "signal d0" in fast.meta["message"] and fast.meta["message"] == ref.meta["message"]
    np.testing.assert_array_equal(fast.t, ref.t)
    np.testing.assert_allclose(fast["theta"], ref["theta"], rtol=0, atol=1e-10)


def test_constant_disturbances_run_compiled():
    sc = paper_scenario(n_modes=4, t_final=0.5, solver=DOP,
                        disturbances=constant_disturbances(0.1, 0.2, 0.05))
    loop = ClosedLoop(build_plant(sc), sc)
    assert build_model(loop).dist_kind == DIST_CONSTANT
    fast, ref = simulate_fast(sc), simulate(sc)
    _compare(fast, ref, 1e-10)


def test_fallback_notice_when_numba_is_missing(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "numba", None)  # makes `import numba` raise ImportError
    sc = paper_scenario(n_modes=4, t_final=0.2, solver=DOP)
    r = simulate_fast(sc)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "numba is not installed" in err[0] and "numpy path" in err[0]
    assert r.meta["backend"] == "numpy" and r.status == "ok"
    np.testing.assert_array_equal(r["theta"], simulate(sc)["theta"])


def test_fallback_notice_for_a_method_without_compiled_stepper(capsys):
    r = simulate_fast(paper_scenario(n_modes=4, t_final=0.1, solver=SolverSettings(method="RK45")))
    assert "no compiled RK45 stepper" in capsys.readouterr().err
    assert r.meta["backend"] == "numpy"


def test_simulate_backend_keyword():
    sc = paper_scenario(n_modes=4, t_final=0.1)
    r = simulate(sc, backend="fast")
    assert r.meta["backend"] == "fast"
    assert r.meta["fast"] == {"method": "DOP853", "requested_method": "LSODA", "disturbances": "paper"}
    with pytest.raises(ValueError, match="backend must be 'numpy' or 'fast'"):
        simulate(sc, backend="gpu")


# ----------------------------------------------------------------- every registered controller
@dataclass(frozen=True)
class _HubPDGains:
    """Gains of the stand-in plug-in below (no kernels generated for it: it must fall back)."""

    kp: float = field(default=4.0, metadata={"doc": "N m/rad"})
    kd: float = field(default=3.0, metadata={"doc": "N m s/rad"})

    def check(self, strict: bool = False) -> None:
        """No conditions to check."""


class _HubPD(Controller):
    """PD hub torque only: a registered controller other than the paper's, whatever else is registered."""

    name = "fast-path-test-hub-pd"
    Gains = _HubPDGains
    measures = signals("theta", "theta_dot")
    inputs = ("u0",)

    def hub_torque(self, s, obs):
        return -self.gains.kp * (s.theta - self.scenario.theta_d) - self.gains.kd * s.theta_dot


@pytest.fixture()
def every_controller():
    """The registry's names with at least one plug-in besides the paper's (removed afterwards)."""
    from flexmodal.controllers import list_controllers, register, unregister

    register(_HubPD)
    try:
        yield list_controllers()
    finally:
        unregister(_HubPD.name)


@pytest.mark.parametrize("plant", ["modal", "fd"])
def test_every_registered_controller_runs_on_both_paths(plant, every_controller, capsys):
    """Each registered controller on the numpy and the fast path: compiled (paper) to 1e-10, or the
    one-line fallback notice and identical results."""
    from flexmodal.controllers import get_controller

    assert "paper" in every_controller and len(every_controller) >= 2
    for name in every_controller:
        # 0.2 s on coarse plants: the PD-type plug-ins are stiff without the stiffness cancellation
        sc = paper_scenario(controller=name, gains=get_controller(name).Gains(), t_final=0.2, plant=plant,
                            n_modes=4, dx=0.1, solver=DOP)
        ref = simulate(sc)
        capsys.readouterr()
        fast = simulate(sc, backend="fast")
        err = capsys.readouterr().err.strip().splitlines()
        assert sorted(fast.signals) == sorted(ref.signals), name
        if name == "paper":
            assert fast.meta["backend"] == "fast" and err == [], name
            _compare(fast, ref, 1e-10)
            continue
        assert fast.meta["backend"] == "numpy", name
        assert len(err) == 1 and f"controller {name!r}" in err[0] and "numpy path" in err[0], err
        assert fast.status == ref.status and fast.meta["nfev"] == ref.meta["nfev"]
        for k, v in ref.signals.items():  # the same numpy run twice: bit-identical
            np.testing.assert_array_equal(fast.signals[k], v, err_msg=f"{name}: {k}")


def _numbers(obj, path=""):
    """Every number of a JSON summary, by its key path."""
    if isinstance(obj, dict):
        return {k: v for key, val in obj.items() for k, v in _numbers(val, f"{path}/{key}").items()}
    if isinstance(obj, list):
        return {k: v for i, val in enumerate(obj) for k, v in _numbers(val, f"{path}/{i}").items()}
    return {path: obj} if isinstance(obj, (int, float)) and not isinstance(obj, bool) else {}


def test_cli_backend_flag(capsys):
    """`flexmodal simulate --backend fast` gives the numpy path's summary (same method) to rounding;
    a bad value is a usage error (exit 2)."""
    import json

    from flexmodal.cli import main

    argv = ["simulate", "--json", "--t-final", "0.5", "--modes", "4", "--method", "DOP853",
            "--sample-times", "0,0.5"]
    out = {}
    for backend in ("numpy", "fast"):
        assert main([*argv, "--backend", backend]) == 0
        s = json.loads(capsys.readouterr().out)
        s.pop("wall_time_s")
        out[backend] = _numbers(s)
    assert out["fast"].keys() == out["numpy"].keys()
    for k, v in out["numpy"].items():
        # summary values are samples, peaks and margins of O(1e-3..1) signals agreeing to ~1e-12
        # (test_fast_and_numpy_trajectories_agree_dop853); 1e-9 relative + 1e-12 absolute is ample
        assert out["fast"][k] == pytest.approx(v, rel=1e-9, abs=1e-12), k
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--backend", "gpu"])
    assert exc.value.code == 2


def test_closed_loop_exposes_what_the_compiled_model_reads():
    """ClosedLoop.feedforward / state_index / theta_ddot_mode (public for flexmodal.fast.model):
    the paper's du/dtheta'' is m L and rho x exactly (eqs. 25-26), the response is the plant's."""
    from flexmodal.controllers import register, unregister

    sc = paper_scenario(n_modes=4)
    plant = build_plant(sc)
    loop = ClosedLoop(plant, sc)
    p, ns, nq = sc.beam, plant.n_states, loop.x.size
    ff = loop.feedforward
    assert loop.theta_ddot_mode == "exact"
    assert ff.uL == p.m * p.L  # derived from the law at theta'' = 1 minus 0: exact in floating point
    np.testing.assert_array_equal(ff.u, p.rho * loop.x)
    np.testing.assert_array_equal(ff.response, plant.rhs(np.zeros(ns), 0.0, ff.uL, ff.u))
    assert ff.slope == plant.theta_ddot(ff.response)
    assert loop.state_index == (ns, ns + 1, slice(ns + 2, ns + 2 + nq))
    est = ClosedLoop(plant, replace(sc, theta_ddot="estimate"))
    assert est.theta_ddot_mode == "estimate" and est.feedforward is None
    register(_HubPD)
    try:
        pd = ClosedLoop(plant, paper_scenario(n_modes=4, controller=_HubPD.name, gains=_HubPDGains()))
        assert pd.theta_ddot_mode == "none" and pd.feedforward is None and pd.state_index == ()
    finally:
        unregister(_HubPD.name)


@pytest.mark.parametrize("name", ["modal-true", "fd-estimate"])
def test_sampled_signals_are_the_rhs_signals_bit_for_bit(name):
    """The sampler (laws only, one row of the plant product for theta'') gives exactly the signals the
    full right-hand side leaves in its work arrays: same operations in the same order."""
    from flexmodal.fast.api import _CompiledSamples

    sc = paper_scenario(**SCENARIOS[name])
    loop = ClosedLoop(build_plant(sc), sc)
    M = build_model(loop)
    rng = np.random.default_rng(3)
    Y = loop.initial_state() + rng.standard_normal((5, loop.n_states)) * 1e-5
    t = rng.uniform(0.0, 20.0, 5)
    ev = _CompiledSamples(loop, M).evaluate_many(t, Y)
    w = kernels.work_arrays(M.iv)
    W = kernels.work_parts(w, M.iv)
    out = np.empty(loop.n_states)
    for k in range(t.size):
        a = kernels.closed_loop_rhs(t[k], Y[k], M.iv, M.fv, w, out)
        assert ev.theta_ddot[k, 0] == a and ev.u0[k, 0] == W[5][0] and ev.uL[k, 0] == W[5][1]
        np.testing.assert_array_equal(ev.u[k], W[2])
        np.testing.assert_array_equal(ev.readings.w_xxxx[k], W[0][1 + M.nq:1 + 2 * M.nq])


def test_fast_path_limits_blas_to_one_thread_only_inside():
    """one_blas_thread (around the fast path's plant build and collection) sets every BLAS library to
    one thread and restores the previous counts afterwards (the numpy path keeps its threads).  The
    counts are read by threadpoolctl (the test extra), independently of flexmodal.blas_threads."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from flexmodal.fast.api import one_blas_thread

    def counts():
        return [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]

    before = counts()
    with one_blas_thread():
        inside = counts()
    assert inside and set(inside) == {1}
    assert counts() == before


def test_result_signals_are_the_direct_formulas_bit_for_bit():
    """The paper controller's margins and Lyapunov parts (computed with fewer temporaries since
    branch s3-speed2) equal the plain expressions of the previous code exactly (same operations),
    on random samples with strided node readings as the fast path hands them over."""
    from flexmodal.backends import barrier_log
    from flexmodal.controllers.paper import Estimates
    from flexmodal.lyapunov import lyapunov_parts
    from flexmodal.measurements import Measurements

    sc = paper_scenario(n_modes=6)
    loop = ClosedLoop(build_plant(sc), sc)
    c, nq, nt = loop.controller, loop.nq, 300
    rng = np.random.default_rng(11)
    x_out = np.linspace(0.0, sc.beam.L, 21)
    B3_out = sc.bounds.B3_at(x_out)
    block = rng.uniform(-0.4, 0.4, (nt, 3 * nq)) * np.concatenate([c.B3_nodes] * 3)  # inside B3
    w, w_t = block[:, :nq], block[:, nq:2 * nq]  # strided views, as the sampled readings are
    sig = {"t": np.linspace(0.0, 1.0, nt), "x_out": x_out,
           "theta": sc.theta_d + rng.uniform(-0.5, 0.5, nt) * sc.bounds.B1,
           "theta_dot": rng.standard_normal(nt), "w_tip": rng.uniform(-0.5, 0.5, nt) * sc.bounds.B2,
           "w_t_tip": rng.standard_normal(nt), "d0": rng.standard_normal(nt), "dL": rng.standard_normal(nt),
           "d": rng.standard_normal((nt, nq)), "w": (rng.uniform(-0.4, 0.4, (21, nt)) * B3_out[:, None]).T}
    col = rng.standard_normal((nt, 2))
    s = Measurements(sig["theta"][:, None], sig["theta_dot"][:, None], c.x, w, w_t, block[:, 2 * nq:],
                     sig["w_tip"][:, None], sig["w_t_tip"][:, None], col[:, :1], col[:, 1:], sc.beam.L)
    est = Estimates(rng.standard_normal((nt, 1)), rng.standard_normal((nt, 1)), rng.standard_normal((nt, nq)))
    out = c.result_signals(sig, s, None, est)
    # the previous code's expressions
    np.testing.assert_array_equal(out["margin_B3_nodes"], c.B3_nodes[None, :] - np.abs(w))
    np.testing.assert_array_equal(out["margin_B3_out"], B3_out[None, :] - np.abs(sig["w"]))
    d_tilde = sig["d"] - est.d
    parts = lyapunov_parts(e1=sig["theta"] - sc.theta_d, e1_dot=sig["theta_dot"], e2=sig["w_tip"],
                           e2_dot=sig["w_t_tip"], e3=w, e3_dot=w_t, weights=c.weights, I_h=sc.beam.I_h,
                           m=sc.beam.m, rho=sc.beam.rho, B1=sc.bounds.B1, B2=sc.bounds.B2, B3=c.B3_nodes,
                           d0_tilde=sig["d0"] - est.d0[:, 0], dL_tilde=sig["dL"] - est.dL[:, 0],
                           d_tilde=d_tilde)
    for k in ("V1", "V2", "V3", "V_ob", "V"):
        np.testing.assert_array_equal(out[k], parts[k])
    # the root-mask shortcut of barrier_log: with every bound > 0 the masked expression is unchanged
    e, B = rng.uniform(-0.5, 0.5, (40, 7)), rng.uniform(0.6, 1.0, 7)
    with np.errstate(divide="ignore", invalid="ignore"):
        masked = np.where((B == 0.0) & (e == 0.0), np.log(2.0), np.log(2.0) - np.log1p(-(e * e) / (B * B)))
    np.testing.assert_array_equal(barrier_log(e, B), masked)
    B[0], e[:, 0] = 0.0, 0.0
    np.testing.assert_array_equal(barrier_log(e, B)[:, 0], np.log(2.0))  # the root limit stays


def test_one_sampler_per_request():
    """The plant builds a sampler once per request tuple (same values as a fresh one)."""
    from flexmodal.measurements import PAPER_SIGNALS
    from flexmodal.sampling import Sampler

    plant = build_plant(paper_scenario(n_modes=6))
    s = plant.sampler(PAPER_SIGNALS)
    assert plant.sampler(tuple(PAPER_SIGNALS)) is s
    fresh = Sampler(PAPER_SIGNALS, plant.layout, plant.signal_rows)
    y = np.random.default_rng(5).standard_normal(plant.n_states)
    for a, b in zip(s(y), fresh(y), strict=True):
        np.testing.assert_array_equal(a, b)



@pytest.mark.parametrize("name", ["modal-true", "fd-estimate"])
def test_divergence_guard_reads_the_samplers_deflections(name):
    """The compiled path gives the guard its sensor rows' max |w| over the nodes and the tip
    (``_deflection_max``): the guard's own product of the same rows, summed in another order, and
    the same first sample beyond a limit that cuts the samples (no diverging paper run needed)."""
    from flexmodal.divergence import DeflectionGuard, truncate_diverged
    from flexmodal.fast.api import _deflection_max, _sample_arrays
    from flexmodal.integrate import IntegrationOutcome

    sc = paper_scenario(**SCENARIOS[name])
    loop = ClosedLoop(build_plant(sc), sc)
    M = build_model(loop)
    rng = np.random.default_rng(5)
    t = np.linspace(0.0, 1.0, 40)
    Y = loop.initial_state() + rng.standard_normal((t.size, loop.n_states)) * 1e-3
    meas, sv, u, dh, d = _sample_arrays(M, t.size)
    kernels.sample_signals(t, Y, M.iv, M.fv, meas, sv, u, dh, d)
    wmax = _deflection_max(loop, M, meas)
    g = DeflectionGuard(loop.plant, sc.beam.L, 1.0)
    ref = np.abs(Y[:, g._pos] @ g._rows.T).max(axis=1)
    # sums of N mode products (FD: the state itself) in BLAS's order against numpy's: ~1e-16 relative
    np.testing.assert_allclose(wmax, ref, rtol=1e-13, atol=0)
    out = IntegrationOutcome(t, Y, "ok", None, "completed", 0)
    cut = DeflectionGuard(loop.plant, sc.beam.L, float(np.median(ref)) / sc.beam.L)
    a, b = truncate_diverged(out, cut), truncate_diverged(out, cut, wmax)
    assert a.status == b.status == "diverged" and 0 < a.t.size < t.size
    assert np.array_equal(a.t, b.t) and a.event == b.event
    # a NaN deflection is not beyond, and does not hide a point that is (numpy.fmax)
    meas[0, 1], meas[0, 2] = np.nan, 2 * cut.limit
    nan_max = _deflection_max(loop, M, meas)
    assert nan_max[0] == 2 * cut.limit
    nan_max[1:] = np.nan
    c = truncate_diverged(out, cut, nan_max)
    assert c.status == "diverged" and c.t.size == 1
    assert truncate_diverged(out, cut, np.full(t.size, np.nan)).status == "ok"


def test_samples_in_two_threads_are_the_samples_in_one():
    """The sampler's halves in two threads (flexmodal.threads) give the values of one thread,
    bit for bit (each sample is evaluated alone, each half with its own work array)."""
    from flexmodal.fast.api import _sample_arrays
    from flexmodal.fast.kernels import SAMPLES_PER_THREAD
    from flexmodal.threads import helper_threads as sample_threads

    sc = paper_scenario(**SCENARIOS["modal-true"])
    loop = ClosedLoop(build_plant(sc), sc)
    M = build_model(loop)
    n = 2 * SAMPLES_PER_THREAD + 1
    t = np.linspace(0.0, 2.0, n)
    Y = loop.initial_state() + np.random.default_rng(9).standard_normal((n, loop.n_states)) * 1e-5
    before = sample_threads()
    try:
        got = []
        for k in (1, 2):
            sample_threads(k)
            arrays = _sample_arrays(M, n)
            kernels.sample_signals(t, Y, M.iv, M.fv, *arrays)
            got.append(arrays)
    finally:
        sample_threads(before)
    for a, b in zip(*got, strict=True):
        np.testing.assert_array_equal(a, b)
    for bad in (0, 3, 1.5, True):
        with pytest.raises(ValueError, match="helper threads must be 1 or 2"):
            sample_threads(bad)


#: Result signals the sampler's kernels compute row by row (the same bits whichever thread or
#: batch evaluates a sample) or that are the state's own components.
ROW_EXACT = ("t", "theta", "theta_dot", "theta_ddot", "u0", "uL", "u", "d0", "dL", "d", "d0_hat", "dL_hat",
             "d_hat", "d0_tilde", "dL_tilde", "d_tilde", "V3", "margin_B1", "margin_B3_nodes", "u_max",
             "x_out", "x_nodes")


@pytest.mark.parametrize("case", ["full", "barrier"])
def test_followed_integration_is_the_integration_alone(case, monkeypatch):
    """With a second thread the DOP853 run is one call while a SampleFollower evaluates the samples
    written so far and collects the result in blocks (flexmodal.fast.blocks), the calling thread
    the last, partial block: the status, nfev and violation are the one-thread run's, the signals
    the sampler computes row by row bit for bit, and those from BLAS row products (fields, tip,
    quadratures: summed in blocks of rows instead of all rows at once) to rounding, 1e-14 of
    the signal's largest value (a dot product of <= 2N + 2 = 14 terms, each product's rounding
    ~1e-16 of the sum of |terms|).  The barrier case (blocks of 2) stops at 0.05 s, inside the
    fourth block."""
    from flexmodal.fast import blocks, stepper
    from flexmodal.threads import helper_threads as sample_threads

    sc = paper_scenario(n_modes=6, t_final=5.0 if case == "full" else 1.0, solver=DOP)
    if case == "barrier":
        sc = replace(sc, bounds=replace(sc.bounds, B2=2e-4))
        monkeypatch.setattr(stepper, "FOLLOW_MIN", 2)
        monkeypatch.setattr(blocks, "BLOCK", 2)
    assert sc.t_final / sc.solver.dt_out + 1 >= stepper.FOLLOW_MIN
    calls, collected = [], []
    compiled = stepper._dop853
    monkeypatch.setattr(stepper, "_dop853", lambda *a: calls.append(1) or compiled(*a))
    real = blocks.BlockCollector._collect
    monkeypatch.setattr(blocks.BlockCollector, "_collect",
                        lambda self, a, b: collected.append((a, b)) or real(self, a, b))
    before = sample_threads()
    try:
        runs, counts = [], []
        for k in (1, 2):
            sample_threads(k)
            calls.clear()
            runs.append(simulate_fast(sc))
            counts.append(len(calls))
    finally:
        sample_threads(before)
    one, followed = runs
    assert counts == [1, 1]  # one call each
    n, size = followed.t.size, blocks.BLOCK
    assert sorted(collected) == [(a, min(a + size, n)) for a in range(0, n, size)]  # fixed blocks, each once
    assert one.status == followed.status == ("ok" if case == "full" else "barrier_violated")
    assert one.meta["nfev"] == followed.meta["nfev"] and one.meta["violation"] == followed.meta["violation"]
    if case == "barrier":
        assert 2 * size < n < 20  # stopped inside a later block
    assert one.signals.keys() == followed.signals.keys()
    for k, v in one.signals.items():
        if k in ROW_EXACT:
            np.testing.assert_array_equal(followed.signals[k], v, err_msg=k)
        else:
            tol = 1e-14 * np.abs(v).max()
            np.testing.assert_allclose(followed.signals[k], v, rtol=0, atol=tol, err_msg=k)


def test_stepper_resumes_where_it_returned():
    """``_dop853`` returns after the step that brings its evaluations to ``n_stop`` and continues
    from its kept state on the next call: in pieces of 40 evaluations the run is the run in one call,
    bit for bit (the same steps)."""
    from flexmodal.fast import stepper

    sc = paper_scenario(n_modes=4, t_final=1.0, solver=DOP)
    loop = ClosedLoop(build_plant(sc), sc)
    M = build_model(loop)
    Y0 = loop.initial_state()
    t_eval = np.linspace(0.0, 1.0, 101)
    outs = []
    for piece in (10**9, 40):
        out_t, out_Y = np.empty(t_eval.size + 2), np.empty((t_eval.size + 2, Y0.size))
        st, ff, fail_y = np.zeros(stepper.ST_SIZE, dtype=np.int64), np.zeros(2), np.zeros(Y0.size)
        n = Y0.size
        y, f, fs, K, F = np.empty(n), np.empty(n), np.zeros(2), np.empty((16, n)), np.empty((7, n))
        w = kernels.work_arrays(M.iv)
        calls = 0
        while st[stepper.STARTED] != stepper.DONE:
            stepper._dop853(M.iv, M.fv, Y0, 1.0, t_eval, 1e-8, 1e-10, *stepper.DOP853_TABLES, out_t, out_Y,
                            st, ff, fail_y, w, y, f, fs, K, F, int(st[3]) + piece)
            calls += 1
        outs.append((out_t[:st[0]].copy(), out_Y[:st[0]].copy(), st[:4].copy(), calls))
    (t1, Y1, s1, c1), (t2, Y2, s2, c2) = outs
    assert c1 == 1 and c2 >= 10
    np.testing.assert_array_equal(t1, t2)
    np.testing.assert_array_equal(Y1, Y2)
    np.testing.assert_array_equal(s1, s2)


@pytest.mark.parametrize("threads", [1, 2])
def test_ctrl_c_between_calls_keeps_the_samples_so_far(threads, monkeypatch):
    """A KeyboardInterrupt between DOP853's compiled calls (INTERRUPT_EVALS = 300 here) ends the run as
    "interrupted" with the samples so far: the same samples as the whole run's first ones (the
    state's signals bit for bit, the rest to the rounding of the blocks); progress is called with
    0 first, then the last sample's time after each call; with one thread and with the follower."""
    from flexmodal.fast import stepper
    from flexmodal.threads import helper_threads

    sc = paper_scenario(n_modes=6, t_final=5.0, solver=DOP)
    before = helper_threads()
    try:
        helper_threads(threads)
        whole = simulate_fast(sc)
        monkeypatch.setattr(stepper, "INTERRUPT_EVALS", 300)
        compiled, calls, times = stepper._dop853, [], []

        def interrupted_third(*a):
            calls.append(1)
            if len(calls) == 3:
                raise KeyboardInterrupt
            return compiled(*a)

        monkeypatch.setattr(stepper, "_dop853", interrupted_third)
        cut = simulate_fast(sc, progress=times.append)
    finally:
        helper_threads(before)
    assert cut.status == "interrupted" and cut.meta["message"] == f"interrupted at t = {cut.t[-1]:.6g} s"
    n = cut.t.size
    assert 10 < n < whole.t.size and times[0] == 0.0 and times == sorted(times) and len(times) >= 3
    assert times[-1] == cut.t[-1] and set(times[1:]) <= set(cut.t)  # the last sample's time each
    for k, v in cut.signals.items():
        ref = whole.signals[k] if k in ("x_out", "x_nodes") else whole.signals[k][:n]
        if k in ROW_EXACT:
            np.testing.assert_array_equal(v, ref, err_msg=k)
        else:
            np.testing.assert_allclose(v, ref, rtol=0, atol=1e-14 * np.abs(ref).max(), err_msg=k)


def test_ctrl_c_during_rk4_keeps_the_run():
    """RK4 is one compiled call: a KeyboardInterrupt seen when it returns ends the (complete) run as
    "interrupted", with every sample kept."""
    from flexmodal.fast import stepper

    sc = paper_scenario(plant="fd", dx=0.1, t_final=0.3, solver=SolverSettings(method="rk4", dt=1e-4))
    compiled = stepper._rk4

    def then_interrupt(*a):
        compiled(*a)
        raise KeyboardInterrupt

    whole = simulate_fast(sc)
    mp = pytest.MonkeyPatch()
    try:
        mp.setattr(stepper, "_rk4", then_interrupt)
        cut = simulate_fast(sc)
    finally:
        mp.undo()
    assert cut.status == "interrupted" and whole.status == "ok"
    np.testing.assert_array_equal(cut["theta"], whole["theta"])


def test_ctrl_c_before_the_first_sample_is_raised(monkeypatch):
    """Nothing to keep: a KeyboardInterrupt before the stepper wrote its first sample propagates."""
    from flexmodal.fast import stepper

    def at_once(*a):
        raise KeyboardInterrupt

    monkeypatch.setattr(stepper, "_dop853", at_once)
    with pytest.raises(KeyboardInterrupt):
        simulate_fast(paper_scenario(n_modes=4, t_final=1.0, solver=DOP))
