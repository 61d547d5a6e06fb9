"""Open-loop verification studies of the FD plant: frequencies, stability, energy.

Each study returns plain data (dicts of numpy arrays) so that the CLI
(``flexmodal converge``) and the tests can use it; ``python -m flexmodal.verification.fd_studies``
prints the tables pasted into ``docs/fd-plant.md``.

Studies
-------
:func:`frequency_convergence`
    Relative errors of the first FD free-hub (or clamped) frequencies against the exact
    ones (:func:`flexmodal.free_hub.free_hub_omegas`, :func:`flexmodal.modes.clamped_modes`)
    and the observed orders ``log2(e(dx) / e(dx/2))`` (expected 2).
:func:`stability_table`
    omega_max of the open-loop operator, the RK4 limit ``2 sqrt(2) / omega_max`` and the
    closed-form estimate ``(sqrt(2)/2) dx^2 sqrt(rho/EI)``.
:func:`energy_drift_vs_dt`, :func:`energy_drift_vs_dx`
    Relative energy change over ``t_end`` of free vibration from a tip-load deflection.
    The discrete energy is an exact invariant of the semi-discrete scheme, so the drift is
    RK4's alone: ~ t_end omega^6 dt^5 / 72 per mode (order 5 in dt at fixed dx).  At a fixed
    fraction of the stability limit (dt ~ dx^2) it shrinks with dx.
:func:`ivp_cost`
    Evaluations, wall time and energy drift of ``solve_ivp`` methods on the same problem.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from flexmodal.fd_config import FDSetup
from flexmodal.free_hub import free_hub_omegas
from flexmodal.modes import clamped_modes
from flexmodal.params import PAPER_BEAM, BeamParams
from flexmodal.scenario import SolverSettings

from .fd_plant import fd_plant, rk4_stability_estimate

__all__ = [
    "DX_STUDY",
    "tip_load_shape",
    "observed_rates",
    "frequency_convergence",
    "stability_table",
    "energy_drift_vs_dt",
    "energy_drift_vs_dx",
    "ivp_cost",
    "summary",
    "main",
]

#: The grids of the convergence studies, m.
DX_STUDY = (0.1, 0.05, 0.025, 0.0125)


def tip_load_shape(params: BeamParams = PAPER_BEAM, w_tip: float = 0.05):
    """Static tip-load deflection ``w_tip (3 L x^2 - x^3) / (2 L^3)`` (m) as a callable of x (m).

    Meets eq. (4) (w(0) = w_x(0) = w_xx(L) = 0); its exact bending energy is
    ``3 EI w_tip^2 / (2 L^3)`` J.
    """
    L = params.L
    return lambda x: w_tip * (3.0 * L * np.asarray(x) ** 2 - np.asarray(x) ** 3) / (2.0 * L**3)


def observed_rates(h: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Observed orders ``log(e_j / e_{j+1}) / log(h_j / h_{j+1})`` along axis 0 (shape (len(h)-1, ...))."""
    h = np.asarray(h, dtype=float)
    e = np.asarray(e, dtype=float)
    ratio = np.log(h[:-1] / h[1:]).reshape((-1,) + (1,) * (e.ndim - 1))
    return np.log(e[:-1] / e[1:]) / ratio


def _plant(params: BeamParams, dx: float, dt: float | None = None, clamped: bool = False):
    """A plant on grid dx; dt None means 'any stable step' (plant used for spectra only)."""
    if dt is None:
        dt = 0.5 * rk4_stability_estimate(params, dx)
    return fd_plant(params, FDSetup(dx, SolverSettings(method="rk4", dt=dt)), clamped=clamped)


def frequency_convergence(
    params: BeamParams = PAPER_BEAM, dxs=DX_STUDY, n_freq: int = 5, clamped: bool = False
) -> dict[str, np.ndarray]:
    """Errors of the first ``n_freq`` FD frequencies against the exact ones.

    Returns
    -------
    dict
        ``dx`` (m, shape (k,)), ``exact`` (rad/s, (n_freq,)), ``omega`` (rad/s, (k, n_freq)),
        ``rel_err`` (signed ``(omega_fd - exact)/exact``, (k, n_freq)) and ``rate``
        (observed orders of ``|rel_err|``, (k-1, n_freq)).
    """
    dxs = np.asarray(dxs, dtype=float)
    exact = clamped_modes(params, n_freq).omega if clamped else free_hub_omegas(params, n_freq)
    omega = np.array([_plant(params, dx, clamped=clamped).frequencies()[:n_freq] for dx in dxs])
    rel = (omega - exact) / exact
    return {"dx": dxs, "exact": np.asarray(exact), "omega": omega, "rel_err": rel,
            "rate": observed_rates(dxs, np.abs(rel))}


