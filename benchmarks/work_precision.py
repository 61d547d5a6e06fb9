"""Work-precision and scaling studies of the paper scenario, and their figures.

``python -m flexmodal.benchmarks.work_precision`` runs both studies (about 4 minutes on 2 cores), saves
the data to ``benchmarks/results/work_precision.json`` and ``benchmarks/results/scaling.json``
and draws ``docs/performance_work_precision.png`` and ``docs/performance_scaling.png``;
``--replot`` only redraws the figures from the saved data.  ``--backend fast --only work-precision``
runs the work-precision points on the compiled path (:mod:`flexmodal.fast`) into
``benchmarks/results/work_precision_fast.json`` (about 1 minute); the figure then shows both paths.

Work precision
    Error in theta(t) and w(L, t) (max over the 2001 samples of the 20 s run) against the
    reference of :data:`benchmarks.cases.REFERENCE` versus the wall time of the whole
    ``simulate()`` call, for the modal plant (N = 4..32, rtol 1e-4..1e-10, atol = rtol/100),
    the FD plant with adaptive DOP853 (dx = 0.1..0.0125, rtol 1e-6 and 1e-8) and the FD
    plant with fixed-step RK4 (dx = 0.1 and 0.05, several dt).  The accuracy of the reference
    itself is estimated by comparing it with N = 48 and with rtol 1e-12.
Scaling
    Wall time, integration time, RHS evaluations and time per evaluation versus N = 2..64
    at rtol 1e-8 (default) and 1e-6.

Each point is the minimum over 3 repeats when one run takes under 2 s, else one run.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .cases import REFERENCE, Context, errors_vs_reference
from .machine import REPO_ROOT, machine_info
from .stats import time_call

__all__ = ["measure", "work_precision_study", "scaling_study", "plot_work_precision", "plot_scaling", "main"]

RESULTS = REPO_ROOT / "benchmarks" / "results"
DOCS = REPO_ROOT / "docs"

MODAL_NS = (4, 8, 16, 32)
MODAL_RTOLS = (1e-4, 1e-6, 1e-8, 1e-10)
FD_DXS = (0.1, 0.05, 0.025, 0.0125)
FD_RTOLS = (1e-6, 1e-8)
#: (dx, dt) of the RK4 points; dx = 0.1, dt = 1e-4 is the paper's setting.
RK4_POINTS = ((0.1, 1e-3), (0.1, 5e-4), (0.1, 2.5e-4), (0.1, 1e-4), (0.05, 5e-4), (0.05, 2.5e-4))
SCALING_NS = (2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64)
SCALING_RTOLS = (1e-8, 1e-6)


def _scenario(t_final: float, plant: str = "modal", *, n_modes: int = 8, dx: float = 0.1,
              rtol: float = 1e-8, method: str = "DOP853", dt: float | None = None):
    from flexmodal.scenario import SolverSettings, paper_scenario

    if method == "rk4":
        solver = SolverSettings(method="rk4", dt=dt)
    else:
        solver = SolverSettings(method=method, rtol=rtol, atol=rtol * 1e-2)
    return paper_scenario(plant=plant, n_modes=n_modes, dx=dx, t_final=t_final, solver=solver)


def measure(scenario, ctx: Context, *, max_repeats: int = 3, cheap_s: float = 2.0,
            backend: str = "numpy") -> dict[str, Any]:
    """Time ``simulate(scenario)`` (cold modes cache) and measure its errors against the reference.

    Parameters
    ----------
    scenario : Scenario
    ctx : Context
        Holds the reference.
    max_repeats : int
        Repeats when a run is cheaper than ``cheap_s`` seconds (otherwise one run).
    cheap_s : float
        Threshold, s.
    backend : str
        ``"numpy"`` or ``"fast"`` (:func:`flexmodal.simulate.simulate`'s ``backend``).

    Returns
    -------
    dict
        ``wall_time_s`` (min), ``integration_time_s`` (min), ``nfev``, ``repeats``,
        ``theta_error``, ``w_tip_error``, ``status``.
    """
    from flexmodal.modes import clamped_modes
    from flexmodal.simulate import simulate

    ref = ctx.reference()
    walls, integ = [], []
    result = None
    while len(walls) < (max_repeats if not walls or walls[0] < cheap_s else 1):
        clamped_modes.cache_clear()
        wall, result = time_call(lambda: simulate(scenario, backend=backend))
        walls.append(wall)
        integ.append(float(result.meta["wall_time_s"]))
    return {"wall_time_s": min(walls), "integration_time_s": min(integ), "nfev": int(result.meta["nfev"]),
            "repeats": len(walls), **errors_vs_reference(result, ref)}


def _run_points(points: Sequence[tuple[dict[str, Any], Callable[[], Any]]], ctx: Context,
                label: str, quiet: bool, backend: str = "numpy") -> list[dict[str, Any]]:
    from flexmodal.progress import Progress

    out = []
    with Progress(len(points), label, quiet=quiet) as prog:
        for meta, make in points:
            out.append({**meta, "backend": backend, **measure(make(), ctx, backend=backend)})
            prog.step(" ".join(f"{k}={v}" for k, v in meta.items()))
    return out


def work_precision_study(ctx: Context | None = None, *, t_final: float = 20.0, quiet: bool = False,
                         quick: bool = False, backend: str = "numpy") -> dict[str, Any]:
    """Run the work-precision study (see the module docstring); JSON-ready data.

    Parameters
    ----------
    ctx : Context, optional
        Shared reference (computed if needed).
    t_final : float
        Horizon, s.
    quiet : bool
        No progress lines.
    quick : bool
        A small subset (for trying the code): N = 4, 8; rtol 1e-6, 1e-8; no RK4 points.
    backend : str
        ``"numpy"`` or ``"fast"`` (then without the reference checks, which are the numpy study's:
        the kernels are compiled, or loaded from the cache, by a short untimed run first).
    """
    ctx = ctx if ctx is not None else Context(t_final=t_final)
    ctx.reference()
    if backend == "fast":
        from flexmodal.simulate import simulate

        for warm in (_scenario(0.01), _scenario(0.001, "fd", method="rk4", dt=1e-4)):
            simulate(warm, backend="fast")
    ns, rtols = ((4, 8), (1e-6, 1e-8)) if quick else (MODAL_NS, MODAL_RTOLS)
    points: list[tuple[dict[str, Any], Callable[[], Any]]] = []
    for n in ns:
        for r in rtols:
            points.append(({"family": "modal", "N": n, "rtol": r},
                           lambda n=n, r=r: _scenario(t_final, n_modes=n, rtol=r)))
    for dx in FD_DXS[:2] if quick else FD_DXS:
        for r in FD_RTOLS:
            points.append(({"family": "fd-dop853", "dx": dx, "rtol": r},
                           lambda dx=dx, r=r: _scenario(t_final, "fd", dx=dx, rtol=r)))
    for dx, dt in () if quick else RK4_POINTS:
        points.append(({"family": "fd-rk4", "dx": dx, "dt": dt},
                       lambda dx=dx, dt=dt: _scenario(t_final, "fd", dx=dx, method="rk4", dt=dt)))
    checks = [] if quick or backend == "fast" else [
        ({"family": "reference-check", "N": 48, "rtol": 1e-10},
         lambda: _scenario(t_final, n_modes=48, rtol=1e-10)),
        ({"family": "reference-check", "N": 64, "rtol": 1e-12},
         lambda: _scenario(t_final, n_modes=64, rtol=1e-12)),
    ]
    rows = _run_points(points + checks, ctx, f"work-precision ({backend})", quiet, backend)
    return {"reference": ctx.reference_record, "t_final": t_final, "machine": machine_info(),
            "points": [r for r in rows if r["family"] != "reference-check"],
            "reference_checks": [r for r in rows if r["family"] == "reference-check"]}


def scaling_study(ctx: Context | None = None, *, t_final: float = 20.0, quiet: bool = False,
                  ns: Sequence[int] = SCALING_NS, rtols: Sequence[float] = SCALING_RTOLS) -> dict[str, Any]:
    """Wall time, integration time, nfev and time per RHS evaluation versus N (modal plant)."""
    ctx = ctx if ctx is not None else Context(t_final=t_final)
    ctx.reference()
    points = [({"family": "modal", "N": n, "rtol": r}, lambda n=n, r=r: _scenario(t_final, n_modes=n, rtol=r))
              for r in rtols for n in ns]
    rows = _run_points(points, ctx, "scaling", quiet)
    for row in rows:
        row["us_per_rhs"] = 1e6 * row["integration_time_s"] / row["nfev"]
    return {"reference": ctx.reference_record, "t_final": t_final, "machine": machine_info(), "points": rows}


# ---- figures ------------------------------------------------------------------------------------
def _axes_pair(title: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 5.6), layout="constrained")
    fig.suptitle(title)
    return plt, fig, axes


def plot_work_precision(data: dict[str, Any],
                        path: str | Path = DOCS / "performance_work_precision.png",
                        fast: dict[str, Any] | None = None) -> Path:
    """Error in theta and w(L) versus wall time (log-log), one line per N / dx, from saved study data.

    ``data`` is the numpy path's study; ``fast`` (optional) the compiled path's, drawn with the same
    colours, solid lines and filled markers (the numpy path's then dashed, hollow markers).
    """
    plt, fig, axes = _axes_pair("Paper scenario (20 s): error against the N=64, rtol 1e-10 reference "
                                "vs wall time of simulate()")
    styles = {"modal": ("o", "Blues"), "fd-dop853": ("s", "Oranges"), "fd-rk4": ("^", "Greens")}
    both = fast is not None
    for study, name in ((data, "numpy"), (fast, "fast")):
        if study is None:
            continue
        pts = [p for p in study["points"] if p.get("theta_error") is not None]
        series: dict[tuple[str, object], list[dict[str, Any]]] = {}
        for p in pts:
            key = (p["family"], p["N"] if p["family"] == "modal" else p["dx"])
            series.setdefault(key, []).append(p)
        keys = sorted(series, key=lambda k: (k[0], float(k[1])))
        for (fam, v) in keys:
            rows = sorted(series[(fam, v)], key=lambda r: r["wall_time_s"])
            marker, cmap = styles[fam]
            same = [k for k in keys if k[0] == fam]
            shade = 0.45 + 0.55 * same.index((fam, v)) / max(1, len(same) - 1)
            if fam != "modal":  # finer grid = darker
                shade = 1.45 - shade
            color = plt.get_cmap(cmap)(shade)
            dts = ", ".join(f"{r['dt']:g}" for r in rows) if fam == "fd-rk4" else ""
            label = {"modal": f"modal N={v} (rtol 1e-4..1e-10)",
                     "fd-dop853": f"FD dx={v} DOP853 (rtol 1e-6, 1e-8)",
                     "fd-rk4": f"FD dx={v} RK4 (dt {dts})"}[fam]
            if both:
                label = f"{name}: {label}"
            numpy_style = name == "numpy" and both
            line = ":" if fam == "fd-rk4" else ("--" if fam != "modal" or numpy_style else "-")
            if both:
                line = "--" if name == "numpy" else "-"
            for ax, err in zip(axes, ("theta_error", "w_tip_error"), strict=True):
                ax.loglog([r["wall_time_s"] for r in rows], [max(r[err], 1e-16) for r in rows], marker + line,
                          color=color, label=label, mfc="none" if numpy_style else color,
                          lw=0.9 if numpy_style else 1.4, alpha=0.75 if numpy_style else 1.0)
        paper = [p for p in pts if p["family"] == "fd-rk4" and p["dx"] == 0.1 and p["dt"] == 1e-4]
        for ax, err in zip(axes, ("theta_error", "w_tip_error"), strict=True):
            for p in paper:
                ax.annotate(f"FD paper setting ({name})\n(dx 0.1, dt 1e-4, RK4)" if both else
                            "FD paper setting\n(dx 0.1, dt 1e-4, RK4)", (p["wall_time_s"], p[err]),
                            textcoords="offset points", xytext=(-120, 30 if name == "fast" and both else 10),
                            fontsize=8,
                            arrowprops={"arrowstyle": "->", "lw": 0.6})
    for ax, err, unit in zip(axes, ("theta_error", "w_tip_error"), ("rad", "m"), strict=True):
        ax.set_xlabel("wall time of simulate(), s")
        ax.set_ylabel(f"max |{'theta' if err == 'theta_error' else 'w(L)'} - reference|, {unit}")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].axvline(0.2, color="k", lw=0.8, ls="--")
    axes[0].axhline(1e-6, color="k", lw=0.8, ls="--")
    axes[0].text(0.21, 1.5e-6, "target: 0.2 s, 1e-6 rad", fontsize=8)
    if both:
        axes[0].axvline(0.02, color="k", lw=0.8, ls="-.")
        axes[0].text(0.021, 4e-6, "fast-path target: 20 ms", fontsize=8)
    checks = data.get("reference_checks", [])
    floor = max((c["theta_error"] for c in checks if c.get("theta_error")), default=None)
    if floor:
        axes[0].axhline(floor, color="0.5", lw=0.8, ls=":")
        axes[0].text(axes[0].get_xlim()[0] * 1.1, floor * 1.4, "reference accuracy (N=48 vs N=64)",
                     fontsize=8, color="0.4")
    floor_w = max((c["w_tip_error"] for c in checks if c.get("w_tip_error")), default=None)
    if floor_w:
        axes[1].axhline(floor_w, color="0.5", lw=0.8, ls=":")
        axes[1].text(axes[1].get_xlim()[0] * 1.1, floor_w * 1.1, "N=48 vs N=64 (reference accuracy ~ this)",
                     fontsize=8, color="0.4")
    handles, labels = axes[1].get_legend_handles_labels()
    title = "along a line: tolerance (modal, FD DOP853) or dt (FD RK4)"
    if both:
        title += "; dashed, hollow: numpy path; solid, filled: compiled fast path"
    fig.legend(handles, labels, loc="outside lower center", ncol=3 if both else 4, fontsize=7,
               title=title, title_fontsize=7)

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_scaling(data: dict[str, Any], path: str | Path = DOCS / "performance_scaling.png") -> Path:
    """Wall and integration time versus N (left) and time per RHS evaluation and nfev (right)."""
    plt, fig, axes = _axes_pair("Paper scenario (20 s) on the modal plant: cost vs number of modes N")
    ax2 = axes[1].twinx()
    by_rtol: dict[float, list[dict[str, Any]]] = {}
    for p in data["points"]:
        by_rtol.setdefault(p["rtol"], []).append(p)
    for i, (rtol, rows) in enumerate(sorted(by_rtol.items())):
        rows = sorted(rows, key=lambda r: r["N"])
        n = [r["N"] for r in rows]
        c = f"C{i}"
        axes[0].loglog(n, [r["wall_time_s"] for r in rows], "o-", color=c,
                       label=f"whole simulate(), rtol {rtol:g}")
        axes[0].loglog(n, [r["integration_time_s"] for r in rows], "o--", color=c, alpha=0.6,
                       label=f"build + integrate (no signal collection), rtol {rtol:g}")
        axes[1].semilogx(n, [r["us_per_rhs"] for r in rows], "o-", color=c,
                         label=f"us per RHS, rtol {rtol:g}")
        ax2.semilogx(n, [r["nfev"] for r in rows], "x:", color=c, label=f"nfev, rtol {rtol:g}")
    axes[0].axhline(0.2, color="k", lw=0.8, ls="--")
    axes[0].set_ylabel("wall time, s")
    axes[1].set_ylabel("integration time / nfev, us")
    ax2.set_ylabel("RHS evaluations (x markers)")
    ns = sorted({p["N"] for p in data["points"]})
    for ax in axes:
        ax.set_xticks(ns, [str(n) for n in ns], minor=False)
        ax.set_xticks([], minor=True)
        ax.set_xlabel("number of modes N")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    ax2.legend(fontsize=8, loc="lower right")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: run both studies (or only replot), save the data and figures."""
    parser = argparse.ArgumentParser(prog="python -m flexmodal.benchmarks.work_precision",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--replot", action="store_true", help="only redraw the figures from the saved data")
    parser.add_argument("--only", choices=("work-precision", "scaling"), default=None, help="run one study")
    parser.add_argument("--quick", action="store_true", help="small work-precision subset; N <= 8 scaling")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    parser.add_argument("--backend", choices=("numpy", "fast"), default="numpy",
                        help="path of the work-precision points (fast: into work_precision_fast.json)")
    parser.add_argument("--results", type=Path, default=RESULTS, help="data folder")
    parser.add_argument("--docs", type=Path, default=DOCS, help="figure folder")
    args = parser.parse_args(argv)
    from flexmodal.heap import keep_freed_memory

    keep_freed_memory()  # as `flexmodal bench` (the command line) does
    wp_file, sc_file = args.results / "work_precision.json", args.results / "scaling.json"
    wp_fast = args.results / "work_precision_fast.json"
    if not args.replot:
        args.results.mkdir(parents=True, exist_ok=True)
        ctx = Context(dict(REFERENCE))
        if args.only in (None, "work-precision"):
            data = work_precision_study(ctx, quiet=args.quiet, quick=args.quick, backend=args.backend)
            (wp_fast if args.backend == "fast" else wp_file).write_text(
                json.dumps(data, indent=1, allow_nan=False) + "\n")
        if args.only in (None, "scaling") and args.backend == "numpy":
            ns = (2, 4, 8) if args.quick else SCALING_NS
            data = scaling_study(ctx, quiet=args.quiet, ns=ns)
            sc_file.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n")
    written = []
    if wp_file.exists():
        fast = json.loads(wp_fast.read_text()) if wp_fast.exists() else None
        written.append(plot_work_precision(json.loads(wp_file.read_text()),
                                           args.docs / "performance_work_precision.png", fast=fast))
    if sc_file.exists():
        written.append(plot_scaling(json.loads(sc_file.read_text()), args.docs / "performance_scaling.png"))
    print("written: " + ", ".join(str(p) for p in written))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
