"""The paper's Figures 2-11, drawn from a saved :class:`~flexmodal.results.SimulationResult`.

Every controller gets the same kinds of figures for the signals its results hold; a figure whose
signals are absent (e.g. the estimates of a controller without an observer, or u(x, t) when it
drives no distributed force) is skipped, not drawn empty.  For the paper's controller these are
exactly Figures 2-11; for the others the titles name the controller instead of the figure number.

Same quantities and panels as the paper: disturbance estimates (2) and their errors (3),
the distributed disturbance and its estimate (4) and error (5), joint angle and rate (6),
deflection and its rate over (x, t) (7), u0 and uL (8), u(x, t) (9), the margins
B1 - |e1| and B2 - |e2| (10) and B3(x) - |e3(x)| (11).  Surfaces are 3-D like the paper's.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .results import SimulationResult, load_result  # noqa: E402

__all__ = ["make_figures", "FIGURES", "figure_tag", "MODAL_SPAN_NOTE"]

#: Figure number -> file stem.
FIGURES = {2: "fig02_boundary_estimates", 3: "fig03_boundary_errors", 4: "fig04_distributed_estimate",
           5: "fig05_distributed_error", 6: "fig06_angle", 7: "fig07_deflection", 8: "fig08_boundary_inputs",
           9: "fig09_distributed_input", 10: "fig10_margins_B1_B2", 11: "fig11_margin_B3"}


def _thin(t: np.ndarray, n: int = 200) -> np.ndarray:
    return np.unique(np.linspace(0, t.size - 1, min(n, t.size)).astype(int))


#: Note on Figures 4(b) and 5 of a modal run (docs/closed-loop.md, "truncation").
MODAL_SPAN_NOTE = ("d_hat(x) is not d(x): the part of the estimate outside the span of the N plant modes "
                   "is invisible to the plant\n(no generalised force) so the observer never corrects it; "
                   "the plant-visible part converges (docs/closed-loop.md)")


def figure_tag(meta: dict) -> str:
    """What each figure's title names about the run: ``modal, N=8`` or ``fd, dx=0.05 m``."""
    plant = meta.get("plant", "")
    dx = meta.get("scenario", {}).get("dx")
    if meta.get("n_modes"):
        return f"{plant}, N={meta['n_modes']}"
    if plant == "fd" and dx is not None:
        return f"{plant}, dx={dx:g} m"
    return plant


def _surface(ax, x, t, Z, zlabel: str, title: str) -> None:
    idx = _thin(t)
    X, T = np.meshgrid(x, t[idx])
    Zs = Z[idx]
    peak = float(np.nanmax(np.abs(Zs))) if Zs.size else 0.0
    k = int(np.floor(np.log10(peak))) if peak > 0 and np.isfinite(peak) else 0
    if not -2 <= k <= 3:  # short tick labels: plot in units of 10^k and say so in the label
        Zs = Zs / 10.0**k
        zlabel = zlabel.replace("(", f"($10^{{{k}}}$ ", 1)
    ax.plot_surface(X, T, Zs, cmap="viridis", linewidth=0, antialiased=True, rcount=100, ccount=60)
    ax.set_xlabel("x (m)", labelpad=6)
    ax.set_ylabel("t (s)", labelpad=6)
    ax.zaxis.set_major_locator(matplotlib.ticker.MaxNLocator(5))
    ax.set_zlabel(zlabel, labelpad=12)
    ax.set_box_aspect(None, zoom=0.88)  # room for the z label outside the tick labels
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