def stability_table(params: BeamParams = PAPER_BEAM, dxs=DX_STUDY) -> dict[str, np.ndarray]:
    """omega_max (rad/s), RK4 limit from the eigenvalues (s) and the closed-form estimate (s)."""
    dxs = np.asarray(dxs, dtype=float)
    plants = [_plant(params, dx) for dx in dxs]
    return {
        "dx": dxs,
        "omega_max": np.array([plant.omega_max for plant in plants]),
        "dt_limit": np.array([plant.stability_limit("rk4") for plant in plants]),
        "dt_estimate": np.array([rk4_stability_estimate(params, dx) for dx in dxs]),
    }


def _drift(plant, t_end: float, w_tip: float) -> tuple[float, float]:
    """(relative energy change at t_end, relative FD-vs-exact initial energy)."""
    p = plant.params
    y0 = plant.initial_state(0.0, 0.0, w0=tip_load_shape(p, w_tip))
    n_steps = int(round(t_end / plant.config.solver.dt))
    _, Y = plant.simulate(y0, t_end, every=n_steps)
    E = plant.energy(Y)
    exact = 1.5 * p.EI * w_tip**2 / p.L**3
    return float((E[-1] - E[0]) / E[0]), float((E[0] - exact) / exact)


def energy_drift_vs_dt(
    params: BeamParams = PAPER_BEAM, dx: float = 0.1, dts=(4e-4, 2e-4, 1e-4, 5e-5),
    t_end: float = 2.0, w_tip: float = 0.05,
) -> dict[str, np.ndarray]:
    """RK4 energy drift over ``t_end`` (s) at fixed dx (m) for several dt (s).

    Returns ``dt``, ``drift`` (signed relative change of the discrete energy) and ``rate``
    (observed order in dt, expected 5 while omega_max dt is small).
    """
    dts = np.asarray(dts, dtype=float)
    drift = np.array([_drift(_plant(params, dx, dt), t_end, w_tip)[0] for dt in dts])
    return {"dx": np.float64(dx), "dt": dts, "drift": drift, "rate": observed_rates(dts, np.abs(drift))}


def energy_drift_vs_dx(
    params: BeamParams = PAPER_BEAM, dxs=DX_STUDY, cfl: float | None = 0.25, dt: float | None = None,
    t_end: float = 2.0, w_tip: float = 0.05,
) -> dict[str, np.ndarray]:
    """RK4 energy drift over ``t_end`` for several dx, at ``dt = cfl * limit(dx)`` or a fixed dt.

    Returns ``dx``, ``dt``, ``drift`` (signed relative change), ``rate`` (observed order of
    |drift| in dx) and ``e0_err`` (relative error of the FD energy of the initial field
    against the exact ``3 EI w_tip^2 / (2 L^3)``: the quadrature's consistency, O(dx^2)).
    Grids whose limit is below a fixed dt are skipped.
    """
    rows = []
    for dx in dxs:
        step = cfl * _plant(params, dx).stability_limit("rk4") if dt is None else dt
        try:
            plant = _plant(params, dx, step)
        except ValueError:
            continue
        rows.append((dx, step, *_drift(plant, t_end, w_tip)))
    a = np.array(rows)
    return {"dx": a[:, 0], "dt": a[:, 1], "drift": a[:, 2], "rate": observed_rates(a[:, 0], np.abs(a[:, 2])),
            "e0_err": a[:, 3]}


def ivp_cost(
    params: BeamParams = PAPER_BEAM, dx: float = 0.025, t_end: float = 1.0,
    methods=("DOP853", "Radau"), rtol: float = 1e-8, atol: float = 1e-10, w_tip: float = 0.05,
) -> dict[str, list]:
    """Cost of ``solve_ivp`` methods on free vibration (implicit ones get the sparse Jacobian).

    Returns lists ``method``, ``nfev``, ``n_steps``, ``seconds`` and ``drift`` and the
    ``tip_err`` (m) against an RK4 reference at a tenth of the stability limit.
    """
    ref = _plant(params, dx, 0.1 * _plant(params, dx).stability_limit())
    y0 = ref.initial_state(0.0, 0.0, w0=tip_load_shape(params, w_tip))
    dt = ref.config.solver.dt
    n_steps = int(round(t_end / dt))
    _, Yr = ref.simulate(y0, n_steps * dt, every=n_steps)
    t_end = n_steps * dt
    A = ref.linear_operator_sparse
    out: dict[str, list] = {k: [] for k in ("method", "nfev", "n_steps", "seconds", "drift", "tip_err")}
    for m in methods:
        kw = {"jac": A} if m in ("Radau", "BDF", "LSODA") else {}
        t0 = time.perf_counter()
        sol = solve_ivp(lambda t, y: A @ y, (0.0, t_end), y0, method=m, rtol=rtol, atol=atol, **kw)
        sec = time.perf_counter() - t0
        E = ref.energy(sol.y[:, [0, -1]])
        out["method"].append(m)
        out["nfev"].append(int(sol.nfev))
        out["n_steps"].append(int(sol.t.size - 1))
        out["seconds"].append(sec)
        out["drift"].append(float((E[1] - E[0]) / E[0]))
        out["tip_err"].append(float(abs(sol.y[ref.n, -1] - Yr[ref.n, -1])))
    return out


