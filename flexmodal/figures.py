"""The paper's Figures 2-11, drawn from a saved :class:`~flexmodal.results.SimulationResult`.

Same quantities and panels as the paper: disturbance estimates (2) and their errors (3),
the distributed disturbance and its estimate (4) and error (5), joint angle and rate (6),
deflection and its rate over (x, t) (7), u0 and uL (8), u(x, t) (9), the margins
B1 - |e1| and B2 - |e2| (10) and B3(x) - |e3(x)| (11).  Surfaces are 3-D like the paper's.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .results import SimulationResult, load_result  # noqa: E402

__all__ = ["make_figures", "FIGURES"]

#: Figure number -> file stem.
FIGURES = {2: "fig02_boundary_estimates", 3: "fig03_boundary_errors", 4: "fig04_distributed_estimate",
           5: "fig05_distributed_error", 6: "fig06_angle", 7: "fig07_deflection", 8: "fig08_boundary_inputs",
           9: "fig09_distributed_input", 10: "fig10_margins_B1_B2", 11: "fig11_margin_B3"}


def _thin(t: np.ndarray, n: int = 200) -> np.ndarray:
    return np.unique(np.linspace(0, t.size - 1, min(n, t.size)).astype(int))


def _surface(ax, x, t, Z, zlabel: str, title: str) -> None:
    idx = _thin(t)
    X, T = np.meshgrid(x, t[idx])
    ax.plot_surface(X, T, Z[idx], cmap="viridis", linewidth=0, antialiased=True, rcount=100, ccount=60)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("t (s)")
    ax.set_zlabel(zlabel)
    ax.set_title(title, fontsize=10)


def _pair(title_a, title_b):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    axes[0].set_title(title_a, fontsize=10)
    axes[1].set_title(title_b, fontsize=10)
    for ax in axes:
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3)
    return fig, axes


def _surface_pair(title_a, title_b):
    fig = plt.figure(figsize=(12, 5), constrained_layout=True)
    return fig, fig.add_subplot(1, 2, 1, projection="3d"), fig.add_subplot(1, 2, 2, projection="3d")


def make_figures(result: SimulationResult | str | Path, out_dir: str | Path) -> list[Path]:
    """Write Figures 2-11 as PNG files into ``out_dir``; returns their paths."""
    if not isinstance(result, SimulationResult):
        result = load_result(result)
    s = result.signals
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t, xo, xn = s["t"], s["x_out"], s["x_nodes"]
    theta_d = result.meta.get("scenario", {}).get("theta_d", np.nan)
    tag = f" [{result.meta.get('plant', '')}" + (f", N={result.meta['n_modes']}" if result.meta.get("n_modes")
                                                  else "") + "]"
    paths = []

    def save(fig, num):
        p = out / f"{FIGURES[num]}.png"
        fig.suptitle(f"Figure {num}{tag}", fontsize=11)
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)

    fig, (a, b) = _pair("(a) estimation of d0", "(b) estimation of dL")
    a.plot(t, s["d0"], "-", label="d0")
    a.plot(t, s["d0_hat"], "--", label="d0 estimate")
    a.set_ylabel("d0 (N m)")
    b.plot(t, s["dL"], "-", label="dL")
    b.plot(t, s["dL_hat"], "--", label="dL estimate")
    b.set_ylabel("dL (N)")
    a.legend()
    b.legend()
    save(fig, 2)

    fig, (a, b) = _pair("(a) estimation error of d0", "(b) estimation error of dL")
    a.plot(t, s["d0_tilde"])
    a.set_ylabel("d0 - d0 estimate (N m)")
    b.plot(t, s["dL_tilde"])
    b.set_ylabel("dL - dL estimate (N)")
    save(fig, 3)

    fig, a, b = _surface_pair("", "")
    _surface(a, xn, t, s["d"], "d (N/m)", "(a) disturbance d(x,t)")
    _surface(b, xn, t, s["d_hat"], "estimate (N/m)", "(b) estimation of d(x,t)")
    save(fig, 4)

    fig = plt.figure(figsize=(7, 5), constrained_layout=True)
    _surface(fig.add_subplot(projection="3d"), xn, t, s["d_tilde"], "error (N/m)",
             "estimation error of d(x,t)")
    save(fig, 5)

    fig, (a, b) = _pair("(a) joint angle regulation", "(b) joint angular speed")
    a.plot(t, s["theta"], label="theta")
    a.axhline(theta_d, color="k", ls=":", label="theta_d")
    a.set_ylabel("theta (rad)")
    a.legend()
    b.plot(t, s["theta_dot"])
    b.set_ylabel("theta_dot (rad/s)")
    save(fig, 6)

    fig, a, b = _surface_pair("", "")
    _surface(a, xo, t, s["w"], "w (m)", "(a) elastic deflection w(x,t)")
    _surface(b, xo, t, s["w_t"], "w_t (m/s)", "(b) deflection speed w_t(x,t)")
    save(fig, 7)

    fig, (a, b) = _pair("(a) control input u0", "(b) control input uL")
    a.plot(t, s["u0"])
    a.set_ylabel("u0 (N m)")
    b.plot(t, s["uL"])
    b.set_ylabel("uL (N)")
    save(fig, 8)

    fig = plt.figure(figsize=(7, 5), constrained_layout=True)
    _surface(fig.add_subplot(projection="3d"), xn, t, s["u"], "u (N/m)", "distributed control u(x,t)")
    save(fig, 9)

    fig, (a, b) = _pair("(a) B1 - |e1|", "(b) B2 - |e2|")
    a.plot(t, s["margin_B1"])
    a.set_ylabel("B1 - |theta - theta_d| (rad)")
    b.plot(t, s["margin_B2"])
    b.set_ylabel("B2 - |w(L)| (m)")
    save(fig, 10)

    fig = plt.figure(figsize=(7, 5), constrained_layout=True)
    _surface(fig.add_subplot(projection="3d"), xo, t, s["margin_B3_out"], "margin (m)",
             "B3(x) - |e3(x)|")
    save(fig, 11)
    return paths