def make_figures(result: SimulationResult | str | Path, out_dir: str | Path, writer=None) -> list[Path]:
    """Write Figures 2-11 as PNG files into ``out_dir``; returns their paths.

    ``writer`` (a :class:`flexmodal.output.OutputFolder`) writes each file atomically and records
    it in the folder's manifest; without it the files are written directly."""
    if not isinstance(result, SimulationResult):
        result = load_result(result)
    s = result.signals
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t, xo, xn = s["t"], s["x_out"], s["x_nodes"]
    theta_d = result.meta.get("scenario", {}).get("theta_d", np.nan)
    plant = result.meta.get("plant", "")
    tag = f" [{figure_tag(result.meta)}]"
    paper = result.meta.get("controller", "paper") == "paper"
    paths = []

    def save(fig, num):
        p = out / f"{FIGURES[num]}.png"
        head = f"Figure {num}" if paper else f"{result.meta.get('controller')} controller"
        fig.suptitle(f"{head}{tag}", fontsize=11)
        if writer is not None:
            writer.write_with(p.name, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
        else:
            fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)

    def lines(panels):
        """Two time-series panels: each (title, y label, [(signal, style, legend label), ...])."""
        fig, axes = _pair(panels[0][0], panels[1][0])
        for ax, (_, ylabel, curves) in zip(axes, panels, strict=True):
            for name, style, label in curves:
                ax.plot(t, s[name], style, label=label)
            ax.set_ylabel(ylabel)
            if any(label for _, _, label in curves):
                ax.legend()
        return fig, axes

    def surfaces(num, panels, single=False, note=None):
        """3-D surface panels: each (x grid, signal, z label, title); ``note`` under the panels."""
        if single:
            fig = plt.figure(figsize=(7.5, 5.5 if note else 5), constrained_layout=True)
            axes = [fig.add_subplot(projection="3d")]
        else:
            fig, *axes = _surface_pair("", "")
        for ax, (xg, name, zlabel, title) in zip(axes, panels, strict=True):
            _surface(ax, xg, t, s[name], zlabel, title)
        if note:
            fig.supxlabel(note, fontsize=8, style="italic")  # constrained layout reserves its space
        # matplotlib (3.11) pads the surface's shorter edge faces with np.empty memory, masked and never
        # drawn, but projected with the rest (art3d Poly3DCollection._get_vector, do_3d_projection, which
        # ignores 'invalid' and 'divide' only): leftover bits there can overflow and warn, by chance
        with np.errstate(over="ignore"):
            save(fig, num)

    def has(*names):
        return all(n in s for n in names)

    if has("d0_hat", "dL_hat"):
        est = [("(a) estimation of d0", "d0 (N m)", [("d0", "-", "d0"), ("d0_hat", "--", "d0 estimate")]),
               ("(b) estimation of dL", "dL (N)", [("dL", "-", "dL"), ("dL_hat", "--", "dL estimate")])]
        save(lines(est)[0], 2)
    if has("d0_tilde", "dL_tilde"):
        save(lines([("(a) estimation error of d0", "d0 - d0 estimate (N m)", [("d0_tilde", "-", "")]),
                    ("(b) estimation error of dL", "dL - dL estimate (N)", [("dL_tilde", "-", "")])])[0], 3)
    note = MODAL_SPAN_NOTE if plant == "modal" else None
    if has("d", "d_hat"):
        surfaces(4, [(xn, "d", "d (N/m)", "(a) disturbance d(x,t)"),
                     (xn, "d_hat", "estimate (N/m)", "(b) estimation of d(x,t)")], note=note)
    if has("d_tilde"):
        surfaces(5, [(xn, "d_tilde", "error (N/m)", "estimation error of d(x,t)")], single=True, note=note)
    fig, axes = lines([("(a) joint angle regulation", "theta (rad)", [("theta", "-", "theta")]),
                          ("(b) joint angular speed", "theta_dot (rad/s)", [("theta_dot", "-", "")])])
    axes[0].axhline(theta_d, color="k", ls=":", label="theta_d")
    axes[0].legend()
    save(fig, 6)
    surfaces(7, [(xo, "w", "w (m)", "(a) elastic deflection w(x,t)"),
                 (xo, "w_t", "w_t (m/s)", "(b) deflection speed w_t(x,t)")])
    if has("u0", "uL"):
        save(lines([("(a) control input u0", "u0 (N m)", [("u0", "-", "")]),
                    ("(b) control input uL", "uL (N)", [("uL", "-", "")])])[0], 8)
    if has("u"):
        surfaces(9, [(xn, "u", "u (N/m)", "distributed control u(x,t)")], single=True)
    if has("margin_B1", "margin_B2"):
        save(lines([("(a) B1 - |e1|", "B1 - |theta - theta_d| (rad)", [("margin_B1", "-", "")]),
                    ("(b) B2 - |e2|", "B2 - |w(L)| (m)", [("margin_B2", "-", "")])])[0], 10)
    if has("margin_B3_out"):
        surfaces(11, [(xo, "margin_B3_out", "margin (m)", "B3(x) - |e3(x)|")], single=True)
    return paths