def summary(params: BeamParams = PAPER_BEAM) -> dict[str, dict]:
    """All quick studies (no ``ivp_cost``) as one dict, for ``flexmodal converge``; ~1 s."""
    return {
        "free_hub": frequency_convergence(params),
        "clamped": frequency_convergence(params, clamped=True),
        "stability": stability_table(params),
        "energy_vs_dt": energy_drift_vs_dt(params),
        "energy_vs_dx": energy_drift_vs_dx(params, cfl=0.25),
    }


def _fmt_freq(res: dict, title: str) -> str:
    k = res["exact"].size
    lines = [title, "exact omega (rad/s): " + " ".join(f"{w:.6g}" for w in res["exact"])]
    lines.append(f"{'dx (m)':>8} | " + " ".join(f"{'err w' + str(i + 1):>10}" for i in range(k)))
    for j, dx in enumerate(res["dx"]):
        lines.append(f"{dx:8.4g} | " + " ".join(f"{e:10.3e}" for e in res["rel_err"][j]))
        if j:
            lines.append(f"{'rate':>8} | " + " ".join(f"{r:10.3f}" for r in res["rate"][j - 1]))
    return "\n".join(lines)


def main(with_ivp: bool = True) -> None:
    """Print the tables of ``docs/fd-plant.md`` (``with_ivp=False`` skips the ~1 min solve_ivp costs)."""
    print(_fmt_freq(frequency_convergence(), "Free-hub frequencies: relative error (omega_fd - exact)/exact"))
    print()
    print(_fmt_freq(frequency_convergence(clamped=True), "Clamped frequencies: relative error"))
    print()
    st = stability_table()
    print("RK4 stability limit: dt_max = 2 sqrt(2)/omega_max vs (sqrt(2)/2) dx^2 sqrt(rho/EI)")
    print(f"{'dx (m)':>8} | {'omega_max':>10} | {'dt_max (s)':>10} | {'estimate':>10} | ratio")
    for dx, w, lim, est in zip(st["dx"], st["omega_max"], st["dt_limit"], st["dt_estimate"], strict=True):
        print(f"{dx:8.4g} | {w:10.4g} | {lim:10.4e} | {est:10.4e} | {lim / est:.4f}")
    print()
    ed = energy_drift_vs_dt()
    print(f"Energy drift over 2 s vs dt, dx = {float(ed['dx']):g} m (tip-load release, RK4)")
    for j, (dt, d) in enumerate(zip(ed["dt"], ed["drift"], strict=True)):
        rate = f"{ed['rate'][j - 1]:.2f}" if j else ""
        print(f"  dt={dt:9.3e} s  drift={d: .3e}  rate={rate}")
    print()
    for title, kw in (("at dt = 1e-4 s (the paper's step; unstable grids skipped)", {"dt": 1e-4}),
                      ("at dt = 2.5e-5 s", {"dt": 2.5e-5}),
                      ("at dt = 0.25 x stability limit (dt ~ dx^2)", {"cfl": 0.25})):
        ex = energy_drift_vs_dx(**kw)
        print(f"Energy drift over 2 s vs dx, {title}")
        for j, (dx, dt, d, e0) in enumerate(zip(ex["dx"], ex["dt"], ex["drift"], ex["e0_err"], strict=True)):
            rate = f"{ex['rate'][j - 1]:.2f}" if j else ""
            print(f"  dx={dx:7.4g} m  dt={dt:9.3e} s  drift={d: .3e}  rate={rate:>5}  E0 err={e0: .3e}")
        print()
    for dx in (0.025, 0.0125) if with_ivp else ():
        ic = ivp_cost(dx=dx)
        print(f"solve_ivp on 1 s free vibration, dx = {dx} m, rtol 1e-8, atol 1e-10")
        for j, m in enumerate(ic["method"]):
            print(f"  {m:7s} nfev={ic['nfev'][j]:8d} steps={ic['n_steps'][j]:7d} "
                  f"time={ic['seconds'][j]:6.2f} s drift={ic['drift'][j]: .2e} "
                  f"tip err={ic['tip_err'][j]:.1e} m")
        print()


def _cli(argv=None) -> None:
    """``python -m flexmodal.verification.fd_studies [--no-ivp]`` (unknown arguments: usage error, exit 2)."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m flexmodal.verification.fd_studies",
                                     description="Print the FD plant's study tables (docs/fd-plant.md).")
    parser.add_argument("--no-ivp", action="store_true", help="skip the ~1 min solve_ivp comparison")
    main(with_ivp=not parser.parse_args(argv).no_ivp)


if __name__ == "__main__":
    _cli()
