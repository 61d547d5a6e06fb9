"""The registered controllers side by side on the paper scenario (``flexmodal compare``), plus the
python-control linearisation spectra of each (``docs/controllers.md``).

:func:`run_comparison` simulates every controller of :data:`COMPARED` on the paper scenario (same
disturbances, theta_d, initial state; the barrier controllers' bounds are the paper's
B1 = 0.301 rad, B2 = 0.02 m) at N = 8, 16, 32 modes and tabulates: settling time of theta (2 %
band of the step), peak and RMS of abs(w(L)), the smallest margins B1 - max abs(theta - theta_d)
and B2 - max abs(w(L)) (for every controller, whether it enforces them or not), peak and RMS of
each input (and of int abs(u) dx for u), what it measures, and which of its claims the checker
proves.  :func:`linearised_spectra` linearises each closed loop with
:func:`flexmodal.linearize.closed_loop_nlsys` (``control.linearize``) at its equilibrium.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np

__all__ = ["COMPARED", "RESULTS", "run_one", "run_comparison", "linearised_spectra", "table", "write",
           "figure_data", "figures", "SPECTRA", "main"]

#: Controllers compared (registry names), in table order.
COMPARED: tuple[str, ...] = ("paper", "paper_no_u", "boundary_pd", "boundary_pd_shear", "boundary_pd_damped",
                             "boundary_barrier")
#: Saved comparison (full run), read by :mod:`flexmodal.derivation.controllers_report`.
RESULTS = Path(__file__).resolve().parents[1] / "docs" / "controllers" / "compare.json"
#: Saved python-control linearisation spectra.
SPECTRA = Path(__file__).resolve().parents[1] / "docs" / "controllers" / "linearised.json"
#: Output sampling of the saved figure data, s.
_FIG_DT = 0.02


def _scenario(name: str, n_modes: int, t_final: float):
    from flexmodal.controllers import get_controller
    from flexmodal.scenario import paper_scenario

    cls = get_controller(name)
    sc = paper_scenario(controller=name, gains=cls.Gains(), n_modes=n_modes, t_final=t_final)
    if cls.solver_method is not None:
        sc = replace(sc, solver=replace(sc.solver, method=cls.solver_method))
    return sc


def run_one(name: str, n_modes: int, t_final: float = 20.0) -> tuple[dict, object]:
    """Simulate one controller on the paper scenario; return (metrics, result)."""
    from flexmodal.simulate import simulate

    sc = _scenario(name, n_modes, t_final)
    r = simulate(sc)
    s = r.signals
    t, e, wL = s["t"], s["theta"] - sc.theta_d, s["w_tip"]
    band = 0.02 * abs(sc.initial.theta - sc.theta_d)
    out = np.nonzero(np.abs(e) > band)[0]
    settle = None if out.size and out[-1] == t.size - 1 else float(t[out[-1] + 1] if out.size else 0.0)
    rms = lambda v: float(np.sqrt(np.trapezoid(v**2, t) / (t[-1] - t[0])))  # noqa: E731
    B1, B2 = sc.bounds.B1, sc.bounds.B2
    m = {"controller": name, "n_modes": n_modes, "t_final": float(t[-1]), "status": r.status,
         "settling_time_s": settle, "w_L_peak": float(np.abs(wL).max()), "w_L_rms": rms(wL),
         "margin_B1": float(B1 - np.abs(e).max()), "margin_B2": float(B2 - np.abs(wL).max()),
         "inputs": {}, "nfev": int(r.meta["nfev"]), "wall_time_s": float(r.meta["wall_time_s"])}
    for k in ("u0", "uL"):
        if k in s:
            m["inputs"][k] = {"peak": float(np.abs(s[k]).max()), "rms": rms(s[k])}
    if "u" in s:
        iu = _int_abs(s)
        m["inputs"]["int_abs_u"] = {"peak": float(iu.max()), "rms": rms(iu)}
    return m, r


def _int_abs(s) -> np.ndarray:
    """int abs(u) dx by the trapezoid rule over the field nodes x_nodes (N/m * m = N)."""
    x = s["x_nodes"]
    return np.trapezoid(np.abs(s["u"]), x, axis=1)


def figure_data(name: str, r, x_points: int = 26) -> dict:
    """theta, w(L), inputs on a 20 ms grid and w(x, t) on ``x_points`` points (for the figures)."""
    s = r.signals
    t = s["t"]
    keep = np.arange(0, t.size, max(1, int(round(_FIG_DT / (t[1] - t[0])))))
    xo = s["x_out"]
    cols = np.linspace(0, xo.size - 1, x_points).round().astype(int)
    out = {"t": t[keep].tolist(), "theta": s["theta"][keep].tolist(), "w_L": s["w_tip"][keep].tolist(),
           "x": xo[cols].tolist(), "w": s["w"][np.ix_(keep, cols)].round(9).tolist()}
    for k in ("u0", "uL"):
        if k in s:
            out[k] = s[k][keep].tolist()
    if "u" in s:
        out["int_abs_u"] = _int_abs(s)[keep].tolist()
    return {name: out}


def _proofs(name: str) -> dict:
    from flexmodal.derivation.checks import claims_by_id

    from flexmodal.controllers import get_controller

    by_id = claims_by_id()
    out = []
    for cid in get_controller(name).claims:
        c = by_id.get(cid)
        if c is not None:
            out.append({"id": cid, "holds": bool(c.holds), "conditions": list(c.conditions)})
    return {"claims": out, "n_hold": sum(c["holds"] for c in out), "n": len(out)}


def run_comparison(quick: bool = False, progress=None) -> dict:
    """The comparison: full (20 s, N = 8, 16, 32) or quick (1 s, N = 8, 16)."""
    from flexmodal.controllers import get_controller

    t_final, Ns = (1.0, (8, 16)) if quick else (20.0, (8, 16, 32))
    runs, figs = [], {}
    for name in COMPARED:
        for N in Ns:
            if progress:
                progress(f"{name} N = {N}")
            m, r = run_one(name, N, t_final)
            runs.append(m)
            if N == 16:
                figs.update(figure_data(name, r))
    ctl = {name: {"measures": [str(s) for s in get_controller(name).measures],
                  "inputs": list(get_controller(name).inputs), **_proofs(name)} for name in COMPARED}
    return {"quick": quick, "t_final": t_final, "n_modes": list(Ns), "runs": runs, "controllers": ctl,
            "figures": figs}


def linearised_spectra(controllers=COMPARED, n_modes=(8, 16, 32, 64), zero_tol: float = 1e-8) -> dict:
    """Largest real part (1/s) of the python-control linearisation of each closed loop, per N.

    The PD-type loops are linearised at theta = theta_d, w = 0 without disturbances (their
    equilibrium; they are affine, so A does not depend on the point); the observer-based ones under
    the constant disturbances d0 = dL = 0.2 with the estimates equal to them.  Zero eigenvalues (the
    paper's field-observer directions the modal plant cannot see) are dropped and counted.
    """
    import control

    from flexmodal.linearize import closed_loop_nlsys, equilibrium
    from flexmodal.simulate import build_plant

    out: dict = {}
    for name in controllers:
        out[name] = {}
        for N in n_modes:
            sc = _scenario(name, N, 1.0)
            dist = {"d0": 0.0, "dL": 0.0} if name.startswith("boundary_pd") else {}
            sys, loop = closed_loop_nlsys(sc, build_plant(sc), **dist)
            xeq = equilibrium(loop)
            res = float(np.abs(loop.rhs(0.0, xeq)).max())
            ev = np.linalg.eigvals(np.asarray(control.linearize(sys, xeq, []).A))
            nz = ev[np.abs(ev) >= zero_tol]
            top = nz[np.argmax(nz.real)]
            upper = nz[nz.imag >= 0]  # one of each conjugate pair
            slow = upper[np.argsort(-upper.real)[:3]]
            out[name][str(N)] = {"max_real": float(top.real), "imag": float(abs(top.imag)),
                                 "slowest": [[float(z.real), float(z.imag)] for z in slow],
                                 "n_zero": int(ev.size - nz.size), "n_states": int(ev.size),
                                 "equilibrium_residual": res}
    return out


def table(study: dict) -> str:
    """The comparison as a plain-text table."""
    head = (f"{'controller':<20} {'N':>3} {'status':<16} {'settle s':>8} {'|wL| pk':>8} {'|wL| rms':>8} "
            f"{'mB1 rad':>9} {'mB2 m':>9}  inputs (peak / rms)")
    lines = [head, "-" * len(head)]
    for m in study["runs"]:
        st = "-" if m["settling_time_s"] is None else f"{m['settling_time_s']:.2f}"
        inp = "; ".join(f"{k} {v['peak']:.3g}/{v['rms']:.3g}" for k, v in m["inputs"].items())
        lines.append(f"{m['controller']:<20} {m['n_modes']:>3} {m['status']:<16} {st:>8} "
                     f"{m['w_L_peak']:8.4f} "
                     f"{m['w_L_rms']:8.4f} {m['margin_B1']:9.2e} {m['margin_B2']:9.2e}  {inp}")
    lines.append("")
    for name, c in study["controllers"].items():
        lines.append(f"{name}: measures {', '.join(c['measures'])}; claims hold {c['n_hold']}/{c['n']}")
    return "\n".join(lines)


def figures(study: dict, out_dir: Path) -> list[Path]:
    """``compare_signals.png`` (theta, w(L), u0, uL per controller on shared axes) and
    ``compare_field.png`` (w(x, t) per controller, one colour scale), from the saved study."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    figs = study["figures"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for name, d in figs.items():
        t = np.asarray(d["t"])
        for ax, key in zip(axes.flat, ("theta", "w_L", "u0", "uL"), strict=True):
            if key in d:
                ax.plot(t, d[key], label=name, lw=1)
    for ax, lab in zip(axes.flat, ("theta (rad)", "w(L) (m)", "u0 (N m)", "uL (N)"), strict=True):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    axes[1, 1].set_yscale("symlog", linthresh=1.0)
    axes[1, 0].set_yscale("symlog", linthresh=1.0)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    p1 = out_dir / "compare_signals.png"
    fig.savefig(p1, dpi=90)
    plt.close(fig)
    names = list(figs)
    vmax = max(float(np.abs(np.asarray(d["w"])).max()) for d in figs.values()) or 1.0
    fig, axes = plt.subplots(1, len(names), figsize=(2.6 * len(names), 3.4), sharey=True)
    for ax, name in zip(np.atleast_1d(axes), names, strict=True):
        d = figs[name]
        im = ax.pcolormesh(d["x"], d["t"], np.asarray(d["w"]), vmin=-vmax, vmax=vmax, cmap="RdBu_r",
                           shading="auto")
        ax.set_title(name, fontsize=8)
        ax.set_xlabel("x (m)")
    np.atleast_1d(axes)[0].set_ylabel("t (s)")
    fig.colorbar(im, ax=axes, label="w(x, t) (m)")
    p2 = out_dir / "compare_field.png"
    fig.savefig(p2, dpi=90)
    plt.close(fig)
    return [p1, p2]


def write(study: dict, path: Path) -> Path:
    """Save the study as JSON."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(study, indent=1) + "\n", encoding="utf-8")
    return path


def main(argv: list[str] | None = None) -> int:
    """``python -m flexmodal.verification.compare [--quick] [--spectra]``: write the saved results."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m flexmodal.verification.compare")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--spectra", action="store_true", help="write the linearised spectra only")
    p.add_argument("--figures", action="store_true", help="draw the figures from the saved study only")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    if a.figures:
        study = json.loads(Path(a.out or RESULTS).read_text(encoding="utf-8"))
        print("wrote " + ", ".join(str(q) for q in figures(study, Path(a.out or RESULTS).parent)))
        return 0
    if a.spectra:
        print(f"wrote {write(linearised_spectra(), Path(a.out or SPECTRA))}")
        return 0
    study = run_comparison(quick=a.quick, progress=lambda s: print(s, flush=True))
    print(table(study))
    print(f"wrote {write(study, Path(a.out or RESULTS))}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
